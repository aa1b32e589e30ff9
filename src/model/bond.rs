//! One bond: its constants, its history and the full law of §5–§8 (normal, then shear, then
//! the local viscous force).

use super::geom::BondGeom;
use super::normal::{
    linear_softening_damage, normal_law, secant_factor, tangent_at_plastic_compaction,
};
use super::params::{LawParams, PlasticShear, PostFailureShear};
use super::shear::{coulomb_cap, shear_strength};
use glam::DVec3;

/// Why a bond stopped being cohesive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum BondStatus {
    /// Cohesive, possibly damaged (0 ≤ d_n, d_s < 1).
    #[default]
    Intact = 0,
    /// d_n reached 1 (Eq. 46): no tension, Coulomb friction in shear.
    BrokenTension = 1,
    /// d_s reached 1 (Eq. 46): no tension, Coulomb friction in shear.
    BrokenShear = 2,
}

impl BondStatus {
    #[inline]
    pub fn is_broken(self) -> bool {
        self != BondStatus::Intact
    }
}

/// History of one bond: everything the law needs from previous steps. `repr(C)`: the vector
/// bond pass loads its first 32 bytes (the shear spring and the plastic compaction) and its
/// second (the damages and the envelope shift) as rows.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[repr(C)]
pub struct BondState {
    /// Undamaged elastic shear displacement u_s, kept in the current contact plane [m] (Eq. 34).
    pub shear_disp: DVec3,
    /// Plastic normal compaction δ_p ≥ 0 left by the trilinear law of Fig. 10 [m].
    pub plastic_compaction: f64,
    /// Normal (tension) damage d_n ∈ [0, 1] (Eq. 49a); never decreases.
    pub damage_normal: f64,
    /// Shear damage d_s ∈ [0, 1] (Eq. 49b); never decreases.
    pub damage_shear: f64,
    /// Compaction by which the envelope of Fig. 10 is shifted [m]: 0 unless a triaxial's
    /// hydrostatic stage is read as `HydrostaticStage::ShiftedEnvelope`.
    pub envelope_shift: f64,
    /// The step at which the bond broke (0 while intact): for crack patterns over time.
    pub broken_step: u32,
    pub status: BondStatus,
}

/// The relative motion of a pair in this step.
#[derive(Clone, Copy, Debug)]
pub struct BondKinematics {
    /// u_n = d − d0, positive when opening [m] (Eq. 26).
    pub normal_disp: f64,
    /// Relative normal velocity (v_j − v_i)·n, positive when opening [m/s] (Eq. 26).
    pub normal_vel: f64,
    /// Increment of the shear displacement at the contact point this step, in the contact
    /// plane [m] (Eq. 34b projected as in Eq. 34a).
    pub shear_increment: DVec3,
}

/// Forces of one interaction on particle i.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BondForce {
    /// Elastic (damage/plastic) normal force, + tension [N] (Eqs. 46, 52).
    pub normal_elastic: f64,
    /// Viscous normal force C_n·u̇_n, + tension [N] (Eq. 29).
    pub normal_viscous: f64,
    /// Shear force on particle i [N] (Eqs. 35, 45, 46).
    pub shear: DVec3,
}

impl BondForce {
    #[inline]
    pub fn normal_total(&self) -> f64 {
        self.normal_elastic + self.normal_viscous
    }
}

/// The full law of a bond (intact or broken): normal law, then shear with the strength of the
/// current normal force, then the local viscous force.
///
/// Shear of an intact bond (Eqs. 46, 49b): the undamaged spring displacement u_s accumulates
/// the increments; damage starts at u_s^l = 𝓕_s/K_s with 𝓕_s from the current normal force
/// (Eq. 42), grows linearly to 1 at u_s^l(1 + δ_s) and never decreases; the force is the
/// damaged secant K_s^d·u_s. When d_s or d_n reaches 1 the bond is broken and its shear follows
/// Coulomb's law with μ2 (Eq. 45).
///
/// Viscous force (Eq. 29): C_n·u̇_n acts while the pair is cohesive or in compression; a broken
/// pair that has opened carries nothing.
pub fn bond_law(
    p: &LawParams,
    g: &BondGeom,
    state: &BondState,
    kin: &BondKinematics,
) -> (BondForce, BondState) {
    bond_law_with_shear_ratio(p, p.shear_ratio(), g, state, kin)
}

