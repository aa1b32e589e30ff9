//! `alpha = "calibrate-elastic"`: α of Eq. 21 such that the packing's elastic modulus is E0.

use super::SessionError;
use crate::input::Specimen;
use crate::lab::{Rig, rigs};
use crate::packing::Packing;
use crate::solver::{Particles, World};

/// The result of `alpha = "calibrate-elastic"`.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Calibration {
    pub alpha: f64,
    /// (α tried, Young modulus measured [Pa]) per probe.
    pub probes: Vec<(f64, f64)>,
}

/// Young modulus of the packing with effective-area factor `alpha`, from a uniaxial elastic
/// probe: strengths and compressive limits removed, frictionless platens, no confinement,
/// compressed to 3e-4 axial strain at the file's rate; secant between 1e-4 and 2.9e-4.
fn elastic_probe(spec: &Specimen, packing: &Packing, alpha: f64) -> f64 {
    let probe = spec.elastic_probe();
    let mut settings = *probe.settings();
    settings.alpha = alpha;
    let particles = Particles::new(
        packing.pos.clone(),
        packing.radius.clone(),
        packing.skin.clone(),
        spec.density(),
    );
    let mut world = World::new(particles, *probe.law(), settings);
    let mut rig = rigs::build(&probe, &mut world);
    let mut samples = Vec::new();
    while !rig.finished() && world.step_count() < 1_000_000 {
        rig.drive(&mut world);
        if world.step().is_err() {
            break;
        }
        samples.push(rig.measure(&world));
    }
    let at = |e: f64| {
        samples
            .iter()
            .find(|s| s.axial_strain >= e)
            .map(|s| (s.axial_strain, s.axial_stress_mpa * 1e6))
    };
    match (at(1e-4), at(2.9e-4)) {
        (Some((e1, s1)), Some((e2, s2))) if e2 > e1 => (s2 - s1) / (e2 - e1),
        _ => f64::NAN,
    }
}

/// α that makes the probe's modulus E0. The modulus is proportional to α but for the platen
/// contacts (whose stiffness does not scale with α), so two fixed-point updates suffice.
pub(super) fn calibrate(
    spec: &Specimen,
    packing: &Packing,
    start: f64,
) -> Result<Calibration, SessionError> {
    let mut alpha = start;
    let mut probes = Vec::new();
    for _ in 0..2 {
        let e = elastic_probe(spec, packing, alpha);
        probes.push((alpha, e));
        if !(e.is_finite() && e > 0.0) {
            return Err(SessionError::Calibration {
                file: spec.origin().to_string(),
                modulus: e,
            });
        }
        alpha *= spec.law().young_modulus / e;
    }
    Ok(Calibration { alpha, probes })
}
