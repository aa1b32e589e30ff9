//! One run of one lab test: the API the command line, the recorder and the desktop lab share.
//!
//! [`Session::new`] packs (or loads the cached packing), creates the bonds and the rig;
//! [`Session::advance`] runs steps and samples, and applies the run's stop rules;
//! [`Session::summary`] gives the end figures. No face reaches into the solver: they read
//! [`Session::samples`], [`Session::world`] (read-only), [`Session::summary`] and
//! [`Session::orientation_report`].

mod across;
mod alpha;
pub mod checkpoint;
pub mod live;
pub mod pieces;
mod summary;

pub use alpha::Calibration;

use crate::input::{AlphaMode, Specimen, SpecimenError};
use crate::lab::{AnyRig, OrientationBin, Rig, Sample, ae, orientation_study, rigs};
use crate::packing::{PackingStats, pack_cached_with_progress, stats};
use crate::solver::{Instability, Particles, World};
use checkpoint::Checkpoint;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// How far the preparation of a session is (packing, bonds, α calibration), for a window
/// that shows it while another thread prepares.
#[derive(Debug, Default)]
pub struct Preparation {
    permille: AtomicU32,
    stage: Mutex<String>,
}

impl Preparation {
    pub fn set(&self, stage: &str, fraction: f64) {
        self.permille.store(
            (fraction.clamp(0.0, 1.0) * 1000.0) as u32,
            Ordering::Relaxed,
        );
        let mut s = self.stage.lock().unwrap_or_else(|e| e.into_inner());
        if s.as_str() != stage {
            *s = stage.to_string();
        }
    }

    /// The stage and the fraction done of the whole preparation.
    pub fn get(&self) -> (String, f64) {
        let s = self.stage.lock().unwrap_or_else(|e| e.into_inner()).clone();
        (s, self.permille.load(Ordering::Relaxed) as f64 / 1000.0)
    }
}

/// Overrides of a specimen file for one run, and when to stop it.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Where to report how the preparation goes.
    pub preparation: Option<Arc<Preparation>>,
    pub spheres: Option<usize>,
    pub seed: Option<u64>,
    /// Take a sample every this many steps (default 50).
    pub sample_every: Option<u64>,
    /// α of Eq. 21 instead of the file's.
    pub alpha: Option<AlphaMode>,
    /// Keep a bond orientation study (Fig. 11) in this many inclination bins at every new
    /// peak of the loading curve; see [`Session::orientation_report`].
    pub orientation_bins: Option<usize>,
    /// Stop after exactly this many steps.
    pub max_steps: Option<u64>,
    /// Stop at the first sample at or beyond this axial strain.
    pub max_strain: Option<f64>,
    /// (rank, ranks): make the world as that rank of a distributed run stores it, its own
    /// bonds only ([`World::new_for_rank`], issue 38); the session must then be distributed
    /// over an exchange of that rank and count ([`Session::distribute`]) before it steps. The
    /// paper's bond law only: a registered law's world is made whole (and refused across ranks
    /// by [`Session::check_distributable`]).
    pub stored_for_rank: Option<(usize, usize)>,
}

/// The bond orientation study (Fig. 11) at two points of the loading curve.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OrientationReport {
    /// (label, the sample, the bins): at the first sample at or above half the peak, and at
    /// the peak.
    pub stages: Vec<(String, Sample, Vec<OrientationBin>)>,
}

/// Parse an α override of the command line.
pub fn parse_alpha(text: &str) -> Result<AlphaMode, String> {
    AlphaMode::parse(text).map_err(|e| format!("--alpha {e}"))
}