/// The factor g of [`PlasticShear`] for an intact bond this step: `next` its history after the
/// normal law (plastic compaction, normal damage), `normal_disp` its opening from d0
/// (compression ≤ 0), `tangent_ratio` E_T/E0 of this step's normal law (1 unless loading on a
/// plastic branch).
#[inline(always)]
pub fn shear_degradation(
    p: &LawParams,
    g: &BondGeom,
    next: &BondState,
    normal_disp: f64,
    tangent_ratio: f64,
) -> f64 {
    let (plastic_compaction, damage_normal) = (next.plastic_compaction, next.damage_normal);
    let compressed = normal_disp <= 0.0;
    match p.plastic_shear {
        PlasticShear::StrengthOnly => 1.0,
        PlasticShear::Tangent => tangent_ratio,
        PlasticShear::Authors if compressed => tangent_ratio,
        PlasticShear::Authors => 1.0 - damage_normal,
        PlasticShear::Persistent => {
            let crushed = tangent_at_plastic_compaction(p, g, plastic_compaction);
            if compressed {
                crushed
            } else {
                crushed * (1.0 - damage_normal)
            }
        }
    }
}

/// [`bond_law`] with K_s/K_n = 1/(2(1 + ν)) (Eq. 36) computed once by the caller: the step
/// loop hoists that division out of its bond pass.
#[inline(always)]
pub fn bond_law_with_shear_ratio(
    p: &LawParams,
    shear_ratio: f64,
    g: &BondGeom,
    state: &BondState,
    kin: &BondKinematics,
) -> (BondForce, BondState) {
    let ks = g.kn * shear_ratio;
    let mut next = *state;
    let cohesive = !state.status.is_broken();
    let normal = normal_law(
        p,
        g,
        state.plastic_compaction,
        state.damage_normal,
        state.envelope_shift,
        kin.normal_disp,
        cohesive,
    );
    next.plastic_compaction = normal.plastic_compaction;
    next.damage_normal = normal.damage_normal;
    if cohesive && next.damage_normal >= 1.0 {
        next.status = BondStatus::BrokenTension;
    }
    // The spring displacement is F_s/K_s of the undamaged spring: a reading of §8 that
    // degrades the shear stiffness takes the increment at g·K_s.
    let factor = if cohesive {
        shear_degradation(p, g, &next, kin.normal_disp, normal.tangent_ratio)
    } else {
        1.0
    };
    let shear_disp = if factor < 1.0 {
        state.shear_disp + factor * kin.shear_increment
    } else {
        state.shear_disp + kin.shear_increment
    };
    let compressive = (-normal.force).max(0.0);
    let shear;
    if next.status.is_broken() {
        next.shear_disp = if !cohesive && p.post_failure_shear == PostFailureShear::Frozen {
            // Broken in an earlier step, the authors' code: the spring as it was left,
            // turned onto this step's plane by the caller, neither loaded nor capped.
            state.shear_disp
        } else {
            coulomb_cap(shear_disp, ks, p.dynamic_friction, compressive)
        };
        shear = ks * next.shear_disp;
    } else {
        let strength = shear_strength(p, g, normal.force);
        let trial2 = ks * ks * shear_disp.length_squared();
        // Below the strength (compared squared, no square root) no damage grows: the
        // common case of an intact bond.
        let onset_damage = if strength > 0.0 {
            if trial2 <= strength * strength {
                0.0
            } else {
                linear_softening_damage(trial2.sqrt() / strength, p.softening_shear)
            }
        } else if trial2 > 0.0 {
            1.0
        } else {
            0.0
        };
        next.damage_shear = state.damage_shear.max(onset_damage);
        if next.damage_shear >= 1.0 {
            next.status = BondStatus::BrokenShear;
            next.shear_disp = coulomb_cap(shear_disp, ks, p.dynamic_friction, compressive);
            shear = ks * next.shear_disp;
        } else {
            next.shear_disp = shear_disp;
            shear = ks * secant_factor(next.damage_shear, p.softening_shear) * shear_disp;
        }
    }
    let viscous = if !next.status.is_broken() || normal.force < 0.0 {
        g.cn * kin.normal_vel
    } else {
        0.0
    };
    (
        BondForce {
            normal_elastic: normal.force,
            normal_viscous: viscous,
            shear,
        },
        next,
    )
}

/// The elastic strain energy ½ (F_n²/K_n + F_s²/K_s) a bond holds under its force `f`, split
/// along and across its unit `normal` [J]: the acoustic emission's energy is its change over
/// an event's bonds (YADE's clustered strain-energy model, Caulk 2018).
pub fn strain_energy(f: DVec3, normal: DVec3, kn: f64, ks: f64) -> f64 {
    let fn_ = f.dot(normal);
    let fs2 = (f - fn_ * normal).length_squared();
    0.5 * (fn_ * fn_ / kn + if ks > 0.0 { fs2 / ks } else { 0.0 })
}
