//! The critical time step of a world whose bonds follow a registered law
//! ([`crate::model::laws`]): Eqs. 12–14 with the law's springs and dashpots.

use super::World;
use crate::model::laws::PairBodies;
use glam::{DQuat, DVec3};
use rayon::prelude::*;

/// Δt of Eq. 13 for a mode of stiffness `k` and dashpot `c` on inertia `m`, each summed over a
/// sphere's bonds and doubled (neighbours moving in opposition: the Gershgorin bound of the
/// assembled system): ω² = 2k/m, ζ = 2c/(2mω).
fn mode_step(k: f64, c: f64, m: f64) -> f64 {
    if k <= 0.0 && c <= 0.0 {
        return f64::INFINITY;
    }
    let omega = (2.0 * k / m).sqrt();
    let zeta = if omega > 0.0 {
        c / (m * omega)
    } else {
        f64::INFINITY
    };
    if zeta.is_finite() {
        2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta)
    } else {
        // Dashpots alone: the explicit scheme's limit Δt < m/c.
        m / (2.0 * c)
    }
}

impl World {
    /// Critical time step with a registered law: per sphere, the translational mode (its
    /// bonds' normal or shear spring, the wall's) and the rotational one (the shear spring's
    /// moment at half the centre distance, as the law applies it, and the bending or twisting
    /// spring), each with its dashpots (Eq. 13). The law's dashpots, not ξ, damp its bonds; ξ
    /// still damps the walls.
    pub(super) fn registered_law_time_step(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .into_par_iter()
            .map(|i| {
                let wall = self.wall_stiffness(p.radius[i]);
                let mut kt = wall;
                let (mut kr, mut ct, mut cr) = (0.0, 0.0, 0.0);
                for b in self.bonds_of(i) {
                    let g = self.bonds.geom(b);
                    let [a, c] = self.bonds.pairs[b];
                    let (a, c) = (a as usize, c as usize);
                    let bodies = PairBodies {
                        pos: [p.pos[a], p.pos[c]],
                        vel: [DVec3::ZERO; 2],
                        omega: [DVec3::ZERO; 2],
                        orientation: [DQuat::IDENTITY; 2],
                        radius: [p.radius[a], p.radius[c]],
                        mass: [p.mass[a], p.mass[c]],
                    };
                    let Some(k) = self.bond_law.stiffness(&self.law, &g, &bodies) else {
                        continue;
                    };
                    let half = 0.5 * g.d0;
                    kt += k.normal.max(k.shear);
                    kr += k.shear * half * half + k.bending.max(k.twisting);
                    ct += k.dashpot;
                    cr += k.rotational_dashpot;
                }
                let wall_damping = 2.0 * self.settings.local_damping * (wall * p.mass[i]).sqrt();
                mode_step(kt, ct + wall_damping, p.mass[i]).min(mode_step(kr, cr, p.inertia[i]))
            })
            .reduce(|| f64::INFINITY, f64::min)
    }
}