/// Errors of a session.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error(transparent)]
    Pack(#[from] crate::packing::PackError),
    #[error(
        "{file}: the packing's largest overlap {overlap:.3} of r_i + r_j exceeds the interaction \
         range β = {beta}: such pairs would start with locked-in forces; lower \
         `packing.solid_fraction`"
    )]
    Overlap {
        file: String,
        overlap: f64,
        beta: f64,
    },
    #[error("{file}: the elastic calibration of alpha measured a modulus of {modulus} Pa")]
    Calibration { file: String, modulus: f64 },
    #[error(transparent)]
    Specimen(#[from] SpecimenError),
    #[error(
        "{spheres} spheres need about {need_mb:.0} MB ({per_sphere:.0} bytes a sphere while \
         packing and bonding), and this machine has {available_mb:.0} MB available: ask for \
         fewer spheres"
    )]
    TooLarge {
        spheres: usize,
        per_sphere: f64,
        need_mb: f64,
        available_mb: f64,
    },
    #[error(
        "{file} cannot continue the checkpoint of {checkpoint}: {what} differs (a branch keeps \
         the packing, its bonds and their constants; only the law's strengths and limits and \
         the loading may change)"
    )]
    Branch {
        file: String,
        checkpoint: String,
        what: String,
    },
    /// The ranks that make a session together could not (`Session::new_across`).
    #[error("{0}")]
    Ranks(String),
}

/// A session's state: what a checkpoint saves and reads back, written once (the session holds
/// it, and the run's limits and timers beside it).
#[derive(serde::Serialize, serde::Deserialize)]
pub struct SessionState {
    world: World,
    rig: AnyRig,
    samples: Vec<Sample>,
    packing: PackingStats,
    packing_from_cache: bool,
    packing_seconds: f64,
    alpha: f64,
    alpha_mode: AlphaMode,
    /// The elastic probes of `alpha = "calibrate-elastic"`.
    calibration: Option<Calibration>,
    sample_every: u64,
    run_seconds: f64,
    stopped: Option<String>,
    orientation_bins: Option<usize>,
    /// (test stress, sample, study) at every sample that raised the peak.
    orientation: Vec<(f64, Sample, Vec<OrientationBin>)>,
    /// The acoustic emission (`None` when the file turns it off).
    ae: Option<ae::Tracker>,
}

impl SessionState {
    /// The step the state was saved at.
    pub fn step(&self) -> u64 {
        self.world.step_count()
    }

    /// Why the saved run had stopped, if it had (a resumed run goes on).
    pub fn stopped_reason(&self) -> Option<&str> {
        self.stopped.as_deref()
    }
}

/// What `advance` ended with.
#[derive(Clone, Debug, PartialEq)]
pub enum Progress {
    Running,
    Finished,
}

pub struct Session {
    pub specimen: Specimen,
    /// Everything a checkpoint saves.
    state: SessionState,
    max_steps: Option<u64>,
    max_strain: Option<f64>,
    /// Of the run's time, in the rig (drive and measure) [s].
    rig_seconds: f64,
    /// Of the run's time, in the acoustic emission's tracking [s].
    ae_seconds: f64,
    /// Bring a distributed world whole at the end of every [`Session::advance`] (the default:
    /// whoever reads the session next sees every sphere); off, only [`Session::synchronise`]
    /// does.
    whole_after_advance: bool,
    /// The end state gathered to rank 0 of a distributed run for the summary
    /// ([`Session::gather_end_on_root`]); the next step drops it.
    end: Option<summary::GatheredEnd>,
}

