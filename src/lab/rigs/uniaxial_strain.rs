//! The uniaxial strain compaction test (§10.1.2, Figs. 12–14): a cylinder in a rigid, smooth
//! cell wall that holds its radius, pressed by the top platen. The wall's radial reaction over
//! its contact area is the lateral stress (Fig. 14); axial minus lateral stress is Fig. 13's
//! differential stress.

use super::{Rig, RigCore, base_sample};
use crate::input::{Specimen, TestKind};
use crate::lab::platens::RadialGauge;
use crate::lab::programme::Stage;
use crate::lab::sample::Sample;
use crate::model::wall::PlatenShape;
use crate::solver::{CylinderWall, World};
use glam::DVec3;
use std::f64::consts::PI;

/// A USC rig.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct UniaxialStrainRig {
    core: RigCore,
    gauge: RadialGauge,
    /// The cell wall's radius: the specimen's [m].
    wall_radius: f64,
    /// Loaded section π·R² [m²].
    section: f64,
}

impl UniaxialStrainRig {
    pub fn new(spec: &Specimen, world: &mut World) -> UniaxialStrainRig {
        let core = RigCore::new(
            spec,
            world,
            DVec3::Z,
            [PlatenShape::Flat; 2],
            Stage::Loading,
        );
        let env = spec.envelope;
        world.boundary_mut().set_cylinder(Some(CylinderWall {
            center: DVec3::ZERO,
            radius: env.radius,
        }));
        UniaxialStrainRig {
            gauge: RadialGauge::at_mid_height(world, env.height),
            core,
            wall_radius: env.radius,
            section: PI * env.radius * env.radius,
        }
    }
}

impl Rig for UniaxialStrainRig {
    fn kind(&self) -> TestKind {
        TestKind::Usc
    }

    fn core(&self) -> &RigCore {
        &self.core
    }

    fn drive(&mut self, world: &mut World) {
        self.core.drive_unconfined(world);
    }

    fn reprogramme(&mut self, spec: &Specimen, world: &mut World) {
        self.core.reprogramme(spec, world);
    }

    fn measure(&mut self, world: &World) -> Sample {
        let platens = &self.core.platens;
        let gap = platens.gap(world);
        let mut s = base_sample(
            world,
            platens.axial_strain(world),
            self.gauge.strain(world),
            platens.load(world) / self.section,
        );
        s.lateral_stress_mpa =
            world.reactions().cylinder_radial / (2.0 * PI * self.wall_radius * gap) / 1e6;
        self.core.programme.observe(&s);
        s
    }
}
