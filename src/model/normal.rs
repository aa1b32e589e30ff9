//! The normal law of a bond: elasto-damage in tension (§7, Eqs. 46–49) and the elasto-plastic
//! envelope of Fig. 10 in compression (§8, Eqs. 52–53).

use super::geom::BondGeom;
use super::params::LawParams;

/// Damage reached at normalised displacement `x = u/u^l` for softening parameter δ (Eq. 49):
/// 0 below the onset, (x − 1)/δ on the softening branch, 1 at and beyond u^f = u^l(1 + δ).
/// δ = 0 is brittle: the damage jumps to 1 once the strength is exceeded.
#[inline(always)]
pub fn linear_softening_damage(x: f64, softening: f64) -> f64 {
    if x <= 1.0 {
        0.0
    } else if softening <= 0.0 {
        1.0
    } else {
        ((x - 1.0) / softening).min(1.0)
    }
}

/// Secant stiffness factor K^d/K of a bond with damage d (Eq. 46): the point reached on the
/// softening branch lies at u = u^l(1 + δ·d) with force (1 − d)·𝓕, so
/// K^d/K = (1 − d)/(1 + δ·d). Unloading and reloading follow this secant (Fig. 8).
#[inline(always)]
pub fn secant_factor(damage: f64, softening: f64) -> f64 {
    if damage == 0.0 {
        return 1.0;
    }
    (1.0 - damage).max(0.0) / (1.0 + softening * damage)
}

/// The compressive envelope of Fig. 10 as a force, for a total compressive displacement
/// `delta ≥ 0` measured from d0 (Eqs. 52a, 53). The tangent is K_n0 up to LCS1·Ā, then
/// K_n0/YRC1 up to LCS2·Ā, then K_n0/YRC2 up to LCS3·Ā, then K_n0/YRC3.
///
/// The paper's Fig. 10 is a uniaxial stress–strain curve; at the interface the stress is the
/// normal force over the effective area Ā (Eq. 20), so the breakpoints are LCS_k·Ā.
pub fn compression_envelope(p: &LawParams, g: &BondGeom, delta: f64) -> f64 {
    compression_envelope_and_tangent(p, g, delta).0
}

/// [`compression_envelope`] and the tangent there as E_T/E0 (Eq. 53): 1 on the elastic line,
/// 1/YRC_k on the k-th plastic branch.
pub fn compression_envelope_and_tangent(p: &LawParams, g: &BondGeom, delta: f64) -> (f64, f64) {
    let kn = g.kn;
    let n = [
        p.limit_compressive_stress[0] * g.area,
        p.limit_compressive_stress[1] * g.area,
        p.limit_compressive_stress[2] * g.area,
    ];
    let d1 = n[0] / kn;
    if delta <= d1 {
        return (kn * delta, 1.0);
    }
    let k1 = kn / p.young_reduction[0];
    let d2 = d1 + (n[1] - n[0]) / k1;
    if delta <= d2 {
        return (n[0] + k1 * (delta - d1), 1.0 / p.young_reduction[0]);
    }
    let k2 = kn / p.young_reduction[1];
    let d3 = d2 + (n[2] - n[1]) / k2;
    if delta <= d3 {
        return (n[1] + k2 * (delta - d2), 1.0 / p.young_reduction[1]);
    }
    (
        n[2] + kn / p.young_reduction[2] * (delta - d3),
        1.0 / p.young_reduction[2],
    )
}

/// The envelope of Fig. 10 shifted by `shift` ≥ 0 along the compaction: the elastic line up to
/// δ = shift + LCS1·Ā/K_n0, then Fig. 10's branches measured from (shift, K_n0·shift). With
/// `shift` the compaction a bond had at the start of a triaxial's axial stage, this is "the
/// envelope measured from the state at the start of stage (b)" (§10.1.1; see
/// [`HydrostaticStage::ShiftedEnvelope`](super::HydrostaticStage)). `shift = 0` is Fig. 10
/// itself, to the bit.
#[inline(always)]
pub fn shifted_envelope_and_tangent(
    p: &LawParams,
    g: &BondGeom,
    delta: f64,
    shift: f64,
) -> (f64, f64) {
    let (envelope, tangent) = compression_envelope_and_tangent(p, g, delta - shift);
    (g.kn * shift + envelope, tangent)
}

/// E_T/E0 of the branch of Fig. 10 on which a bond with plastic compaction δ_p last loaded
/// (Eq. 53): δ_p = δ − F(δ)/K_n0 grows along the envelope, so it tells the largest compaction's
/// branch without storing that compaction. 1 for a bond that never yielded.
pub fn tangent_at_plastic_compaction(p: &LawParams, g: &BondGeom, plastic_compaction: f64) -> f64 {
    if plastic_compaction <= 0.0 {
        return 1.0;
    }
    let kn = g.kn;
    let n = [
        p.limit_compressive_stress[0] * g.area,
        p.limit_compressive_stress[1] * g.area,
        p.limit_compressive_stress[2] * g.area,
    ];
    let d1 = n[0] / kn;
    let d2 = d1 + (n[1] - n[0]) / (kn / p.young_reduction[0]);
    let d3 = d2 + (n[2] - n[1]) / (kn / p.young_reduction[1]);
    // δ_p at the start of the second and third plastic branches.
    if plastic_compaction <= d2 - n[1] / kn {
        1.0 / p.young_reduction[0]
    } else if plastic_compaction <= d3 - n[2] / kn {
        1.0 / p.young_reduction[1]
    } else {
        1.0 / p.young_reduction[2]
    }
}

