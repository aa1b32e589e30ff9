//! `demlab.Session`: one run of one lab test, the library's `Session` with its output pipeline,
//! stepped with the GIL released on a thread pool of the caller's size.

use crate::convert::{
    InstabilityError, bad_argument, checkpoint_error, output_error, session_error, to_py,
};
use crate::specimen::PySpecimen;
use demlab::input::AlphaMode;
use demlab::lab::Rig;
use demlab::output::render::ColorField;
use demlab::output::{CheckpointOptions, OutputOptions, Outputs, PngOptions};
use demlab::session::{Progress, RunOptions, Session, checkpoint};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A float column of the samples.
type Column = fn(&demlab::lab::Sample) -> f64;

/// Steps between two looks at Ctrl-C and the progress callback.
const CHUNK: u64 = 200;

/// One run of one lab test.
///
/// `Session(spec, threads=None, ...)` packs the specimen (or reads the cached packing), makes
/// its bonds and places the rig, as `demlab run` does; `advance(steps)` and `run(...)` step it
/// with the GIL released. The keyword outputs are those of `demlab run` (`csv=`, `summary=`,
/// `record=`, `vtk=`, `png=`, `frame=`, `census=`, `checkpoint=`): written as the run goes and
/// finished by `finish()` (or at the end of a `with` block), also after Ctrl-C or an
/// instability.
#[pyclass(name = "Session", module = "demlab")]
pub struct PySession {
    session: Session,
    pool: rayon::ThreadPool,
    threads: Option<usize>,
    /// The output pipelines open: the constructor's, then one for each `record()` or `vtk()`.
    outputs: Vec<Outputs>,
}

/// A rayon pool of `threads` workers (default: one per core).
pub fn pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            return Err(bad_argument("threads", "must be at least 1"));
        }
        b = b.num_threads(t);
    }
    b.build().map_err(|e| bad_argument("threads", e))
}

fn color_field(name: &str) -> PyResult<ColorField> {
    ColorField::parse(name).map_err(|e| bad_argument("field", e))
}

/// The output keywords a session takes, as `demlab run`'s flags name them.
const OUTPUT_KEYWORDS: &[&str] = &[
    "csv",
    "summary",
    "record",
    "record_every",
    "vtk",
    "vtk_every",
    "png",
    "png_every",
    "png_sequence",
    "field",
    "frame",
    "census",
    "ae",
    "fragments",
    "checkpoint",
    "checkpoint_every",
];

/// The outputs of the keyword arguments `**outputs`, as `demlab run`'s flags make them (but
/// none by default: a script asks for what it wants). An unknown keyword is a `TypeError`
/// naming the ones there are.
fn output_options(outputs: Option<&Bound<'_, PyDict>>) -> PyResult<OutputOptions> {
    let get = |key: &str| -> Option<Bound<'_, PyAny>> {
        outputs
            .and_then(|d| d.get_item(key).ok().flatten())
            .filter(|v| !v.is_none())
    };
    if let Some(d) = outputs {
        for k in d.keys() {
            let k: String = k.extract()?;
            if !OUTPUT_KEYWORDS.contains(&k.as_str()) {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "unexpected keyword `{k}`; the outputs are {}",
                    OUTPUT_KEYWORDS.join(", ")
                )));
            }
        }
    }
    let path = |key: &str| get(key).map(|v| v.extract::<PathBuf>()).transpose();
    let every = |key: &str| -> PyResult<Option<u64>> {
        match get(key).map(|v| v.extract::<u64>()).transpose()? {
            Some(0) => Err(bad_argument(key, "must be at least 1")),
            e => Ok(e),
        }
    };
    let field = match get("field") {
        Some(f) => color_field(&f.extract::<String>()?)?,
        None => ColorField::Damage,
    };
    Ok(OutputOptions {
        csv: path("csv")?,
        summary: path("summary")?,
        record: path("record")?
            .map(|p| -> PyResult<_> {
                Ok((
                    p,
                    demlab::output::record::RecordOptions {
                        every: every("record_every")?.unwrap_or(1000),
                        field,
                    },
                ))
            })
            .transpose()?,
        png: path("png")?
            .map(|dir| -> PyResult<_> {
                let mut sequence: Vec<f64> = match get("png_sequence") {
                    Some(v) => v.extract::<Vec<f64>>()?,
                    None => Vec::new(),
                };
                if let Some(bad) = sequence.iter().find(|p| !(**p > 0.0 && **p <= 100.0)) {
                    return Err(bad_argument(
                        "png_sequence",
                        format!("{bad}: strains in per cent, above 0 and at most 100"),
                    ));
                }
                sequence.sort_by(f64::total_cmp);
                Ok(PngOptions {
                    dir,
                    every: every("png_every")?,
                    field,
                    sequence: sequence.iter().map(|p| p / 100.0).collect(),
                    outside: true,
                })
            })
            .transpose()?,
        frame: path("frame")?,
        census: path("census")?,
        ae: path("ae")?,
        fragments: path("fragments")?,
        checkpoint: path("checkpoint")?
            .map(|path| -> PyResult<_> {
                Ok(CheckpointOptions {
                    path,
                    every: every("checkpoint_every")?,
                })
            })
            .transpose()?,
        vtk: path("vtk")?
            .map(|dir| -> PyResult<_> {
                Ok(demlab::output::vtk::VtkOptions {
                    dir,
                    every: every("vtk_every")?.unwrap_or(1000),
                    encoding: demlab::output::vtk::VtkEncoding::Binary,
                })
            })
            .transpose()?,
        ..OutputOptions::default()
    })
}

