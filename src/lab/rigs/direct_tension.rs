//! The direct tension test (ISRM suggested method for the tensile strength of rock, 1978;
//! ASTM D2936): a cylinder whose end faces are glued to two platens, pulled apart along its
//! axis at a quasi-static rate. The direct tensile strength is the peak of P/(π·R²), P the
//! pull on the platens; the modulus and Poisson ratio in tension are secants between 20 % and
//! 50 % of it on an extensometer over the middle half of the length (as a lab clips one on:
//! the glued ends are rigid, and the platens' displacement over the length gave a modulus
//! 1.27 × as high at 1,200 spheres).
//!
//! The glue: the spheres whose centres lie within [`GLUE_RADII`] of their own radii of a
//! platen's face move with that platen and do not turn ([`Hold::GluedBottom`],
//! [`Hold::GluedTop`]); the platen carries every force on them, so its reaction is the pull.
//! The paper has no direct tension test; §7.1 takes σ_t^f as 1.6 × the BTS, and this test
//! measures what a bond strength σ_t^f gives a specimen in pure tension.
//!
//! Signs: the sample keeps the lab's convention (compression positive), so the axial stress
//! and strain are negative; the profile's stress and strain are the tension and the extension.
//!
//! The same rig pushes the glued platens together for `test = "glued-compression"`: a
//! compression whose ends cannot slide or turn (no platen friction to choose), the loading a
//! bonded-particle code's benchmark imposes by moving its end layers at a set speed — how
//! `tools/lammps-crosscheck` compresses the same cylinder in demlab and LAMMPS. Its stress and
//! strain are the lab's (compression positive).

use super::{LabTest, Rig, RigCore, base_sample};
use crate::input::{Specimen, TestKind};
use crate::lab::analysis::secant_elastic;
use crate::lab::eigen::symmetric_eigen;
use crate::lab::platens::RadialGauge;
use crate::lab::profile::{AXIAL_STRESS, Curve, TestProfile};
use crate::lab::programme::Stage;
use crate::lab::sample::Sample;
use crate::lab::summary::Summary;
use crate::model::wall::PlatenShape;
use crate::solver::{Hold, EndView, World};
use glam::DVec3;
use std::f64::consts::PI;

/// Spheres whose centre is within this many of their radii of a platen's face are glued to
/// it: the layer touching the face (centres one radius off) and the spheres nested in it.
pub const GLUE_RADII: f64 = 2.0;

/// A direct tension rig.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct DirectTensionRig {
    core: RigCore,
    gauge: RadialGauge,
    extensometer: Extensometer,
    /// (extensometer strain, radial strain, tensile stress [MPa]) at every sample, for the
    /// secants of the summary.
    readings: Vec<[f64; 3]>,
    /// Loaded section π·R² [m²].
    section: f64,
    /// +1 pulling the platens apart (direct tension), −1 pushing them together (glued
    /// compression).
    #[serde(default = "pulling")]
    pull: f64,
}

fn pulling() -> f64 {
    1.0
}

/// Two rings of spheres about a quarter and three quarters of the length, whose mean axial
/// positions give the extension of the middle half.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
struct Extensometer {
    lower: Vec<usize>,
    upper: Vec<usize>,
    /// The rings' distance at the start [m].
    length: f64,
}

impl Extensometer {
    /// The spheres within 5 % of the length of either ring's height.
    fn at(world: &World, height: f64) -> Extensometer {
        let p = world.particles();
        let ring = |z: f64| -> Vec<usize> {
            (0..p.len())
                .filter(|&i| (p.pos[i].z - z).abs() < 0.05 * height)
                .collect()
        };
        let mut e = Extensometer {
            lower: ring(0.25 * height),
            upper: ring(0.75 * height),
            length: 0.0,
        };
        e.length = e.distance(world);
        e
    }

    /// The rings' mean heights apart (ordered reductions: a distributed world's ranks each
    /// read their own spheres).
    fn distance(&self, world: &World) -> f64 {
        let mean = |set: &[usize]| {
            world.ordered_sum(set.len(), |k| set[k], |_, x| x.z) / set.len().max(1) as f64
        };
        mean(&self.upper) - mean(&self.lower)
    }

    /// The extension of the middle half since the start over its length [-].
    fn strain(&self, world: &World) -> f64 {
        if self.length > 0.0 {
            self.distance(world) / self.length - 1.0
        } else {
            0.0
        }
    }
}

