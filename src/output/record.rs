//! Headless recording of a run to a Rerun `.rrd` file (through `re_sdk`, no viewer).
//!
//! What a recording holds (entity paths are part of the interface: tests and blueprints use
//! them):
//! - `specimen/particles`: `Points3D` (positions as f32, radii, colour of the chosen field),
//!   with the per-sphere fields as their own components: `damage` (mean bond damage),
//!   `displacement` (vector, m), `displacement_x` (m), `broken_bonds` (count) and
//!   `axial_stress_mpa`;
//! - `specimen/broken_bonds`: `Points3D` at the contact points of the broken bonds, red for
//!   tension and blue for shear, with a `pair` component naming the two spheres: the crack
//!   pattern, growing as bonds break;
//! - `specimen/platens` (line strips: each platen as a square in its plane) and
//!   `specimen/outline` (static: the specimen's envelope);
//! - `curves/stress/*` (axial and deviatoric stress, confinement, lateral stress, σ_t, all
//!   MPa, with `curves/stress/reference/*`, the paper's values as horizontal lines),
//!   `curves/strain/*` (axial, radial and volumetric strain) and `curves/counts/*` (broken
//!   bonds in tension and shear, the BTS load in N): the stress–strain curve as scalar series;
//! - `specimen/crack_discs`: `Mesh3D`, each broken bond a disc at its contact point, normal
//!   along the bond, of the interface's radius (red tension, blue shear): the crack surfaces;
//! - `specimen/ae_events`: `Points3D` at the acoustic-emission hypocentres so far, sized by
//!   moment magnitude, coloured by source type (tensile red, shear blue, implosive green,
//!   mixed amber), at every particle frame;
//! - `ae/magnitude` (each event's moment magnitude at its own time, as points), `ae/rate`
//!   (events since the previous sample), `ae/cumulative_energy_j` and `ae/b_value` (the last
//!   150 events'), at every sample: the acoustic emission under the stress–strain curve;
//! - `orientation/normal_stress_mpa` and `orientation/shear_stress_mpa`: `BarChart`s of the
//!   bonds' mean interface stresses in nine 10° bins of inclination to the load (0–10° first,
//!   80–90° last; the study of Fig. 11), at every particle frame;
//! - `metadata/specimen` (the specimen file's text) and `metadata/run` (packing figures,
//!   α, Δt, sphere and bond counts), static.
//!
//! Timelines: `step`, `sim_time` (a duration) and `axial_strain_ppm` (axial strain × 10⁶, a
//! sequence, so the time-series view can plot against strain). The blueprint puts the 3D
//! view beside the stress and strain plots, selects the strain timeline (the step timeline for
//! tests with unload–reload cycles, whose strain goes back) and follows the newest data, so
//! a finished file opens at its end.
//!
//! A recording stays readable when a run ends early: every frame goes to the file sink as
//! it is logged and [`Recorder::finish`] (also run on drop) flushes it.

use super::curves::curves;
use super::frame::{FailureMode, Frame, outline};
use super::render::{ColorField, field_colors, mode_color};
use crate::input::Quantity;
use crate::lab::ae::{AeEvent, stats};
use crate::lab::{ORIENTATION_BINS, Rig, Sample, orientation_study};
use crate::session::Session;
use re_sdk::RecordingStream;
use re_sdk::blueprint::{
    BarChartView, Blueprint, Horizontal, Spatial3DView, TimePanel, TimeSeriesView, Vertical,
};
use re_sdk_types::archetypes::{
    BarChart, LineStrips3D, Mesh3D, Points3D, Scalars, SeriesLines, SeriesPoints, TextDocument,
};
use re_sdk_types::blueprint::components::PlayState;
use re_sdk_types::components::{Color, Vector3D};
use re_sdk_types::external::arrow::array::{ArrayRef, Float32Array, UInt16Array, UInt32Array};
use re_sdk_types::{AnyValues, components::MediaType};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Errors of the recorder.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot record to {path}: {message}")]
    Open { path: String, message: String },
    #[error("recording to {path} failed: {message}")]
    Log { path: String, message: String },
}