/// One output of a method (`record`, `vtk`) as its keyword arguments.
fn one_output(py: Python<'_>, pairs: &[(&str, Bound<'_, PyAny>)]) -> PyResult<OutputOptions> {
    let d = PyDict::new(py);
    for (k, v) in pairs {
        d.set_item(k, v)?;
    }
    output_options(Some(&d))
}

/// When `run` returns.
struct Until {
    steps: Option<u64>,
    strain: Option<f64>,
    /// Past the peak: the stress this fraction below the largest so far.
    peak_drop: Option<f64>,
}

impl PySession {
    fn open(
        session: Session,
        pool: rayon::ThreadPool,
        threads: Option<usize>,
        options: OutputOptions,
    ) -> PyResult<PySession> {
        let mut outputs = Outputs::create(options, &session).map_err(output_error)?;
        outputs.update(&session).map_err(output_error)?;
        Ok(PySession {
            session,
            pool,
            threads,
            outputs: vec![outputs],
        })
    }

    fn chunk(&self, left: u64) -> u64 {
        self.outputs
            .iter()
            .map(|o| o.chunk(&self.session, CHUNK))
            .min()
            .unwrap_or(CHUNK)
            .min(left)
            .max(1)
    }

    fn update(&mut self) -> PyResult<()> {
        for o in &mut self.outputs {
            o.update(&self.session).map_err(output_error)?;
        }
        Ok(())
    }

    /// Step until `until` or the test's end, in chunks: after each the outputs are updated,
    /// the progress callback hears of it and Ctrl-C is looked for (the run then stops, its
    /// outputs are finished and `KeyboardInterrupt` is raised).
    fn step(
        &mut self,
        py: Python<'_>,
        until: Until,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        let start = self.session.world().step_count();
        let profile = self.session.specimen.test().profile();
        loop {
            let done = self.session.world().step_count() - start;
            let left = until.steps.map_or(u64::MAX, |s| s.saturating_sub(done));
            if left == 0 || self.session.finished() {
                break;
            }
            let n = self.chunk(left);
            let (pool, session) = (&self.pool, &mut self.session);
            let result = py.detach(|| pool.install(|| session.advance(n)));
            self.update()?;
            // Ctrl-C is mostly raised inside the callback (Python code runs the signal's
            // handler there): a callback's exception stops the run with its outputs finished,
            // as a signal seen between chunks does.
            let callback = match progress {
                Some(callback) => self
                    .progress_dict(py)
                    .and_then(|d| callback.call1((d,)).map(|_| ())),
                None => Ok(()),
            };
            if let Err(e) = callback.and_then(|()| py.check_signals()) {
                let reason = if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) {
                    "interrupted (Ctrl-C)".to_string()
                } else {
                    format!("the progress callback raised {e}")
                };
                self.session.stop(&reason);
                self.finish()?;
                return Err(e);
            }
            match result {
                Err(e) => {
                    self.finish()?;
                    return Err(InstabilityError::new_err(e.to_string()));
                }
                Ok(Progress::Finished) => break,
                Ok(Progress::Running) => {}
            }
            if let Some(s) = self.session.latest() {
                if until.strain.is_some_and(|e| profile.strain_of(s) >= e) {
                    break;
                }
                let peak = self.session.rig().peak().stress_mpa;
                if until
                    .peak_drop
                    .is_some_and(|f| peak > 0.0 && profile.stress_mpa(s) < (1.0 - f) * peak)
                {
                    break;
                }
            }
        }
        Ok(self.session.finished())
    }

    fn progress_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let profile = self.session.specimen.test().profile();
        d.set_item("step", self.session.world().step_count())?;
        if let Some(s) = self.session.latest() {
            d.set_item("strain", profile.strain_of(s))?;
            d.set_item("stress_mpa", profile.stress_mpa(s))?;
            d.set_item("broken_bonds", s.broken_tension + s.broken_shear)?;
        }
        d.set_item(
            "max_strain",
            self.session.specimen.file().loading.max_axial_strain,
        )?;
        d.set_item("stage", format!("{:?}", self.session.rig().stage()))?;
        Ok(d)
    }
}