/// The tension against the extension, from the side.
const PROFILE: TestProfile = TestProfile {
    stress: |s| -s.axial_stress_mpa,
    strain: |s| -s.axial_strain,
    stress_name: "tensile stress",
    stress_symbol: "σ_t",
    x_label: "axial extension [%]",
    y_label: "tensile stress [MPa]",
    x_title: "axial extension [%]",
    // The compressive axial stress and the Fig. 11 ratio do not describe it.
    axial: false,
    curves: &[Curve {
        key: "tensile_stress_mpa",
        label: "tensile stress P/(pi R^2)",
        title: "σ_t = P/(πR²)",
        color: [0.8, 0.1, 0.1],
        value: |s| -s.axial_stress_mpa,
        ..AXIAL_STRESS
    }],
    ..TestProfile::axial(&[])
};

/// Glued-ends compression: the lab's axial stress and strain.
const COMPRESSION_PROFILE: TestProfile = TestProfile::axial(&[]);

impl LabTest for DirectTensionRig {
    fn new(spec: &Specimen, world: &mut World) -> DirectTensionRig {
        let mut core = RigCore::new(
            spec,
            world,
            DVec3::Z,
            [PlatenShape::Flat; 2],
            Stage::Loading,
        );
        core.programme.end_at_the_break();
        let (lo, hi) = core.platens.positions(world);
        let p = world.particles();
        let held = (0..p.len())
            .map(|i| {
                let (z, r) = (p.pos[i].z, p.radius[i]);
                if z - lo <= GLUE_RADII * r {
                    Hold::GluedBottom
                } else if hi - z <= GLUE_RADII * r {
                    Hold::GluedTop
                } else {
                    Hold::Free
                }
            })
            .collect();
        world.boundary_mut().set_held(held, DVec3::Z);
        let env = spec.envelope();
        DirectTensionRig {
            gauge: RadialGauge::at_mid_height(world, env.height),
            extensometer: Extensometer::at(world, env.height),
            readings: Vec::new(),
            core,
            section: PI * env.radius * env.radius,
            pull: if spec.test() == TestKind::GluedCompression {
                -1.0
            } else {
                1.0
            },
        }
    }

    fn profile_of(kind: TestKind) -> &'static TestProfile {
        if kind == TestKind::GluedCompression {
            &COMPRESSION_PROFILE
        } else {
            &PROFILE
        }
    }
}

impl Rig for DirectTensionRig {
    fn kind(&self) -> TestKind {
        if self.pull > 0.0 {
            TestKind::DirectTension
        } else {
            TestKind::GluedCompression
        }
    }

    fn core(&self) -> &RigCore {
        &self.core
    }

    /// Pull (or push): the platens part (or close) at the file's strain rate (reached over five
    /// transits), and stand still when the test is done.
    fn drive(&mut self, world: &mut World) {
        let core = &self.core;
        world.boundary_mut().set_confining_pressure(0.0);
        match core.programme.stage() {
            Stage::Done => core.platens.stop(world),
            _ => {
                let ramp = (core.stage_time(world) / core.accel_time).min(1.0);
                core.platens.drive(world, -self.pull * core.platens.speed() * ramp);
            }
        }
    }

    fn reprogramme(&mut self, spec: &Specimen, world: &mut World) {
        self.core.reprogramme(spec, world);
        self.core.programme.end_at_the_break();
    }

    fn measure(&mut self, world: &World) -> Sample {
        let platens = &self.core.platens;
        let s = base_sample(
            world,
            platens.axial_strain(world),
            self.gauge.strain(world),
            platens.load(world) / self.section,
        );
        // In the test's own sense: extension and tension for a pull, shortening and
        // compression for a push.
        self.readings.push([
            self.pull * self.extensometer.strain(world),
            self.pull * s.radial_strain,
            -self.pull * s.axial_stress_mpa,
        ]);
        self.core.programme.observe(&s);
        s
    }

    /// The crack's plane is read on the broken bonds' present positions.
    fn summary_reads_broken_ends(&self) -> bool {
        true
    }

    /// The modulus and Poisson ratio in tension (secants between 20 % and 50 % of the
    /// strength on the extensometer), the strength over the bonds' σ_t^f, and the crack plane
    /// of the broken bonds.
    fn summarise(
        &self,
        world: &World,
        end: &EndView,
        _: &[Sample],
        spec: &Specimen,
        summary: &mut Summary,
    ) {
        // The secant of the mirrored curve: tension and extension as the positive branch (a
        // radial contraction as a negative radial strain, as a bulge is in compression).
        let mirrored: Vec<Sample> = self
            .readings
            .iter()
            .map(|&[extension, radial, tension]| Sample {
                axial_strain: extension,
                radial_strain: -radial,
                deviatoric_stress_mpa: tension,
                ..Sample::default()
            })
            .collect();
        let (e, nu) = secant_elastic(&mirrored, summary.peak_stress_mpa);
        summary.young_modulus_gpa = e.map(|v| v / 1e9);
        summary.poisson_ratio = nu;
        let figures = &mut summary.figures;
        if self.pull > 0.0 {
            figures.insert(
                "strength_over_bond_tensile_strength".into(),
                summary.peak_stress_mpa * 1e6 / spec.law().tensile_strength,
            );
        }
        if let Some(c) = self.crack(world, end) {
            figures.insert("crack_height_fraction".into(), c.height_fraction);
            figures.insert("crack_tilt_deg".into(), c.tilt_deg);
            figures.insert("crack_spread_fraction".into(), c.spread_fraction);
        }
    }
}

