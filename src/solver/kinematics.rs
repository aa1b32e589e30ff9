//! The relative motion of a pair of spheres in one step (Eqs. 26, 34): what every interaction
//! law needs from the particle arrays.

use super::particles::Particles;
use glam::DVec3;

/// What a pair needs from its two particles this step.
#[derive(Clone, Copy)]
pub(crate) struct PairMotion {
    pub n: DVec3,
    pub d: f64,
    /// 1/(r_i + r_j), shared by the contact-point split and the torque arm.
    pub inv_radius_sum: f64,
    pub normal_vel: f64,
    pub shear_increment: DVec3,
    pub twist: f64,
}

#[inline(always)]
pub(crate) fn pair_motion(p: &Particles, i: usize, j: usize, dt: f64) -> PairMotion {
    let dx = p.pos[j] - p.pos[i];
    let d = dx.length();
    // One division and three multiplications instead of three divisions (`DVec3 / f64`).
    let n = dx * d.recip();
    let (ri, rj) = (p.radius[i], p.radius[j]);
    let inv_radius_sum = (ri + rj).recip();
    let (vi, vj) = (p.vel[i], p.vel[j]);
    let (wi, wj) = (p.omega[i], p.omega[j]);
    let dv = vj - vi;
    // Eq. 34b at the mid-step configuration: with the branch vector halfway between x^{n−1}
    // and x^n, the rotational terms ω × r_c·Δt cancel the chord Δ(x_j − x_i) of a rigid
    // rotation to third order in the step's rotation (with the current normal the error is
    // second order and accumulates into a spurious shear force).
    let mid = dx - 0.5 * dv * dt;
    // The contact point splits the centre distance in the ratio of the radii (Fig. 5), so
    // the arms are fractions of the branch vector itself: no length or unit vector needed.
    let arm_i = mid * (ri * inv_radius_sum);
    let arm_j = mid - arm_i;
    let rel = dv - wj.cross(arm_j) - wi.cross(arm_i);
    let inc = (rel - rel.dot(mid) / mid.length_squared() * mid) * dt;
    PairMotion {
        n,
        d,
        inv_radius_sum,
        normal_vel: dv.dot(n),
        shear_increment: inc - inc.dot(n) * n,
        twist: 0.5 * (wi + wj).dot(n) * dt,
    }
}

/// `d/(r_i + r_j)·n × F`: the torque arm of i is r_i·d/(r_i + r_j) along n (Fig. 5).
#[inline]
pub(crate) fn torque_unit(m: &PairMotion, force: DVec3) -> DVec3 {
    m.n.cross(force) * (m.d * m.inv_radius_sum)
}
