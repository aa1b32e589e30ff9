//! Frictional contacts between spheres that were never bonded (§7.1 after failure, Eq. 45).

use super::bond::BondForce;
use super::params::LawParams;
use super::shear::coulomb_cap;
use glam::DVec3;

/// Law of a pair that was never bonded: a frictional contact (§7.1 after failure, Eq. 45).
/// Compression-only linear normal force K_n·overlap from touching (d = r_i + r_j), Coulomb
/// friction μ2 on an incremental shear spring, viscous normal force while overlapping.
/// Returns the force on i and the new spring displacement.
pub fn contact_law(
    p: &LawParams,
    kn: f64,
    cn: f64,
    overlap: f64,
    normal_vel: f64,
    shear_disp: DVec3,
    shear_increment: DVec3,
) -> (BondForce, DVec3) {
    if overlap <= 0.0 {
        return (BondForce::default(), DVec3::ZERO);
    }
    let ks = kn * p.shear_ratio();
    let elastic = -kn * overlap;
    // The viscous force may not turn a separating contact into an attractive one.
    let viscous = (cn * normal_vel).min(-elastic);
    let disp = coulomb_cap(
        shear_disp + shear_increment,
        ks,
        p.dynamic_friction,
        -elastic,
    );
    (
        BondForce {
            normal_elastic: elastic,
            normal_viscous: viscous,
            shear: ks * disp,
        },
        disp,
    )
}