impl Session {
    pub fn new(specimen: Specimen, options: &RunOptions) -> Result<Session, SessionError> {
        let request = specimen.pack_request(options.spheres, options.seed);
        check_memory(request.spheres)?;
        let t0 = Instant::now();
        let report = |stage: &str, f: f64| {
            if let Some(p) = &options.preparation {
                p.set(stage, f);
            }
        };
        report("packing", 0.0);
        let (packing, from_cache) =
            pack_cached_with_progress(&request, &|f| report("packing", 0.8 * f))?;
        let packing_seconds = t0.elapsed().as_secs_f64();
        let beta = specimen.settings().interaction_range;
        let pstats = stats(&packing, &specimen.envelope(), beta);
        if pstats.max_overlap > beta {
            return Err(SessionError::Overlap {
                file: specimen.origin().to_string(),
                overlap: pstats.max_overlap,
                beta,
            });
        }
        // The statistics' search leaves its buffers in the allocator's heap (solver::heap).
        crate::solver::heap::give_back_freed_memory();
        let alpha_mode = options.alpha.unwrap_or(specimen.alpha());
        let mut calibration = None;
        let alpha_of_mode = match alpha_mode {
            AlphaMode::Value(a) => a,
            AlphaMode::FromPacking => pstats.alpha,
            AlphaMode::CalibrateElastic => {
                report("calibrating alpha on E0", 0.85);
                let c = alpha::calibrate(&specimen, &packing, pstats.alpha)?;
                let a = c.alpha;
                calibration = Some(c);
                a
            }
        };
        // `model.alpha_factor` on top (1 unless a calibration fitted it: the same bits then).
        let alpha = alpha_of_mode * specimen.file().model.alpha_factor;
        report("creating bonds", 0.95);
        let mut settings = *specimen.settings();
        settings.alpha = alpha;
        let particles = Particles::new(
            packing.pos,
            packing.radius,
            packing.skin,
            specimen.density(),
        );
        let mut world = match options.stored_for_rank {
            Some((rank, ranks)) if ranks > 1 && specimen.bond_law().is_paper() => {
                World::new_for_rank(particles, *specimen.law(), settings, rank, ranks)
            }
            _ => World::new(particles, *specimen.law(), settings),
        };
        // And the bond search's, before the rig's arrays are added (solver::heap).
        crate::solver::heap::give_back_freed_memory();
        world.set_bond_law(*specimen.bond_law());
        let rig = rigs::build(&specimen, &mut world);
        let ae = specimen
            .file()
            .acoustic_emission
            .enabled
            .then(|| ae::Tracker::new(ae_windows(&specimen, &world)));
        report("ready", 1.0);
        Ok(Session {
            specimen,
            state: SessionState {
                world,
                rig,
                samples: Vec::new(),
                packing: pstats,
                packing_from_cache: from_cache,
                packing_seconds,
                alpha,
                alpha_mode,
                calibration,
                sample_every: options.sample_every.unwrap_or(50).max(1),
                run_seconds: 0.0,
                stopped: None,
                orientation_bins: options.orientation_bins,
                orientation: Vec::new(),
                ae,
            },
            max_steps: options.max_steps,
            max_strain: options.max_strain,
            rig_seconds: 0.0,
            ae_seconds: 0.0,
            whole_after_advance: true,
            end: None,
        })
    }

    /// The state a checkpoint saves.
    pub fn state(&self) -> &SessionState {
        &self.state
    }

    /// The packing's figures (porosity, N_c, α of Eq. 22, overlaps).
    pub fn packing(&self) -> &PackingStats {
        &self.state.packing
    }

    /// Whether the packing came from the cache, and the seconds it took.
    pub fn packing_source(&self) -> (bool, f64) {
        (self.state.packing_from_cache, self.state.packing_seconds)
    }

    /// α of Eq. 21 the bonds were made with, and how it was set.
    pub fn alpha(&self) -> (f64, AlphaMode) {
        (self.state.alpha, self.state.alpha_mode)
    }

    /// The elastic probes of `alpha = "calibrate-elastic"`.
    pub fn calibration(&self) -> Option<&Calibration> {
        self.state.calibration.as_ref()
    }

    /// Continue the run a checkpoint saved, as it would have gone on: the same specimen (its
    /// text from the checkpoint), the same state, with `options`' stop rules (the other
    /// options of a resumed run are the checkpoint's). A run stopped by its caller (a limit,
    /// Ctrl-C) goes on; the samples so far are kept.
    pub fn resume(checkpoint: Checkpoint, options: &RunOptions) -> Result<Session, SessionError> {
        let specimen = Specimen::parse(&checkpoint.specimen_text, &checkpoint.specimen_origin)?;
        Ok(Session::from_state(specimen, checkpoint.state, options))
    }