fn f64x3(v: impl ExactSizeIterator<Item = glam::DVec3>) -> Array2<f64> {
    let n = v.len();
    let flat: Vec<f64> = v.flat_map(|x| [x.x, x.y, x.z]).collect();
    Array2::from_shape_vec((n, 3), flat).expect("n rows of 3")
}

#[pymethods]
impl PySession {
    #[new]
    #[pyo3(signature = (specimen, *, threads = None, sample_every = 50, alpha = None,
        max_steps = None, max_strain = None, orientation_bins = None, **outputs))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        specimen: &PySpecimen,
        threads: Option<usize>,
        sample_every: u64,
        alpha: Option<&Bound<'_, PyAny>>,
        max_steps: Option<u64>,
        max_strain: Option<f64>,
        orientation_bins: Option<usize>,
        outputs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PySession> {
        let options = output_options(outputs)?;
        let alpha = match alpha {
            None => None,
            Some(a) => {
                let text = match a.extract::<f64>() {
                    Ok(x) => x.to_string(),
                    Err(_) => a.extract::<String>()?,
                };
                Some(AlphaMode::parse(&text).map_err(|e| bad_argument("alpha", e))?)
            }
        };
        let run = RunOptions {
            sample_every: Some(sample_every.max(1)),
            alpha,
            max_steps,
            max_strain,
            orientation_bins,
            ..RunOptions::default()
        };
        let pool = pool(threads)?;
        let spec = specimen.inner.clone();
        let session = py
            .detach(|| pool.install(|| Session::new(spec, &run)))
            .map_err(session_error)?;
        PySession::open(session, pool, threads, options)
    }

    /// Continue a checkpoint's run (written by `save`, `checkpoint=` or `demlab run
    /// --checkpoint`) as it would have gone on; the outputs are the keyword arguments'.
    #[staticmethod]
    #[pyo3(signature = (path, *, threads = None, max_steps = None, max_strain = None, **outputs))]
    fn resume(
        path: PathBuf,
        threads: Option<usize>,
        max_steps: Option<u64>,
        max_strain: Option<f64>,
        outputs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PySession> {
        let options = output_options(outputs)?;
        let ck = checkpoint::read(&path).map_err(checkpoint_error)?;
        let run = RunOptions {
            max_steps,
            max_strain,
            ..RunOptions::default()
        };
        let session = Session::resume(ck, &run).map_err(session_error)?;
        PySession::open(session, pool(threads)?, threads, options)
    }

    /// Run `steps` steps (fewer if the test ends). Returns whether the test has ended.
    #[pyo3(signature = (steps, *, progress = None))]
    fn advance(
        &mut self,
        py: Python<'_>,
        steps: u64,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        let until = Until {
            steps: Some(steps),
            strain: None,
            peak_drop: None,
        };
        self.step(py, until, progress)
    }

    /// Run until the test ends (`until="end"`, its loading programme and stop rules) or the
    /// curve has passed its peak (`until="peak"`: the stress `peak_drop` below the largest so
    /// far), or sooner at `steps` more steps or the test's strain `strain`. Returns whether the
    /// test has ended. `progress(dict)` hears of every chunk of steps.
    #[pyo3(signature = (until = "end", *, steps = None, strain = None, peak_drop = 0.05,
        progress = None))]
    fn run(
        &mut self,
        py: Python<'_>,
        until: &str,
        steps: Option<u64>,
        strain: Option<f64>,
        peak_drop: f64,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        let peak_drop = match until {
            "end" => None,
            "peak" if (0.0..1.0).contains(&peak_drop) => Some(peak_drop),
            "peak" => return Err(bad_argument("peak_drop", "must be in [0, 1)")),
            other => {
                return Err(bad_argument(
                    "until",
                    format!("{other:?}: \"end\" or \"peak\""),
                ));
            }
        };
        self.step(
            py,
            Until {
                steps,
                strain,
                peak_drop,
            },
            progress,
        )
    }

    /// Stop the run here (a resumed checkpoint goes on).
    fn stop(&mut self, reason: &str) {
        self.session.stop(reason);
    }

    /// The samples so far, the CSV's columns as NumPy arrays.
    fn samples<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.session.samples();
        let d = PyDict::new(py);
        let col = |f: fn(&demlab::lab::Sample) -> f64| -> Vec<f64> { s.iter().map(f).collect() };
        let int = |f: fn(&demlab::lab::Sample) -> u64| -> Vec<u64> { s.iter().map(f).collect() };
        d.set_item("step", int(|x| x.step).into_pyarray(py))?;
        let floats: [(&str, Column); 10] = [
            ("time_s", |x| x.time_s),
            ("axial_strain", |x| x.axial_strain),
            ("radial_strain", |x| x.radial_strain),
            ("volumetric_strain", |x| x.volumetric_strain),
            ("axial_stress_mpa", |x| x.axial_stress_mpa),
            ("deviatoric_stress_mpa", |x| x.deviatoric_stress_mpa),
            ("confinement_mpa", |x| x.confinement_mpa),
            ("lateral_stress_mpa", |x| x.lateral_stress_mpa),
            ("bts_load_n", |x| x.bts_load_n),
            ("bts_stress_mpa", |x| x.bts_stress_mpa),
        ];
        for (name, f) in floats {
            d.set_item(name, col(f).into_pyarray(py))?;
        }
        d.set_item(
            "broken_tension",
            int(|x| x.broken_tension as u64).into_pyarray(py),
        )?;
        d.set_item(
            "broken_shear",
            int(|x| x.broken_shear as u64).into_pyarray(py),
        )?;
        d.set_item("contacts", int(|x| x.contacts as u64).into_pyarray(py))?;
        Ok(d)
    }

    /// The samples as the CSV's text, byte for byte what `demlab run --csv` writes.
    fn csv_text(&self) -> String {
        let mut text = String::from(demlab::output::csv::SAMPLE_CSV_HEADER);
        text.push('\n');
        for s in self.session.samples() {
            text += &demlab::output::csv::sample_row(s);
            text.push('\n');
        }
        text
    }

    /// The end figures (`demlab run`'s summary JSON) as a dict.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.session.summary())
    }

    /// Sphere centres now [m], (N, 3).
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        f64x3(self.session.world().particles().pos.iter().copied()).into_pyarray(py)
    }

    /// Displacements from the start [m], (N, 3).
    fn displacements<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let p = self.session.world().particles();
        f64x3((0..p.len()).map(|i| p.displacement(i))).into_pyarray(py)
    }

    /// Velocities [m/s], (N, 3).
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        f64x3(self.session.world().particles().vel.iter().copied()).into_pyarray(py)
    }

    /// Radii [m], (N,).
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.session
            .world()
            .particles()
            .radius
            .clone()
            .into_pyarray(py)
    }

    /// Mean bond damage per sphere, 0 to 1 (broken bonds count 1), (N,).
    fn damage<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let w = self.session.world();
        let d = py.detach(|| self.pool.install(|| w.particle_damage()));
        d.into_pyarray(py)
    }

    /// The acoustic-emission catalogue so far, one entry an event, as NumPy arrays: `step`,
    /// `time_s`, `strain`, `stress_mpa`, `position` (N×3, m), `cracks`, `tensile_cracks`,
    /// `shear_cracks`, `duration_steps`, `energy_j`, `magnitude`, `moment_tensor` (N×6: xx,
    /// yy, zz, xy, xz, yz), `scalar_moment`, `moment_magnitude`, `isotropic`, `clvd`,
    /// `double_couple` and `source_type` (a list of "tensile", "shear", "implosive", "mixed").
    fn ae_events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let events = self.session.ae_events();
        let d = PyDict::new(py);
        let f = |g: fn(&demlab::lab::ae::AeEvent) -> f64| -> Vec<f64> {
            events.iter().map(g).collect()
        };
        let u = |g: fn(&demlab::lab::ae::AeEvent) -> u64| -> Vec<u64> {
            events.iter().map(g).collect()
        };
        d.set_item("step", u(|e| e.step).into_pyarray(py))?;
        d.set_item("time_s", f(|e| e.time_s).into_pyarray(py))?;
        d.set_item("strain", f(|e| e.strain).into_pyarray(py))?;
        d.set_item("stress_mpa", f(|e| e.stress_mpa).into_pyarray(py))?;
        d.set_item(
            "position",
            f64x3(events.iter().map(|e| e.position)).into_pyarray(py),
        )?;
        d.set_item("cracks", u(|e| u64::from(e.cracks)).into_pyarray(py))?;
        d.set_item(
            "tensile_cracks",
            u(|e| u64::from(e.tensile_cracks)).into_pyarray(py),
        )?;
        d.set_item(
            "shear_cracks",
            u(|e| u64::from(e.shear_cracks)).into_pyarray(py),
        )?;
        d.set_item("duration_steps", u(|e| e.duration_steps).into_pyarray(py))?;
        d.set_item("energy_j", f(|e| e.energy_j).into_pyarray(py))?;
        d.set_item("magnitude", f(|e| e.magnitude).into_pyarray(py))?;
        let flat: Vec<f64> = events.iter().flat_map(|e| e.moment_tensor).collect();
        let tensor = Array2::from_shape_vec((events.len(), 6), flat).expect("N rows of 6");
        d.set_item("moment_tensor", tensor.into_pyarray(py))?;
        d.set_item("scalar_moment", f(|e| e.scalar_moment).into_pyarray(py))?;
        d.set_item(
            "moment_magnitude",
            f(|e| e.moment_magnitude).into_pyarray(py),
        )?;
        d.set_item(
            "isotropic",
            f(|e| e.decomposition.isotropic).into_pyarray(py),
        )?;
        d.set_item("clvd", f(|e| e.decomposition.clvd).into_pyarray(py))?;
        d.set_item(
            "double_couple",
            f(|e| e.decomposition.double_couple).into_pyarray(py),
        )?;
        let types: Vec<&str> = events.iter().map(|e| e.source_type.label()).collect();
        d.set_item("source_type", types)?;
        Ok(d)
    }

    /// The fragments the intact bonds hold together now: `of_sphere` (each sphere's fragment,
    /// 0 the largest), `mass_kg` and `spheres` of each fragment, largest first.
    fn fragments<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = self.session.fragments();
        let d = PyDict::new(py);
        d.set_item("of_sphere", f.of_sphere.into_pyarray(py))?;
        d.set_item("mass_kg", f.mass.into_pyarray(py))?;
        let spheres: Vec<u64> = f.spheres.iter().map(|&n| n as u64).collect();
        d.set_item("spheres", spheres.into_pyarray(py))?;
        Ok(d)
    }

    /// The bonds: `pairs` (M, 2) sphere indices, `status` (M,) 0 intact / 1 broken in tension
    /// / 2 broken in shear, `damage_normal`, `damage_shear`, `plastic_compaction` [m],
    /// `broken_step` (M,), and `force` (M, 3) on the first sphere of the pair [N].
    fn bonds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = self.session.world().bonds();
        let d = PyDict::new(py);
        let flat: Vec<u32> = b.pairs.iter().flatten().copied().collect();
        let pairs = Array2::from_shape_vec((b.len(), 2), flat).expect("M rows of 2");
        d.set_item("pairs", pairs.into_pyarray(py))?;
        let st = &b.state;
        let status: Vec<u8> = st.iter().map(|s| s.status as u8).collect();
        d.set_item("status", status.into_pyarray(py))?;
        let f =
            |g: fn(&demlab::model::BondState) -> f64| -> Vec<f64> { st.iter().map(g).collect() };
        d.set_item("damage_normal", f(|s| s.damage_normal).into_pyarray(py))?;
        d.set_item("damage_shear", f(|s| s.damage_shear).into_pyarray(py))?;
        d.set_item(
            "plastic_compaction",
            f(|s| s.plastic_compaction).into_pyarray(py),
        )?;
        let broken: Vec<u32> = st.iter().map(|s| s.broken_step).collect();
        d.set_item("broken_step", broken.into_pyarray(py))?;
        d.set_item("force", f64x3(b.force.iter().copied()).into_pyarray(py))?;
        Ok(d)
    }

    /// Save the whole state as a checkpoint (`demlab resume` or `Session.resume` go on from
    /// it, bit for bit). Returns its size in bytes.
    fn save(&self, path: PathBuf) -> PyResult<u64> {
        checkpoint::write(&path, &self.session).map_err(checkpoint_error)
    }

    /// Record the run from now on to a Rerun .rrd file (finished by `finish()`).
    #[pyo3(signature = (path, *, every = 1000, field = "damage"))]
    fn record(&mut self, py: Python<'_>, path: PathBuf, every: u64, field: &str) -> PyResult<()> {
        let o = one_output(
            py,
            &[
                ("record", path.into_pyobject(py)?.into_any()),
                ("record_every", every.into_pyobject(py)?.into_any()),
                ("field", field.into_pyobject(py)?.into_any()),
            ],
        )?;
        self.open_more(o)
    }

    /// Write ParaView files from now on into `dir` (now, every `every` steps and at
    /// `finish()`).
    #[pyo3(signature = (dir, *, every = 1000))]
    fn vtk(&mut self, py: Python<'_>, dir: PathBuf, every: u64) -> PyResult<()> {
        let o = one_output(
            py,
            &[
                ("vtk", dir.into_pyobject(py)?.into_any()),
                ("vtk_every", every.into_pyobject(py)?.into_any()),
            ],
        )?;
        self.open_more(o)
    }

    /// Write the state now as a frame (JSON) that `demlab render` draws.
    fn frame(&self, path: PathBuf) -> PyResult<()> {
        let frame = demlab::output::frame::Frame::of(&self.session);
        let json = serde_json::to_string(&frame).map_err(|e| bad_argument("frame", e))?;
        std::fs::write(&path, json).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!("cannot write {}: {e}", path.display()))
        })
    }

    /// Render the specimen now to a PNG (`section=True`: cut through the axis).
    #[pyo3(signature = (path, *, section = false, field = "damage"))]
    fn render(&self, path: PathBuf, section: bool, field: &str) -> PyResult<()> {
        demlab::output::pipeline::write_render(&self.session, &path, color_field(field)?, section)
            .map_err(output_error)
    }

    /// Plot the test's curve so far to a PNG, as `demlab run --png` does.
    #[pyo3(signature = (path, *, width = 900, height = 600))]
    fn plot(&self, path: PathBuf, width: u32, height: u32) -> PyResult<()> {
        demlab::output::plot::session_curve(&self.session, width, height)
            .save(&path)
            .map_err(|e| {
                pyo3::exceptions::PyOSError::new_err(format!(
                    "cannot write {}: {e}",
                    path.display()
                ))
            })
    }

    /// Finish every output (the last CSV rows, the summary, the recording, the end frame and
    /// renders). Returns a line for each file written. Outputs opened later start afresh.
    fn finish(&mut self) -> PyResult<Vec<String>> {
        let mut report = Vec::new();
        for mut o in std::mem::take(&mut self.outputs) {
            report.extend(o.finish(&self.session).map_err(output_error)?);
        }
        Ok(report)
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&mut self, _args: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<bool> {
        self.finish()?;
        Ok(false)
    }

    /// The specimen as the session runs it.
    #[getter]
    fn specimen(&self) -> PySpecimen {
        PySpecimen {
            inner: self.session.specimen.clone(),
        }
    }

    /// Steps run so far.
    #[getter]
    fn step_count(&self) -> u64 {
        self.session.world().step_count()
    }

    /// Whether the test has ended (its programme, a stop rule, an instability, `stop`).
    #[getter]
    fn finished(&self) -> bool {
        self.session.finished()
    }

    /// Why the run stopped before its programme ended, if it did.
    #[getter]
    fn stopped_reason(&self) -> Option<String> {
        self.session.stopped_reason().map(str::to_string)
    }

    /// Δt [s].
    #[getter]
    fn dt(&self) -> f64 {
        self.session.world().dt()
    }

    /// The thread count asked for (`None`: one per core).
    #[getter]
    fn threads(&self) -> Option<usize> {
        self.threads
    }

    /// The packing's figures (porosity, coordination N_c, α of Eq. 22, overlaps) as a dict.
    fn packing<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, self.session.packing())
    }

    fn __len__(&self) -> usize {
        self.session.world().particles().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Session({}: {}, step {}{})",
            self.session.specimen.name(),
            self.session.setup_line(),
            self.session.world().step_count(),
            if self.session.finished() {
                ", finished"
            } else {
                ""
            }
        )
    }
}

impl PySession {
    fn open_more(&mut self, options: OutputOptions) -> PyResult<()> {
        let mut o = Outputs::create(options, &self.session).map_err(output_error)?;
        o.update(&self.session).map_err(output_error)?;
        self.outputs.push(o);
        Ok(())
    }
}