/// Result of the normal law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalOutcome {
    /// Elastic normal force, + tension [N].
    pub force: f64,
    pub plastic_compaction: f64,
    pub damage_normal: f64,
    /// E_T/E0 of this step: 1 on the elastic line (loading below LCS1, unloading, tension),
    /// 1/YRC_k while loading on the k-th plastic branch (Eq. 53).
    pub tangent_ratio: f64,
}

/// Normal law of a bond (§7 in tension, §8 in compression).
///
/// Compression (Eqs. 52–53, Fig. 10): an elastic predictor with K_n0 from the plastic reference
/// `d0 − δ_p`, returned onto the trilinear envelope when it exceeds it; the plastic compaction
/// δ_p = δ − F/K_n0 stays, so unloading and reloading follow K_n0 (Eq. 52b). Because every
/// envelope slope is at most K_n0 (YRC ≥ 1) this return is exact.
///
/// Tension (Eqs. 46–49): the opening `w` is measured from the same plastic reference. Damage
/// starts at u_n^l = 𝓕_nt/K_n0, grows linearly to 1 at u_n^l(1 + δ_n) and never decreases;
/// the force is the damaged secant K_n^d·w. With `cohesive == false` (a broken bond) the
/// pair carries no tension.
///
/// Damage in tension does not soften compression: a closed crack transmits compression with the
/// undamaged stiffness (unilateral damage), which is the physically sound reading of Fig. 8
/// where damage is drawn on the tensile branch only.
///
/// `envelope_shift` moves the envelope along the compaction ([`shifted_envelope_and_tangent`]);
/// 0 for Fig. 10 as drawn.
#[inline(always)]
pub fn normal_law(
    p: &LawParams,
    g: &BondGeom,
    plastic_compaction: f64,
    damage_normal: f64,
    envelope_shift: f64,
    normal_disp: f64,
    cohesive: bool,
) -> NormalOutcome {
    let delta = -normal_disp;
    let delta_e = delta - plastic_compaction;
    if delta_e >= 0.0 {
        let trial = g.kn * delta_e;
        // Below LCS1·Ā (plus the shift's force) the trial cannot exceed the envelope (which
        // is ≥ min(K_n0·δ, LCS1·Ā + K_n0·shift) and δ ≥ δ_e): skip evaluating it. Same result,
        // fewer flops on the common path.
        if trial <= p.limit_compressive_stress[0] * g.area + g.kn * envelope_shift {
            return NormalOutcome {
                force: -trial,
                plastic_compaction,
                damage_normal,
                tangent_ratio: 1.0,
            };
        }
        let (envelope, tangent_ratio) = shifted_envelope_and_tangent(p, g, delta, envelope_shift);
        if trial > envelope {
            NormalOutcome {
                force: -envelope,
                plastic_compaction: delta - envelope / g.kn,
                damage_normal,
                tangent_ratio,
            }
        } else {
            NormalOutcome {
                force: -trial,
                plastic_compaction,
                damage_normal,
                tangent_ratio: 1.0,
            }
        }
    } else if cohesive {
        let opening = -delta_e;
        // Below the strength (K_n·w ≤ σ_t·Ā) no damage grows: tested without a division,
        // the common case of an intact bond.
        let damage = if g.kn * opening <= p.tensile_strength * g.area {
            damage_normal
        } else {
            let onset = p.tensile_strength * g.area / g.kn;
            damage_normal.max(linear_softening_damage(opening / onset, p.softening_normal))
        };
        NormalOutcome {
            force: g.kn * secant_factor(damage, p.softening_normal) * opening,
            plastic_compaction,
            damage_normal: damage,
            tangent_ratio: 1.0,
        }
    } else {
        NormalOutcome {
            force: 0.0,
            plastic_compaction,
            damage_normal,
            tangent_ratio: 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cement() -> LawParams {
        *crate::input::default_specimen().law()
    }

    fn geom(p: &LawParams) -> BondGeom {
        let r = 1e-3;
        let area = std::f64::consts::PI * r * r;
        let d0 = 2.0 * r;
        BondGeom {
            d0,
            area,
            kn: area * p.young_modulus / d0,
            cn: 0.0,
        }
    }

    #[test]
    fn softening_damage_is_clamped_and_brittle_at_zero_delta() {
        assert_eq!(linear_softening_damage(0.5, 0.2), 0.0);
        assert!((linear_softening_damage(1.1, 0.2) - 0.5).abs() < 1e-12);
        assert_eq!(linear_softening_damage(2.0, 0.2), 1.0);
        assert_eq!(linear_softening_damage(1.0 + 1e-12, 0.0), 1.0);
        assert_eq!(linear_softening_damage(1.0, 0.0), 0.0);
    }

    #[test]
    fn envelope_is_continuous_at_breakpoints() {
        let p = cement();
        let g = geom(&p);
        let d1 = p.limit_compressive_stress[0] * g.area / g.kn;
        let below = compression_envelope(&p, &g, d1 * (1.0 - 1e-9));
        let above = compression_envelope(&p, &g, d1 * (1.0 + 1e-9));
        assert!((below - above).abs() < 1e-6 * below);
    }
}
