//! The uniaxial strain compaction test (§10.1.2, Figs. 12–14): a cylinder in a rigid, smooth
//! cell wall that holds its radius, pressed by the top platen. The wall's radial reaction over
//! its contact area is the lateral stress (Fig. 14); axial minus lateral stress is Fig. 13's
//! differential stress.

use super::{LabTest, Rig, RigCore, base_sample};
use crate::input::{Specimen, TestKind, UscCell};
use crate::lab::platens::RadialGauge;
use crate::lab::analysis::{
    USC_PLATEAU_STRAINS, constrained_elastic, band_mean_mpa, differential_plateau_mpa,
};
use crate::lab::profile::{AXIAL_STRESS, Curve, TestProfile};
use crate::lab::programme::Stage;
use crate::lab::summary::Summary;
use crate::lab::sample::Sample;
use crate::model::wall::PlatenShape;
use crate::solver::{CylinderWall, Hold, EndView, World};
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

/// The axial stress with the wall's lateral stress (Fig. 14) and Fig. 13's differential
/// stress, whose plateau and recovery show the compaction.
const PROFILE: TestProfile = TestProfile::axial(&[
    Curve {
        key: "lateral_stress_mpa",
        label: "lateral stress (wall)",
        title: "lateral (wall)",
        color: [0.85, 0.45, 0.05],
        value: |s| s.lateral_stress_mpa,
        ..AXIAL_STRESS
    },
    Curve {
        key: "differential_stress_mpa",
        label: "differential (axial - lateral)",
        title: "differential",
        color: [0.1, 0.6, 0.3],
        value: |s| s.differential_stress_mpa(),
        ..AXIAL_STRESS
    },
]);

impl LabTest for UniaxialStrainRig {
    fn profile_of(_: TestKind) -> &'static TestProfile {
        &PROFILE
    }

    fn new(spec: &Specimen, world: &mut World) -> UniaxialStrainRig {
        let core = RigCore::new(
            spec,
            world,
            DVec3::Z,
            [PlatenShape::Flat; 2],
            Stage::Loading,
        );
        let env = spec.envelope();
        match spec.file().loading.usc_cell {
            UscCell::SmoothWall => world.boundary_mut().set_cylinder(Some(CylinderWall {
                center: DVec3::ZERO,
                radius: env.radius,
            })),
            UscCell::SkinShell => hold_the_skin_shell(world, env.radius),
        }
        UniaxialStrainRig {
            gauge: RadialGauge::at_mid_height(world, env.height),
            core,
            wall_radius: env.radius,
            section: PI * env.radius * env.radius,
        }
    }
}

/// The authors' oedometric cell: the spheres within three radii of the lateral surface (their
/// centres at ρ ≥ R − 3r) held laterally, those the platens' ends already hold staying so.
fn hold_the_skin_shell(world: &mut World, radius: f64) {
    let p = world.particles();
    let ends = &world.boundary().held;
    let held: Vec<Hold> = (0..p.len())
        .map(|i| {
            let end = ends.get(i).copied().unwrap_or_default();
            if end == Hold::Free && p.pos[i].truncate().length() >= radius - 3.0 * p.radius[i] {
                Hold::Shell
            } else {
                end
            }
        })
        .collect();
    world.boundary_mut().set_held(held, DVec3::Z);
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

    /// Fig. 13's plateau, and the elastic part of Fig. 12 as the constrained modulus and K0:
    /// secants between ¼ and ½ of the strain at which the axial bonds reach LCS1 (no Young
    /// modulus: the wall holds the radial strain).
    fn summarise(
        &self,
        _: &World,
        _: &EndView,
        samples: &[Sample],
        spec: &Specimen,
        summary: &mut Summary,
    ) {
        let elastic_limit = spec.law().limit_compressive_stress[0] / spec.law().young_modulus;
        let constrained =
            constrained_elastic(samples, (0.25 * elastic_limit, 0.5 * elastic_limit));
        summary.usc_plateau_mpa = differential_plateau_mpa(samples, USC_PLATEAU_STRAINS);
        // The same band read as Fig. 12 plots it (the total axial stress) and as Fig. 14 (the
        // lateral stress the wall holds): Fig. 13 is the first minus the second.
        let axial = band_mean_mpa(samples, USC_PLATEAU_STRAINS, |s| s.axial_stress_mpa);
        let lateral = band_mean_mpa(samples, USC_PLATEAU_STRAINS, |s| s.lateral_stress_mpa);
        if let (Some(a), Some(l)) = (axial, lateral) {
            summary.figures.insert("usc_axial_plateau_mpa".into(), a);
            summary.figures.insert("usc_lateral_plateau_mpa".into(), l);
        }
        summary.constrained_modulus_gpa = constrained.map(|c| c.modulus / 1e9);
        summary.lateral_stress_ratio = constrained.map(|c| c.lateral_stress_ratio);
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
