//! The Brazilian tensile strength test (§10.1.3, Figs. 20–21, 24, 27): a disc (axis z, its
//! height the thickness t) loaded across a diameter D along y; the splitting opens in x.
//! σ_t = 2P/(π·D·t) with P the platen load. The disc sits between flat platens (the paper's
//! DEM), curved jaws of radius 1.5 R (ISRM suggested method) or flat platens on bearing strips
//! (ASTM C496), as `loading.brazilian_loading` says.

use super::{LabTest, Rig, RigCore, base_sample};
use crate::input::{BrazilianLoading, Specimen, TestKind};
use crate::lab::profile::{AXIAL_STRESS, Curve, TestProfile, count};
use crate::lab::programme::Stage;
use crate::lab::sample::Sample;
use crate::model::wall::PlatenShape;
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

/// A disc: σ_t against the platen displacement over the diameter, seen face-on.
const PROFILE: TestProfile = TestProfile {
    stress: |s| s.bts_stress_mpa,
    stress_name: "sigma_t",
    stress_symbol: "σ_t",
    x_label: "platen displacement / diameter [%]",
    y_label: "sigma_t [MPa]",
    x_title: "platen displacement / D [%]",
    axial: false,
    face_on: true,
    curves: &[
        Curve {
            key: "bts_stress_mpa",
            label: "sigma_t = 2P/(pi D t)",
            title: "σ_t = 2P/(πDt)",
            color: [0.8, 0.1, 0.1],
            value: |s| s.bts_stress_mpa,
            ..AXIAL_STRESS
        },
        count("bts_load_n", |s| s.bts_load_n),
    ],
    ..TestProfile::axial(&[])
};

impl LabTest for BrazilianRig {
    fn new(spec: &Specimen, world: &mut World) -> BrazilianRig {
        let shape = face(spec);
        BrazilianRig {
            core: RigCore::new(spec, world, DVec3::Y, [shape; 2], Stage::Loading),
            diameter: 2.0 * spec.envelope().radius,
            thickness: spec.envelope().height,
        }
    }

    fn profile_of(_: TestKind) -> &'static TestProfile {
        &PROFILE
    }
}

/// The face the file's loading puts on both platens.
fn face(spec: &Specimen) -> PlatenShape {
    let l = &spec.file().loading;
    let radius = spec.envelope().radius;
    match l.brazilian_loading {
        BrazilianLoading::Flat => PlatenShape::Flat,
        BrazilianLoading::CurvedJaws => PlatenShape::CurvedJaw {
            radius: l.jaw_radius_ratio * radius,
            axis: DVec3::Z,
            half_angle: l.jaw_half_angle_deg.to_radians(),
        },
        BrazilianLoading::BearingStrips => PlatenShape::Strip {
            half_width: l.strip_width_ratio * radius,
            lateral: DVec3::X,
            stiffness_per_area: l.strip_modulus_gpa * 1e9 / (l.strip_thickness_mm * 1e-3),
        },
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

    fn reprogramme(&mut self, spec: &Specimen, world: &mut World) {
        self.core.reprogramme(spec, world);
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