/// How a run is recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordOptions {
    /// Log the particles every this many steps (the curves are logged at every sample).
    pub every: u64,
    /// The colour the particles get in the 3D view.
    pub field: ColorField,
}

impl Default for RecordOptions {
    fn default() -> Self {
        RecordOptions {
            every: 1000,
            field: ColorField::Damage,
        }
    }
}

/// The events the recording's b-value is taken over.
const B_EVENTS: usize = 150;

/// The timeline that carries the axial strain.
pub const STRAIN_TIMELINE: &str = "axial_strain_ppm";

/// A run being recorded.
pub struct Recorder {
    rec: RecordingStream,
    path: PathBuf,
    options: RecordOptions,
    /// The curves' entity paths and what each plots.
    series: Vec<Series<String>>,
    /// The next step at which the particles are logged.
    next_frame_step: u64,
    /// The step of the last frame logged.
    last_frame_step: Option<u64>,
    frames: u64,
    samples_logged: usize,
    references: Vec<(&'static str, f64)>,
    radii_logged: bool,
    finished: bool,
    /// Catalogue events logged so far.
    events_logged: usize,
}

fn log_err(path: &Path, e: impl std::fmt::Display) -> RecordError {
    RecordError::Log {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The series of the curves (entity path under `curves/`) and the sample value each plots.
/// Stresses, strains and counts live apart so that each plot gets an axis of its own.
type Series<Path> = (Path, fn(&Sample) -> f64);

fn series_name(path: &str) -> &str {
    path.rsplit('/').next().unwrap_or(path)
}

fn rgb(c: [f64; 3]) -> Color {
    let b = c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    Color::from_rgb(b[0], b[1], b[2])
}

impl Recorder {
    /// Open `path` and log the static parts: metadata, the specimen outline, the blueprint.
    pub fn create(
        path: &Path,
        session: &Session,
        options: RecordOptions,
    ) -> Result<Recorder, RecordError> {
        let kind = session.specimen.test();
        let has_cycles = !session.specimen.file().loading.cycles.is_empty();
        let timeline = if has_cycles { "step" } else { STRAIN_TIMELINE };
        let blueprint = Blueprint::new(
            Horizontal::new([
                Spatial3DView::new("specimen")
                    .with_origin("/specimen")
                    .into(),
                Vertical::new([
                    TimeSeriesView::new("stress [MPa]")
                        .with_origin("/curves/stress")
                        .into(),
                    TimeSeriesView::new("strain")
                        .with_origin("/curves/strain")
                        .into(),
                    TimeSeriesView::new("acoustic emission")
                        .with_origin("/ae")
                        .into(),
                    BarChartView::new("bond stresses by inclination, 0-90° (Fig. 11)")
                        .with_origin("/orientation")
                        .into(),
                ])
                .with_row_shares(vec![2.0, 1.0, 1.0, 1.0])
                .into(),
            ])
            .with_column_shares(vec![1.0, 1.2]),
        )
        .with_time_panel(
            TimePanel::new()
                .with_timeline(timeline)
                .with_play_state(PlayState::Following),
        );
        let rec = re_sdk::RecordingStreamBuilder::new("demlab")
            .recording_name(session.specimen.name())
            .with_blueprint(blueprint)
            .save(path)
            .map_err(|e| RecordError::Open {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        let mut references = Vec::new();
        if let Some(r) = session.specimen.reference(Quantity::PeakStressMpa) {
            if let Some(e) = r.experiment {
                references.push(("experiment_peak_mpa", e));
            }
            if let Some(d) = r.paper_dem {
                references.push(("paper_dem_peak_mpa", d));
            }
        }
        let r = Recorder {
            rec,
            path: path.to_path_buf(),
            options,
            series: curves(kind)
                .into_iter()
                .map(|c| (format!("curves/{}", c.path()), c.value))
                .collect(),
            next_frame_step: 0,
            last_frame_step: None,
            frames: 0,
            samples_logged: 0,
            references,
            radii_logged: false,
            finished: false,
            events_logged: 0,
        };
        r.log_static(session)?;
        Ok(r)
    }

    fn log_static(&self, session: &Session) -> Result<(), RecordError> {
        let e = |x| log_err(&self.path, x);
        let spec = &session.specimen;
        self.rec
            .log_static(
                "metadata/specimen",
                &TextDocument::new(format!(
                    "# {}\n\nFrom `{}`.\n\n```toml\n{}\n```\n",
                    spec.name(),
                    spec.origin(),
                    spec.text()
                ))
                .with_media_type(MediaType::markdown()),
            )
            .map_err(e)?;
        let p = session.packing();
        let w = session.world();
        let run = format!(
            "# Run\n\n| quantity | value |\n|---|---|\n| test | {} |\n| spheres | {} |\n\
             | bonds | {} |\n| porosity | {:.4} |\n| N_c | {:.3} |\n| alpha (Eq. 21) | {:.4} ({}) |\n\
             | alpha from Eq. 22 | {:.4} |\n| dt [s] | {:.4e} |\n| confinement [MPa] | {:.3} |\n\
             | axial strain rate [1/s] | {} |\n| demlab | {} |\n",
            spec.test().label(),
            w.particles().len(),
            w.bonds().len(),
            p.porosity,
            p.coordination,
            session.alpha().0,
            session.alpha().1.label(),
            p.alpha,
            w.dt(),
            spec.confinement() * 1e-6,
            spec.file().loading.axial_strain_rate_per_s,
            env!("CARGO_PKG_VERSION"),
        );
        self.rec
            .log_static(
                "metadata/run",
                &TextDocument::new(run).with_media_type(MediaType::markdown()),
            )
            .map_err(e)?;
        self.rec
            .log_static(
                "specimen/outline",
                &LineStrips3D::new(outline(session))
                    .with_colors([Color::from_rgb(120, 120, 120)])
                    .with_radii([(0.002 * spec.envelope().height) as f32]),
            )
            .map_err(e)?;
        for (path, _) in &self.series {
            self.rec
                .log_static(
                    path.as_str(),
                    &SeriesLines::new().with_names([series_name(path)]),
                )
                .map_err(e)?;
        }
        if session.ae().is_some() {
            self.rec
                .log_static(
                    "ae/magnitude",
                    &SeriesPoints::new().with_names(["moment magnitude Mw"]),
                )
                .map_err(e)?;
            for (path, name) in [
                ("ae/rate", "events a sample"),
                ("ae/cumulative_energy_j", "cumulative energy [J]"),
                ("ae/b_value", "b-value, last 150 events"),
            ] {
                self.rec
                    .log_static(path, &SeriesLines::new().with_names([name]))
                    .map_err(e)?;
            }
        }
        for (name, _) in &self.references {
            self.rec
                .log_static(
                    format!("curves/stress/reference/{name}"),
                    &SeriesLines::new()
                        .with_names([*name])
                        .with_colors([Color::from_rgb(150, 150, 150)]),
                )
                .map_err(e)?;
        }
        Ok(())
    }

    fn set_time(&self, step: u64, time_s: f64, strain: f64) {
        self.rec.set_time_sequence("step", step as i64);
        self.rec.set_duration_secs("sim_time", time_s);
        self.rec
            .set_time_sequence(STRAIN_TIMELINE, (strain * 1e6).round() as i64);
    }

    /// Whether the particles' frame is due at `step` (the only part of an update that reads the
    /// world beyond the samples and the acoustic emission).
    pub fn frame_due(&self, step: u64) -> bool {
        step >= self.next_frame_step
    }

    /// Log what is new since the last call: every new sample, and the particles if a frame
    /// is due (every `options.every` steps, and always at the first call).
    pub fn update(&mut self, session: &Session) -> Result<(), RecordError> {
        self.log_samples(session)?;
        if self.frame_due(session.world().step_count()) {
            self.log_frame(session)?;
        }
        Ok(())
    }

    fn log_samples(&mut self, session: &Session) -> Result<(), RecordError> {
        let samples = session.samples();
        let events = session.ae().map(|t| t.closed_events()).unwrap_or(&[]);
        let e = |x| log_err(&self.path, x);
        let start = self.samples_logged.min(samples.len());
        for (k, s) in samples.iter().enumerate().skip(start) {
            self.set_time(s.step, s.time_s, s.axial_strain);
            for (path, value) in &self.series {
                self.rec
                    .log(path.as_str(), &Scalars::single(value(s)))
                    .map_err(e)?;
            }
            if session.ae().is_some() {
                // The events that began since the previous sample, and the energy and b so far.
                let previous = if k > 0 { samples[k - 1].step } else { 0 };
                let so_far: Vec<&AeEvent> = events.iter().filter(|v| v.step <= s.step).collect();
                let rate = so_far.iter().filter(|v| v.step > previous).count();
                let energy: f64 = so_far.iter().map(|v| v.energy_j).sum();
                self.rec
                    .log("ae/rate", &Scalars::single(rate as f64))
                    .map_err(e)?;
                self.rec
                    .log("ae/cumulative_energy_j", &Scalars::single(energy))
                    .map_err(e)?;
                let recent: Vec<f64> = so_far
                    .iter()
                    .rev()
                    .take(B_EVENTS)
                    .map(|v| v.moment_magnitude)
                    .collect();
                if let Some(b) = (recent.len() == B_EVENTS)
                    .then(|| stats::b_value(&recent))
                    .flatten()
                {
                    self.rec
                        .log("ae/b_value", &Scalars::single(b.b))
                        .map_err(e)?;
                }
            }
        }
        self.samples_logged = samples.len();
        // Each event's magnitude at its own time.
        for v in &events[self.events_logged.min(events.len())..] {
            if v.moment_magnitude.is_finite() {
                self.set_time(v.step, v.time_s, v.strain);
                self.rec
                    .log("ae/magnitude", &Scalars::single(v.moment_magnitude))
                    .map_err(e)?;
            }
        }
        self.events_logged = events.len();
        Ok(())
    }

    /// Log the particles, broken bonds and platens now.
    pub fn log_frame(&mut self, session: &Session) -> Result<(), RecordError> {
        let frame = Frame::of(session);
        let e = |x| log_err(&self.path, x);
        self.set_time(frame.step, frame.time_s, frame.axial_strain);
        let (colors, _, _) = field_colors(&frame, self.options.field);
        let mut points = Points3D::new(frame.positions.iter().copied())
            .with_colors(colors.iter().map(|c| rgb(*c)));
        if !self.radii_logged {
            // Radii never change: logged once, the viewer carries them forward.
            points = points.with_radii(frame.radii.iter().copied());
            self.radii_logged = true;
        }
        self.rec.log("specimen/particles", &points).map_err(e)?;
        let broken = frame.broken_per_sphere();
        let f32s = |v: Vec<f32>| -> ArrayRef { Arc::new(Float32Array::from(v)) };
        let fields = AnyValues::default()
            .with_component_from_data("damage", f32s(frame.damage.clone()))
            .with_component_from_data(
                "displacement_x",
                f32s(frame.displacement.iter().map(|u| u[0]).collect()),
            )
            .with_component_from_data("axial_stress_mpa", f32s(frame.axial_stress_mpa.clone()))
            .with_component_from_data(
                "broken_bonds",
                Arc::new(UInt16Array::from(
                    broken
                        .iter()
                        .map(|[t, s]| t.saturating_add(*s))
                        .collect::<Vec<u16>>(),
                )),
            )
            .with_component::<Vector3D>("displacement", frame.displacement.iter().copied());
        self.rec.log("specimen/particles", &fields).map_err(e)?;
        self.log_cracks(&frame)?;
        self.log_events(&frame)?;
        self.log_platens(session, &frame)?;
        self.log_orientation(session)?;
        for (name, value) in &self.references {
            self.rec
                .log(
                    format!("curves/stress/reference/{name}"),
                    &Scalars::single(*value),
                )
                .map_err(e)?;
        }
        self.frames += 1;
        let every = self.options.every.max(1);
        self.next_frame_step = (frame.step / every + 1) * every;
        self.last_frame_step = Some(frame.step);
        Ok(())
    }

    /// The broken bonds as points at their contact points (with the pair and mode of each) and
    /// as discs (the crack surfaces).
    fn log_cracks(&self, frame: &Frame) -> Result<(), RecordError> {
        let e = |x| log_err(&self.path, x);
        let marker = (0.4 * frame.radii.iter().copied().fold(f32::INFINITY, f32::min)).max(0.0);
        let crack = Points3D::new(frame.broken.iter().map(|b| b.point))
            .with_colors(frame.broken.iter().map(|b| {
                let [r, g, bl] = mode_color(b.mode);
                Color::from_rgb(r, g, bl)
            }))
            .with_radii([marker]);
        self.rec.log("specimen/broken_bonds", &crack).map_err(e)?;
        let pairs = AnyValues::default()
            .with_component_from_data(
                "pair",
                Arc::new(UInt32Array::from(
                    frame
                        .broken
                        .iter()
                        .flat_map(|b| b.pair)
                        .collect::<Vec<u32>>(),
                )),
            )
            .with_component_from_data(
                "tension",
                Arc::new(UInt16Array::from(
                    frame
                        .broken
                        .iter()
                        .map(|b| u16::from(b.mode == FailureMode::Tension))
                        .collect::<Vec<u16>>(),
                )),
            );
        self.rec.log("specimen/broken_bonds", &pairs).map_err(e)?;
        let (positions, colors, triangles) = crack_discs(frame);
        self.rec
            .log(
                "specimen/crack_discs",
                &Mesh3D::new(positions)
                    .with_vertex_colors(colors)
                    .with_triangle_indices(triangles),
            )
            .map_err(e)?;
        Ok(())
    }

    /// The hypocentres so far, sized by magnitude, coloured by source type.
    fn log_events(&self, frame: &Frame) -> Result<(), RecordError> {
        let r_min = frame
            .radii
            .iter()
            .copied()
            .fold(f32::INFINITY, f32::min)
            .max(0.0);
        let (lo, hi) = frame
            .events
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), v| {
                (a.min(v.magnitude), b.max(v.magnitude))
            });
        let span = (hi - lo).max(1e-6);
        let points = Points3D::new(frame.events.iter().map(|v| v.point))
            .with_radii(
                frame
                    .events
                    .iter()
                    .map(|v| r_min * (0.6 + 2.4 * (v.magnitude - lo) / span)),
            )
            .with_colors(frame.events.iter().map(|v| rgb(v.source.color())));
        self.rec
            .log("specimen/ae_events", &points)
            .map_err(|x| log_err(&self.path, x))
    }

    /// The platens as squares in their planes.
    fn log_platens(&self, session: &Session, frame: &Frame) -> Result<(), RecordError> {
        let e = |x| log_err(&self.path, x);
        let half = 1.2 * session.specimen.envelope().radius;
        let squares: Vec<Vec<[f32; 3]>> = frame
            .platens
            .iter()
            .map(|p| {
                let c = p.square(frame.center(), half);
                // Closed: back to the first corner.
                [c[0], c[1], c[2], c[3], c[0]]
                    .iter()
                    .map(|x| x.as_vec3().to_array())
                    .collect()
            })
            .collect();
        self.rec
            .log(
                "specimen/platens",
                &LineStrips3D::new(squares)
                    .with_colors([Color::from_rgb(60, 60, 60)])
                    .with_radii([(0.004 * session.specimen.envelope().height) as f32]),
            )
            .map_err(e)?;
        Ok(())
    }

    /// The bond orientation study (Fig. 11): one bar per 10° of inclination to the load, from
    /// 0–10° (across it) to 80–90° (along it).
    fn log_orientation(&self, session: &Session) -> Result<(), RecordError> {
        let e = |x| log_err(&self.path, x);
        let bins = orientation_study(session.world(), session.rig().axis(), ORIENTATION_BINS);
        let normal: Vec<f64> = bins.iter().map(|b| b.normal_stress_mpa).collect();
        let shear: Vec<f64> = bins.iter().map(|b| b.shear_stress_mpa).collect();
        self.rec
            .log(
                "orientation/normal_stress_mpa",
                &BarChart::new(normal.as_slice()).with_color(Color::from_rgb(220, 80, 70)),
            )
            .map_err(e)?;
        self.rec
            .log(
                "orientation/shear_stress_mpa",
                &BarChart::new(shear.as_slice()).with_color(Color::from_rgb(80, 130, 230)),
            )
            .map_err(e)?;
        Ok(())
    }

    /// Frames of particles logged so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Log the last samples and a last frame (unless one was logged at this step), then
    /// flush the file: after this the recording is complete.
    pub fn finish(&mut self, session: &Session) -> Result<(), RecordError> {
        self.log_samples(session)?;
        let step = session.world().step_count();
        if self.last_frame_step != Some(step) {
            self.log_frame(session)?;
        }
        self.flush()
    }

    /// Write everything logged so far to the file.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        self.rec
            .flush_blocking()
            .map_err(|e| log_err(&self.path, e))?;
        self.finished = true;
        Ok(())
    }
}

/// Sides of a crack disc.
const DISC_SIDES: u32 = 12;

/// Each broken bond of `frame` as a disc at its contact point, normal along the bond, of the
/// interface's radius min(r_i, r_j) (§4.1): vertices, their colours (the mode's) and
/// triangles (a fan a disc).
fn crack_discs(frame: &Frame) -> (Vec<[f32; 3]>, Vec<Color>, Vec<[u32; 3]>) {
    let (mut pos, mut colors, mut tris) = (Vec::new(), Vec::new(), Vec::new());
    for b in &frame.broken {
        let [i, j] = b.pair.map(|k| k as usize);
        let (xi, xj) = (frame.positions[i], frame.positions[j]);
        let n = glam::Vec3::from(xj) - glam::Vec3::from(xi);
        let Some(n) = n.try_normalize() else { continue };
        let (u, v) = n.any_orthonormal_pair();
        let rc = frame.radii[i].min(frame.radii[j]);
        let c = glam::Vec3::from(b.point);
        let [r, g, bl] = mode_color(b.mode);
        let first = pos.len() as u32;
        pos.push(c.to_array());
        for q in 0..DISC_SIDES {
            let a = std::f32::consts::TAU * q as f32 / DISC_SIDES as f32;
            pos.push((c + rc * (a.cos() * u + a.sin() * v)).to_array());
        }
        colors.extend(std::iter::repeat_n(
            Color::from_rgb(r, g, bl),
            DISC_SIDES as usize + 1,
        ));
        for q in 0..DISC_SIDES {
            tris.push([first, first + 1 + q, first + 1 + (q + 1) % DISC_SIDES]);
        }
    }
    (pos, colors, tris)
}

impl Drop for Recorder {
    fn drop(&mut self) {
        if !self.finished {
            let _ = self.rec.flush_blocking();
        }
    }
}
