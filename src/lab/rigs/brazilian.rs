//! The Brazilian tensile strength test (§10.1.3, Figs. 20–21, 24, 27): a disc (axis z, its
//! height the thickness t) loaded across a diameter D along y by two flat platens; the
//! splitting opens in x. σ_t = 2P/(π·D·t) with P the platen load.

use super::{Rig, RigCore, base_sample};
use crate::input::{Specimen, TestKind};
use crate::lab::programme::Stage;
use crate::lab::sample::Sample;
use crate::solver::World;
use glam::DVec3;
use std::f64::consts::PI;

/// A BTS rig.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct BrazilianRig {
    core: RigCore,
    /// Disc diameter [m].
    diameter: f64,
    /// Disc thickness [m].
    thickness: f64,
}

impl BrazilianRig {
    pub fn new(spec: &Specimen, world: &mut World) -> BrazilianRig {
        BrazilianRig {
            core: RigCore::new(spec, world, DVec3::Y, Stage::Loading),
            diameter: 2.0 * spec.envelope.radius,
            thickness: spec.envelope.height,
        }
    }
}

impl Rig for BrazilianRig {
    fn kind(&self) -> TestKind {
        TestKind::Bts
    }

    fn core(&self) -> &RigCore {
        &self.core
    }

    fn drive(&mut self, world: &mut World) {
        self.core.drive_unconfined(world);
    }

    fn measure(&mut self, world: &World) -> Sample {
        let platens = &self.core.platens;
        let load = platens.load(world);
        let mut s = base_sample(world, platens.axial_strain(world), 0.0, 0.0);
        s.bts_load_n = load;
        s.bts_stress_mpa = 2.0 * load / (PI * self.diameter * self.thickness) / 1e6;
        // The disc carries no axial stress in the cylinder sense.
        s.axial_stress_mpa = 0.0;
        s.deviatoric_stress_mpa = 0.0;
        self.core.programme.observe(&s);
        s
    }
}