    /// Start a new loading from a checkpoint's state: `specimen` (another file, or the same
    /// with other loading) takes over the law's strengths and limits and the loading
    /// programme (stop rules, cycles, rate, a new confinement reached over a ramp), while the
    /// particles, bonds with their history, contacts and platens carry on. The packing, the
    /// stiffness constants and the test must be the checkpoint's.
    pub fn branch(
        checkpoint: Checkpoint,
        specimen: Specimen,
        options: &RunOptions,
    ) -> Result<Session, SessionError> {
        let saved = Specimen::parse(&checkpoint.specimen_text, &checkpoint.specimen_origin)?;
        let differs = |what: &str| SessionError::Branch {
            file: specimen.origin().to_string(),
            checkpoint: saved.origin().to_string(),
            what: what.to_string(),
        };
        let (a, b) = (&saved.file(), &specimen.file());
        if a.test != b.test {
            return Err(differs("the test"));
        }
        if !same(&a.geometry, &b.geometry) {
            return Err(differs("[geometry]"));
        }
        if !same(&a.packing, &b.packing) {
            return Err(differs("[packing]"));
        }
        let (ma, mb) = (&a.material, &b.material);
        if (ma.density_g_cc, ma.young_modulus_gpa, ma.poisson_ratio)
            != (mb.density_g_cc, mb.young_modulus_gpa, mb.poisson_ratio)
        {
            return Err(differs("the density, E0 or ν of [material]"));
        }
        let (da, db) = (&a.model, &b.model);
        if !same(&da.alpha, &db.alpha)
            || (da.interaction_range, da.local_damping) != (db.interaction_range, db.local_damping)
            || da.local_damping_reading != db.local_damping_reading
        {
            return Err(differs("α, β, ξ or the damping reading of [model]"));
        }
        if saved.bond_law() != specimen.bond_law() {
            return Err(differs("[bond_law]"));
        }
        let mut session = Session::from_state(saved, checkpoint.state, options);
        session.state.world.set_law(*specimen.law());
        session
            .state
            .rig
            .reprogramme(&specimen, &mut session.state.world);
        session.specimen = specimen;
        Ok(session)
    }

    fn from_state(specimen: Specimen, mut state: SessionState, options: &RunOptions) -> Session {
        // A resumed run goes on whatever stopped it.
        state.stopped = None;
        Session {
            specimen,
            state,
            max_steps: options.max_steps,
            max_strain: options.max_strain,
            rig_seconds: 0.0,
            ae_seconds: 0.0,
            whole_after_advance: true,
            end: None,
        }
    }

    pub fn world(&self) -> &World {
        &self.state.world
    }

    /// Run this session as rank `exchange.rank()` of a distributed run: every rank must hold
    /// the same session (one built it and sent it, [`checkpoint::to_bytes`]) and advance it by
    /// the same steps. Samples, summaries and the world read between `advance` calls are the
    /// single process's, bit for bit, on every rank.
    pub fn distribute(&mut self, exchange: std::sync::Arc<dyn crate::solver::Exchange>) {
        self.state.world.distribute(exchange);
    }

    /// Whether [`Session::advance`] leaves a distributed world whole (the default) or as its
    /// steps left it — each rank's own spheres, bonds and contacts current, the others' not —
    /// for a caller that reads only the samples between chunks (a run writing its CSV and
    /// summary) and calls [`Session::synchronise`] before anything else reads the world
    /// (reading it stale panics rather than giving wrong numbers). In one process, nothing.
    pub fn set_whole_after_advance(&mut self, whole: bool) {
        self.whole_after_advance = whole;
        if whole {
            self.state.world.synchronise();
        }
    }

    /// Bring a distributed world whole on every rank (a collective: every rank calls it at
    /// the same step). Cheap when it is whole already; nothing in one process.
    pub fn synchronise(&mut self) {
        self.state.world.synchronise();
    }

    /// Bring a distributed world whole on rank 0 only ([`World::synchronise_on_root`]): for
    /// the end of a run whose other ranks read nothing of it (a collective; nothing in one
    /// process).
    pub fn synchronise_on_root(&mut self) {
        self.state.world.synchronise_on_root();
    }

    /// A distributed world's synchronisations in blocks of about `spheres` spheres
    /// ([`World::set_sync_block`]; the bits do not change).
    pub fn set_sync_block(&mut self, spheres: usize) {
        self.state.world.set_sync_block(spheres);
    }

    /// Whether this session can run across ranks: a registered bond law runs in one process
    /// only (its couples and the spheres' orientations are not exchanged between ranks).
    pub fn check_distributable(&self) -> Result<(), String> {
        let law = self.state.world.bond_law();
        if law.is_paper() {
            Ok(())
        } else {
            Err(format!(
                "{}: bond_law `{}` runs in one process only; run it without mpirun (threads: \
                 --threads)",
                self.specimen.origin(),
                law.keyword()
            ))
        }
    }

