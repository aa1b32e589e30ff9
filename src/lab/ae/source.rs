//! What an acoustic-emission source is, from its moment tensor: the tensor of the force changes
//! around it (Hazzard & Young 2002, "Moment tensors and micromechanical models", IJRMMS 39),
//! its scalar moment and moment magnitude, its decomposition into isotropic, CLVD and
//! double-couple parts (Vavryčuk 2001, 2015) and the source type it makes (Ohtsu 1991's
//! thresholds on the double-couple share). Pure functions: the tests build cracks by hand.

use crate::lab::eigen::symmetric_eigen;
use glam::DVec3;

/// A symmetric moment tensor [N·m].
pub type MomentTensor = [[f64; 3]; 3];

/// One term of a moment tensor: the change `force` of the force a source exerts on the medium
/// at a contact `arm` from the source's centroid: M_ij += ΔF_i R_j (Hazzard & Young 2002).
pub fn add_dipole(m: &mut MomentTensor, force: DVec3, arm: DVec3) {
    let (f, r) = (force.to_array(), arm.to_array());
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            // Symmetrised: a source in equilibrium has a symmetric tensor; the sum over a
            // finite set of contacts is only nearly so.
            *v += 0.5 * (f[i] * r[j] + f[j] * r[i]);
        }
    }
}

/// The scalar moment M0 = (Σ λ_k² / 2)^½ of the tensor's eigenvalues λ_k (Silver & Jordan
/// 1982, as Hazzard & Young 2002 use it) [N·m].
pub fn scalar_moment(m: &MomentTensor) -> f64 {
    let (values, _) = symmetric_eigen(*m);
    (0.5 * values.iter().map(|v| v * v).sum::<f64>()).sqrt()
}

/// The moment magnitude Mw = (2/3)·log10 M0 − 6 (Hanks & Kanamori 1979, M0 in N·m); −∞ for
/// no moment.
pub fn moment_magnitude(m0: f64) -> f64 {
    if m0 > 0.0 {
        2.0 / 3.0 * m0.log10() - 6.0
    } else {
        f64::NEG_INFINITY
    }
}

/// The energy magnitude Me = (2/3)·log10 E − 3.2 (E in J; Kanamori 1977's log E = 1.5 M +
/// 4.8, as YADE's acoustic emission takes it after Scholz 2003); −∞ for no energy.
pub fn energy_magnitude(energy: f64) -> f64 {
    if energy > 0.0 {
        2.0 / 3.0 * energy.log10() - 3.2
    } else {
        f64::NEG_INFINITY
    }
}

/// The tensor's parts (Vavryčuk 2001, 2015): with M_iso = tr M / 3 and the deviatoric
/// eigenvalues, M*_max the largest in magnitude and M*_min the smallest, ε = −M*_min/|M*_max|
/// and M = |M_iso| + |M*_max|: the isotropic share M_iso/M (signed: + opening), the CLVD share
/// 2ε|M*_max|/M (signed) and the double couple 1 − |iso| − |clvd|.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Decomposition {
    pub isotropic: f64,
    pub clvd: f64,
    pub double_couple: f64,
}

/// Split `m` into its isotropic, CLVD and double-couple shares (all 0 for a null tensor).
pub fn decompose(m: &MomentTensor) -> Decomposition {
    let (values, _) = symmetric_eigen(*m);
    let iso = (values[0] + values[1] + values[2]) / 3.0;
    let mut dev = values.map(|v| v - iso);
    dev.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    let (dev_min, dev_max) = (dev[0], dev[2]);
    let total = iso.abs() + dev_max.abs();
    if total <= 0.0 || !total.is_finite() {
        return Decomposition::default();
    }
    let epsilon = if dev_max != 0.0 {
        -dev_min / dev_max.abs()
    } else {
        0.0
    };
    let isotropic = iso / total;
    let clvd = 2.0 * epsilon * dev_max.abs() / total;
    Decomposition {
        isotropic,
        clvd,
        double_couple: (1.0 - isotropic.abs() - clvd.abs()).max(0.0),
    }
}

/// What kind of crack a source is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SourceType {
    /// Opening: a double couple under 40 %, a positive isotropic part.
    Tensile,
    /// Sliding: a double couple of 60 % or more.
    Shear,
    /// Closing: a double couple under 40 %, a negative isotropic part.
    Implosive,
    /// Between: a double couple of 40–60 %.
    Mixed,
}

