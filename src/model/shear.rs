//! Shear at an interface: strength (Eq. 42, Fig. 7), Coulomb friction (Eq. 45) and the
//! objective update of a stored shear spring as the pair turns.

use super::geom::BondGeom;
use super::params::{FailureCriterion, LawParams};
use glam::DVec3;

/// Shear strength of an intact bond for the current elastic normal force (Eq. 42, Fig. 7).
#[inline(always)]
pub fn shear_strength(p: &LawParams, g: &BondGeom, normal_elastic: f64) -> f64 {
    let cohesion = p.shear_strength * g.area;
    if normal_elastic <= 0.0 {
        cohesion + p.static_friction * (-normal_elastic)
    } else {
        match p.failure_criterion {
            FailureCriterion::Uncoupled => cohesion,
            FailureCriterion::Coupled => {
                let tensile = p.tensile_strength * g.area;
                cohesion * (1.0 - normal_elastic / tensile).max(0.0)
            }
        }
    }
}

/// Coulomb friction on a shear spring (Eq. 45): an elastic predictor K_s·u_s capped at
/// μ·|F_nc|. Returns the capped spring displacement (the slip is removed from it).
#[inline(always)]
pub fn coulomb_cap(shear_disp: DVec3, ks: f64, friction: f64, compressive_force: f64) -> DVec3 {
    let limit = friction * compressive_force.max(0.0);
    // Compared squared: the square root is taken only when the spring slips.
    let trial2 = ks * ks * shear_disp.length_squared();
    if trial2 > limit * limit {
        shear_disp * (limit / trial2.sqrt())
    } else {
        shear_disp
    }
}

/// Rotate a stored shear displacement onto the current contact plane (objectivity).
///
/// The vector is projected onto the plane normal to `n` and rescaled to its old length (the
/// rotation that carries the old normal onto the new one, to second order in the step's
/// rotation), then turned about `n` by the pair's mean spin `twist = ½(ω_i + ω_j)·n·Δt`.
/// A rigidly rotating pair thus carries its shear force with it and creates none.
#[inline(always)]
pub fn rotate_onto_plane(shear_disp: DVec3, n: DVec3, twist: f64) -> DVec3 {
    let len2 = shear_disp.length_squared();
    if len2 == 0.0 {
        return shear_disp;
    }
    let along = shear_disp.dot(n);
    let projected = shear_disp - along * n;
    let plen2 = projected.length_squared();
    if plen2 == 0.0 {
        return DVec3::ZERO;
    }
    // Rescale by sqrt(len2/plen2) = sqrt(1 + x), x = along²/plen2. In a step the normal
    // turns by ~1e-6 rad, so x ~ 1e-12: the series to x² is exact in f64 below 1e-5 and
    // needs no square root.
    let x = along * along / plen2;
    let scale = if x < 1e-5 {
        1.0 + 0.5 * x * (1.0 - 0.25 * x)
    } else {
        (1.0 + x).sqrt()
    };
    let v = projected * scale;
    if twist == 0.0 {
        v
    } else {
        // The twist of one step is tiny (|ω·n|Δt ≈ 1e-6 rad): Taylor terms to t⁵ are exact
        // in f64 below 1e-3 rad and cheaper than sin_cos.
        let (s, c) = if twist.abs() < 1e-3 {
            let t2 = twist * twist;
            (
                twist * (1.0 - t2 / 6.0 * (1.0 - t2 / 20.0)),
                1.0 - 0.5 * t2 * (1.0 - t2 / 12.0),
            )
        } else {
            twist.sin_cos()
        };
        v * c + n.cross(v) * s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_onto_plane_keeps_length_and_orthogonality() {
        let v = DVec3::new(1.0, 2.0, 0.0);
        let n = DVec3::new(0.01, -0.02, 1.0).normalize();
        let r = rotate_onto_plane(v, n, 0.3);
        assert!((r.length() - v.length()).abs() < 1e-12);
        assert!(r.dot(n).abs() < 1e-12);
    }
}