impl DirectTensionRig {
    /// The crack of the bonds broken in `end`, between `world`'s platens.
    pub fn crack(&self, world: &World, end: &EndView) -> Option<Crack> {
        let (lo, hi) = self.core.platens.positions(world);
        let broken: Vec<(DVec3, DVec3)> = end
            .broken_ends()
            .into_iter()
            .map(|[xi, xj]| (0.5 * (xi + xj), (xj - xi).normalize_or_zero()))
            .collect();
        crack_of(&broken, DVec3::Z, lo, hi - lo)
    }
}

/// Where a crack lies and how it is oriented, from its broken bonds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crack {
    /// The median height of the broken bonds above the bottom platen over the length [-].
    pub height_fraction: f64,
    /// The angle between the loading axis and the broken bonds' principal direction (the
    /// eigenvector of Σ n⊗n with the largest eigenvalue, n a broken bond's direction) [°]: a
    /// crack opened by pure tension breaks the bonds along the axis, 0°.
    pub tilt_deg: f64,
    /// The interquartile range of the broken bonds' heights over the length [-]: a clean crack
    /// is thin, distributed damage is not.
    pub spread_fraction: f64,
    /// The broken bonds.
    pub bonds: usize,
}

/// The crack of `broken` bonds (midpoint, unit direction; at least three), heights along
/// `axis` from `base` over `length`.
pub fn crack_of(broken: &[(DVec3, DVec3)], axis: DVec3, base: f64, length: f64) -> Option<Crack> {
    if broken.len() < 3 || length <= 0.0 {
        return None;
    }
    let mut fabric = [[0.0; 3]; 3];
    for (_, n) in broken {
        let n = n.to_array();
        for (r, row) in fabric.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v += n[r] * n[c];
            }
        }
    }
    let (values, vectors) = symmetric_eigen(fabric);
    let k = (0..3).max_by(|&a, &b| values[a].total_cmp(&values[b]))?;
    let direction = DVec3::from_array(vectors[k]).normalize();
    let mut heights: Vec<f64> = broken
        .iter()
        .map(|(m, _)| (m.dot(axis) - base) / length)
        .collect();
    heights.sort_by(f64::total_cmp);
    let quantile = |q: f64| heights[((heights.len() - 1) as f64 * q).round() as usize];
    Some(Crack {
        height_fraction: quantile(0.5),
        tilt_deg: direction.dot(axis).abs().clamp(0.0, 1.0).acos().to_degrees(),
        spread_fraction: quantile(0.75) - quantile(0.25),
        bonds: broken.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bonds_broken_along_the_axis_make_a_crack_across_it() {
        // 101 bonds along z at heights 0.2–0.4 of a unit specimen, and two strays.
        let mut broken: Vec<(DVec3, DVec3)> = (0..=100)
            .map(|k| {
                let x = k as f64 * 0.01;
                (DVec3::new(x, 0.0, 0.2 + 0.002 * k as f64), DVec3::Z)
            })
            .collect();
        broken.push((DVec3::new(0.0, 0.0, 0.9), DVec3::X));
        broken.push((DVec3::new(0.0, 0.0, 0.95), DVec3::Y));
        let c = crack_of(&broken, DVec3::Z, 0.0, 1.0).unwrap();
        assert!(c.tilt_deg < 1e-6, "{c:?}");
        assert!((c.height_fraction - 0.302).abs() < 1e-12, "{c:?}");
        assert!((c.spread_fraction - 0.102).abs() < 1e-9, "{c:?}");
        assert_eq!(c.bonds, 103);
    }

    #[test]
    fn bonds_broken_at_an_angle_give_the_tilt() {
        // Bonds 30° off the axis in the x–z plane, either sense.
        let t = 30f64.to_radians();
        let n = DVec3::new(t.sin(), 0.0, t.cos());
        let broken: Vec<(DVec3, DVec3)> = (0..10)
            .map(|k| (DVec3::new(0.0, 0.0, 0.5), if k % 2 == 0 { n } else { -n }))
            .collect();
        let c = crack_of(&broken, DVec3::Z, 0.0, 1.0).unwrap();
        assert!((c.tilt_deg - 30.0).abs() < 1e-6, "{c:?}");
        assert!((c.height_fraction - 0.5).abs() < 1e-12);
        assert!(crack_of(&broken[..2], DVec3::Z, 0.0, 1.0).is_none());
    }
}