impl SourceType {
    /// Ohtsu's (1991, SiGMA) reading of the double-couple share: shear from 60 %, tensile (or
    /// implosive, by the isotropic part's sign) below 40 %, mixed between.
    pub fn of(d: &Decomposition) -> SourceType {
        if d.double_couple >= 0.6 {
            SourceType::Shear
        } else if d.double_couple >= 0.4 {
            SourceType::Mixed
        } else if d.isotropic >= 0.0 {
            SourceType::Tensile
        } else {
            SourceType::Implosive
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            SourceType::Tensile => "tensile",
            SourceType::Shear => "shear",
            SourceType::Implosive => "implosive",
            SourceType::Mixed => "mixed",
        }
    }

    /// A colour for pictures and recordings: tensile red, shear blue, implosive green, mixed
    /// amber (the broken bonds' colours of the renders, red tension and blue shear).
    pub fn color(self) -> [f64; 3] {
        match self {
            SourceType::Tensile => [0.85, 0.15, 0.12],
            SourceType::Shear => [0.15, 0.35, 0.85],
            SourceType::Implosive => [0.15, 0.6, 0.25],
            SourceType::Mixed => [0.9, 0.6, 0.1],
        }
    }

    pub const ALL: [SourceType; 4] = [
        SourceType::Tensile,
        SourceType::Shear,
        SourceType::Implosive,
        SourceType::Mixed,
    ];
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tensor of two contacts at ±a along `n` whose forces on the medium change by ±F
    /// along `f`.
    fn pair(n: DVec3, f: DVec3, a: f64, force: f64) -> MomentTensor {
        let mut m = [[0.0; 3]; 3];
        add_dipole(&mut m, f * force, n * a);
        add_dipole(&mut m, -f * force, -n * a);
        m
    }

    #[test]
    fn a_tensile_crack_is_an_opening_dipole() {
        // A bond along x that held 15 N in tension breaks: its spheres push the medium apart.
        let n = DVec3::new(1.0, 2.0, -0.5).normalize();
        let m = pair(n, n, 1e-3, 15.0);
        let d = decompose(&m);
        // A dipole: one third isotropic, two thirds CLVD, no double couple.
        assert!((d.isotropic - 1.0 / 3.0).abs() < 1e-9, "{d:?}");
        assert!((d.clvd - 2.0 / 3.0).abs() < 1e-9, "{d:?}");
        assert!(d.double_couple.abs() < 1e-9, "{d:?}");
        assert_eq!(SourceType::of(&d), SourceType::Tensile);
        // M0 of a dipole λ = 2Fa: 2Fa/√2.
        let m0 = scalar_moment(&m);
        assert!((m0 - 2.0 * 15.0 * 1e-3 / 2f64.sqrt()).abs() < 1e-12, "{m0}");
        assert!((moment_magnitude(m0) - (2.0 / 3.0 * m0.log10() - 6.0)).abs() < 1e-12);
        // A closing crack is its opposite.
        let closing = pair(n, n, 1e-3, -15.0);
        assert_eq!(SourceType::of(&decompose(&closing)), SourceType::Implosive);
    }

    #[test]
    fn a_shear_crack_is_a_double_couple() {
        // Forces across the bond (along s), arms along it (n): a pure double couple.
        let n = DVec3::new(0.0, 0.6, 0.8);
        let s = DVec3::new(1.0, 0.0, 0.0);
        let m = pair(n, s, 1e-3, 10.0);
        let d = decompose(&m);
        assert!(d.isotropic.abs() < 1e-9 && d.clvd.abs() < 1e-9, "{d:?}");
        assert!((d.double_couple - 1.0).abs() < 1e-9, "{d:?}");
        assert_eq!(SourceType::of(&d), SourceType::Shear);
        // Eigenvalues ±Fa: M0 = Fa.
        assert!((scalar_moment(&m) - 10.0 * 1e-3).abs() < 1e-12);
    }

    #[test]
    fn a_crack_opening_while_it_slides_is_mixed_or_by_its_larger_part() {
        let n = DVec3::Z;
        let mut m = pair(n, n, 1.0, 1.0);
        let shear = pair(n, DVec3::X, 1.0, 1.0);
        for (row, s) in m.iter_mut().zip(shear) {
            for (v, w) in row.iter_mut().zip(s) {
                *v += w;
            }
        }
        let d = decompose(&m);
        assert!((d.isotropic.abs() + d.clvd.abs() + d.double_couple - 1.0).abs() < 1e-9);
        assert!(d.isotropic > 0.0 && d.double_couple > 0.0, "{d:?}");
        // No moment, no parts.
        assert_eq!(decompose(&[[0.0; 3]; 3]), Decomposition::default());
        assert_eq!(moment_magnitude(0.0), f64::NEG_INFINITY);
        assert!((energy_magnitude(1.0) + 3.2).abs() < 1e-12);
    }
}