    pub fn rig(&self) -> &AnyRig {
        &self.state.rig
    }

    pub fn samples(&self) -> &[Sample] {
        &self.state.samples
    }

    /// The test ended (its programme, a stop rule, an instability or [`Session::stop`]).
    pub fn finished(&self) -> bool {
        self.state.rig.finished() || self.state.stopped.is_some()
    }

    /// Why the run stopped before its programme ended, if it did.
    pub fn stopped_reason(&self) -> Option<&str> {
        self.state.stopped.as_deref()
    }

    /// Run until the test ends: its loading programme, or a stop rule of the run options
    /// (`max_steps`, `max_strain`). On instability the session stops, keeps its samples and
    /// returns the error.
    pub fn run_to_end(&mut self) -> Result<(), Instability> {
        while self.advance(1000)? == Progress::Running {}
        Ok(())
    }

    /// Run up to `steps` steps (fewer if the test ends or a stop rule of the run options
    /// applies). On instability the session stops, keeps its samples and returns the error.
    pub fn advance(&mut self, steps: u64) -> Result<Progress, Instability> {
        let t0 = Instant::now();
        self.end = None;
        let mut result = Ok(Progress::Running);
        for _ in 0..steps {
            if self.finished() {
                result = Ok(Progress::Finished);
                break;
            }
            let t = Instant::now();
            self.state.rig.drive(&mut self.state.world);
            self.rig_seconds += t.elapsed().as_secs_f64();
            if let Err(e) = self.state.world.step() {
                self.state.stopped = Some(e.to_string());
                result = Err(e);
                break;
            }
            if let Some(ae) = self.state.ae.as_mut() {
                let t = Instant::now();
                ae.after_step(&mut self.state.world);
                self.ae_seconds += t.elapsed().as_secs_f64();
            }
            let step = self.state.world.step_count();
            if step.is_multiple_of(self.state.sample_every) || self.state.rig.finished() {
                let t = Instant::now();
                // A rig measures by ordered reductions (Rig::measure); the orientation study
                // reads every bond, so a distributed world is brought whole for it alone.
                if self.state.orientation_bins.is_some() {
                    self.state.world.synchronise();
                }
                self.take_sample();
                self.rig_seconds += t.elapsed().as_secs_f64();
            }
            if let Some(m) = self.max_steps
                && step >= m
            {
                self.stop(&format!("the step limit was reached ({m} steps)"));
            }
        }
        if matches!(result, Ok(Progress::Running)) && self.finished() {
            result = Ok(Progress::Finished);
        }
        // Whoever reads the session next (outputs, a summary) sees the whole world, unless the
        // caller reads only the samples until it synchronises.
        if self.whole_after_advance {
            self.state.world.synchronise();
        }
        self.state.run_seconds += t0.elapsed().as_secs_f64();
        result
    }

    fn take_sample(&mut self) {
        let s = self.state.rig.measure(&self.state.world);
        self.state.samples.push(s);
        if let Some(ae) = self.state.ae.as_mut() {
            let profile = self.state.rig.profile();
            ae.on_sample(s.step, profile.strain_of(&s), profile.stress_mpa(&s));
        }
        if let Some(bins) = self.state.orientation_bins {
            let stress = self.state.rig.profile().stress_mpa(&s);
            if self.state.orientation.last().is_none_or(|o| stress > o.0) {
                let study = orientation_study(&self.state.world, self.state.rig.axis(), bins);
                self.state.orientation.push((stress, s, study));
            }
        }
        if let Some(e) = self.max_strain
            && self.state.rig.profile().strain_of(&s) >= e
        {
            self.stop(&format!("the strain limit was reached (axial strain {e})"));
        }
    }

    /// Time in the rig (driving the walls, measuring, sampling) since the session began [s].
    pub fn rig_seconds(&self) -> f64 {
        self.rig_seconds
    }

    /// Time in the acoustic emission's tracking since the session began [s].
    pub fn ae_seconds(&self) -> f64 {
        self.ae_seconds
    }

