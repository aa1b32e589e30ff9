//! One run of one lab test: the API the command line and the desktop lab share.
//!
//! `Session::new` packs (or loads the cached packing), creates the bonds and the rig;
//! `advance` runs steps and samples; `summary` gives the end figures. Neither face reaches
//! into the solver: they read `samples()`, `world()` (read-only) and `summary()`.

use crate::lab::{Rig, Sample, Summary, secant_elastic};
use crate::pack::{PackingStats, pack_cached, stats};
use crate::particles::Particles;
use crate::specimen::Specimen;
use crate::world::{Instability, World};
use std::time::Instant;

/// Overrides of a specimen file for one run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub spheres: Option<usize>,
    pub seed: Option<u64>,
    /// Take a sample every this many steps (default 50).
    pub sample_every: Option<u64>,
    /// α of Eq. 21 instead of the file's.
    pub alpha: Option<AlphaOverride>,
}

/// An α given on the command line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaOverride {
    /// Eq. 22 on the packing.
    FromPacking,
    Value(f64),
}

/// Parse an α override: "from-packing" (Eq. 22) or a positive number.
pub fn parse_alpha(text: &str) -> Result<AlphaOverride, String> {
    if text == "from-packing" {
        return Ok(AlphaOverride::FromPacking);
    }
    match text.parse::<f64>() {
        Ok(a) if a > 0.0 && a.is_finite() => Ok(AlphaOverride::Value(a)),
        _ => Err(format!(
            "--alpha {text}: must be a number > 0 or \"from-packing\" (Eq. 22)"
        )),
    }
}

/// Errors of a session.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error(transparent)]
    Pack(#[from] crate::pack::PackError),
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
}

/// What `advance` ended with.
#[derive(Clone, Debug, PartialEq)]
pub enum Progress {
    Running,
    Finished,
}

pub struct Session {
    pub specimen: Specimen,
    world: World,
    rig: Rig,
    samples: Vec<Sample>,
    pub packing: PackingStats,
    pub packing_from_cache: bool,
    pub packing_seconds: f64,
    pub alpha: f64,
    sample_every: u64,
    run_seconds: f64,
    stopped: Option<String>,
}

impl Session {
    pub fn new(specimen: Specimen, options: &RunOptions) -> Result<Session, SessionError> {
        let request = specimen.pack_request(options.spheres, options.seed);
        let t0 = Instant::now();
        let (packing, from_cache) = pack_cached(&request)?;
        let packing_seconds = t0.elapsed().as_secs_f64();
        let beta = specimen.settings.interaction_range;
        let pstats = stats(&packing, &specimen.envelope, beta);
        if pstats.max_overlap > beta {
            return Err(SessionError::Overlap {
                file: specimen.origin.clone(),
                overlap: pstats.max_overlap,
                beta,
            });
        }
        let alpha = match options.alpha {
            Some(AlphaOverride::Value(a)) => a,
            Some(AlphaOverride::FromPacking) => pstats.alpha,
            None => specimen.alpha.unwrap_or(pstats.alpha),
        };
        let mut settings = specimen.settings;
        settings.alpha = alpha;
        let particles = Particles::new(packing.pos, packing.radius, packing.skin, specimen.density);
        let mut world = World::new(particles, specimen.law, settings);
        let rig = Rig::new(&specimen, &mut world);
        Ok(Session {
            specimen,
            world,
            rig,
            samples: Vec::new(),
            packing: pstats,
            packing_from_cache: from_cache,
            packing_seconds,
            alpha,
            sample_every: options.sample_every.unwrap_or(50).max(1),
            run_seconds: 0.0,
            stopped: None,
        })
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    pub fn finished(&self) -> bool {
        self.rig.finished() || self.stopped.is_some()
    }

    /// Run up to `steps` steps (fewer if the test ends). On instability the session stops,
    /// keeps its samples and returns the error.
    pub fn advance(&mut self, steps: u64) -> Result<Progress, Instability> {
        let t0 = Instant::now();
        let mut result = Ok(Progress::Running);
        for _ in 0..steps {
            if self.finished() {
                result = Ok(Progress::Finished);
                break;
            }
            self.rig.drive(&mut self.world);
            if let Err(e) = self.world.step() {
                self.stopped = Some(e.to_string());
                result = Err(e);
                break;
            }
            if self.world.step_count.is_multiple_of(self.sample_every) || self.rig.finished() {
                let s = self.rig.measure(&self.world);
                self.samples.push(s);
            }
        }
        if matches!(result, Ok(Progress::Running)) && self.finished() {
            result = Ok(Progress::Finished);
        }
        self.run_seconds += t0.elapsed().as_secs_f64();
        result
    }

    /// Stop the run here (a step or strain limit of the caller).
    pub fn stop(&mut self, reason: &str) {
        if self.stopped.is_none() && !self.rig.finished() {
            self.stopped = Some(reason.to_string());
        }
    }

    pub fn latest(&self) -> Option<&Sample> {
        self.samples.last()
    }

    pub fn summary(&self) -> Summary {
        let kind = self.specimen.test();
        let peak = self.rig.peak_stress_mpa;
        let (e, nu) = secant_elastic(&self.samples, kind, peak);
        let (bt, bs) = self.world.bonds.broken_counts();
        Summary {
            specimen: self.specimen.name().to_string(),
            test: kind.label().to_string(),
            peak_stress_mpa: peak,
            strain_at_peak: self.rig.strain_at_peak,
            young_modulus_gpa: e.map(|v| v / 1e9),
            poisson_ratio: nu,
            broken_bonds_tension: bt,
            broken_bonds_shear: bs,
            bonds: self.world.bonds.len(),
            spheres: self.world.particles.len(),
            steps: self.world.step_count,
            dt_s: self.world.dt,
            wall_s: self.run_seconds,
            alpha: self.alpha,
            porosity: self.packing.porosity,
            coordination: self.packing.coordination,
            confinement_mpa: self.specimen.confinement / 1e6,
            confinement_area_factor: self.rig.confinement_area_factor,
            finished: self.rig.finished(),
            stopped_reason: self.stopped.clone(),
        }
    }
}