    /// The acoustic-emission catalogue so far, in the order the events began (empty when the
    /// file turns AE off, and on the ranks but 0 of a distributed run, which do not measure
    /// the events: [`crate::solver::World::receives_probes`]).
    pub fn ae_events(&self) -> Vec<ae::AeEvent> {
        match &self.state.ae {
            Some(t) if self.state.world.receives_probes() => t.events(),
            _ => Vec::new(),
        }
    }

    /// The acoustic emission's tracker (its windows, its counts), if the run records it.
    pub fn ae(&self) -> Option<&ae::Tracker> {
        self.state.ae.as_ref()
    }

    /// Stop the run here (a limit of the caller, an interruption).
    pub fn stop(&mut self, reason: &str) {
        if self.state.stopped.is_none() && !self.state.rig.finished() {
            self.state.stopped = Some(reason.to_string());
        }
    }

    /// The orientation study at half the peak and at the peak (with
    /// `RunOptions::orientation_bins`; `None` without, or before any loading).
    pub fn orientation_report(&self) -> Option<OrientationReport> {
        let (peak, ..) = self.state.orientation.last()?;
        let half = self.state.orientation.iter().find(|o| o.0 >= 0.5 * peak)?;
        let last = self.state.orientation.last()?;
        Some(OrientationReport {
            stages: [("half_peak", half), ("peak", last)]
                .into_iter()
                .map(|(label, (_, s, bins))| (label.to_string(), *s, bins.clone()))
                .collect(),
        })
    }

    pub fn latest(&self) -> Option<&Sample> {
        self.state.samples.last()
    }
    /// Sphere count, bonds, N_c, porosity, α and Δt of the prepared specimen, in one line.
    pub fn setup_line(&self) -> String {
        let w = &self.state.world;
        format!(
            "{} spheres, {} bonds, N_c {:.2}, porosity {:.3}, alpha {:.3} ({}), dt {:.2e} s",
            w.particles().len(),
            w.bonds().len(),
            self.state.packing.coordination,
            self.state.packing.porosity,
            self.state.alpha,
            self.state.alpha_mode.label(),
            w.dt()
        )
    }
}

/// The acoustic emission's windows of `spec` on `world`: the file's λ in mean diameters of the
/// packing, and the time a P wave of E0, ν and ρ needs to cross it.
fn ae_windows(spec: &Specimen, world: &World) -> ae::Windows {
    let r = world.radii();
    let mean_diameter = 2.0 * r.iter().sum::<f64>() / r.len().max(1) as f64;
    let a = &spec.file().acoustic_emission;
    ae::Windows::of(
        a.space_window_diameters,
        a.time_window_crossings,
        mean_diameter,
        ae::p_wave_speed(
            spec.law().young_modulus,
            spec.law().poisson_ratio,
            spec.density(),
        ),
        world.dt(),
    )
}

/// Bytes a sphere takes while a session packs, bonds and steps (measured: the packer's
/// buffers, then the world's particle, bond and contact arrays at N_c ≈ 10).
pub const BYTES_PER_SPHERE: f64 = 1400.0;

/// Refuse up front a request this machine cannot hold (an allocation would abort instead).
fn check_memory(spheres: usize) -> Result<(), SessionError> {
    let need = spheres as f64 * BYTES_PER_SPHERE;
    if let Some(available) = available_memory()
        && need > available
    {
        return Err(SessionError::TooLarge {
            spheres,
            per_sphere: BYTES_PER_SPHERE,
            need_mb: need / 1e6,
            available_mb: available / 1e6,
        });
    }
    Ok(())
}

/// `MemAvailable` of /proc/meminfo [B] (Linux; `None` elsewhere).
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// The process's peak resident memory so far (`VmHWM`, Linux) [B].
pub fn peak_resident_memory() -> Option<f64> {
    proc_status_bytes("VmHWM:")
}

/// This process' resident memory now [bytes] (Linux; `None` elsewhere).
pub fn resident_memory() -> Option<f64> {
    proc_status_bytes("VmRSS:")
}

fn proc_status_bytes(field: &str) -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with(field))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Two sections of specimen files hold the same values.
fn same<T: serde::Serialize>(a: &T, b: &T) -> bool {
    serde_json::to_value(a).ok() == serde_json::to_value(b).ok()
}
