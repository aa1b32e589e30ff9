//! The local constitutive model of Oñate et al. as pure functions over one bond (paper §5–§8).
//!
//! Nothing here knows about particles, grids or time loops: a law takes the bond's constants
//! ([`BondGeom`]), its history ([`BondState`]) and the relative motion of the pair this step
//! ([`BondKinematics`]) and returns the forces and the new history. Unit tests drive these
//! functions alone to reproduce the 1-D force–displacement curves of Figs. 8 and 10.
//!
//! Sign conventions used throughout:
//! - `n` points from particle i to particle j; the normal displacement `u_n = d − d0` is positive
//!   when the bond opens (Eq. 26 with the equilibrium distance d0 of Eq. 17);
//! - the normal force `f_n` is positive in tension; the force on i is `f_n·n + f_s`, on j its
//!   opposite (Eq. 18a);
//! - the shear displacement `u_s` is the displacement of j's contact point relative to i's
//!   (Eq. 34), so the shear force on i is `+K_s·u_s` (the spring drags i along with j).

use glam::DVec3;

/// Failure criterion in the tension–shear plane (Fig. 7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FailureCriterion {
    /// Fig. 7a, Eqs. 41–42: tension and shear fail independently; the shear strength is
    /// `τ_f·Ā + μ1·|F_nc|` in compression and `τ_f·Ā` in tension. The paper's choice.
    #[default]
    Uncoupled,
    /// Fig. 7b: in tension the shear strength falls linearly from `τ_f·Ā` at zero normal force
    /// to zero at the tensile strength, `F_s = τ_f·Ā·(1 − F_nt/𝓕_nt)`; in compression as Fig. 7a.
    Coupled,
}

/// Material constants of the model, SI units (Tables 2–6 of the paper).
#[derive(Clone, Copy, Debug)]
pub struct LawParams {
    /// E0, Young modulus at the onset of the uniaxial compression test [Pa] (Eqs. 23, 30).
    pub young_modulus: f64,
    /// ν, Poisson ratio [-] (Eq. 36).
    pub poisson_ratio: f64,
    /// σ_t^f, tensile failure stress [Pa] (Eq. 42).
    pub tensile_strength: f64,
    /// τ_f, shear failure stress [Pa] (Eq. 42).
    pub shear_strength: f64,
    /// μ1, static friction of an intact bond's shear strength [-] (Eq. 42).
    pub static_friction: f64,
    /// μ2, dynamic Coulomb friction after failure [-] (Eq. 45).
    pub dynamic_friction: f64,
    /// LCS1–3, limit compressive stresses where the tangent stiffness changes [Pa] (Fig. 10).
    pub limit_compressive_stress: [f64; 3],
    /// YRC1–3, reduction of E0 above LCS1–3: the tangent is E0/YRC_k [-] (Fig. 10, Eq. 53).
    pub young_reduction: [f64; 3],
    /// δ_n, normal softening parameter (u_n^f − u_n^l)/u_n^l [-] (Eq. 47).
    pub softening_normal: f64,
    /// δ_s, shear softening parameter (u_s^f − u_s^l)/u_s^l [-] (Eq. 47).
    pub softening_shear: f64,
    /// Fig. 7a or 7b.
    pub failure_criterion: FailureCriterion,
    /// How compressive plasticity acts on the shear spring (§8: "plasticity effects in the
    /// normal compressive direction also affect the evolution of the tangential forces").
    pub plastic_shear: PlasticShear,
}

/// The two readings of §8's coupling of compressive plasticity to shear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlasticShear {
    /// Through the strength only: 𝓕_s = τ_f·Ā + μ1·|F_nc| (Eq. 42) with the plastic F_nc;
    /// the shear spring keeps K_s = K_n0/(2(1+ν)).
    #[default]
    StrengthOnly,
    /// Also through the stiffness: while the bond loads on the plastic branch of Fig. 10 the
    /// shear increments see the tangent K_s·E_T/E0, i.e. Eq. 36 with K_n the tangent K_Tn of
    /// Eq. 53 (a crushed interface stiffens in shear no more than in compression). This is how
    /// the authors' later code (KRATOS DEM_Dempack) degrades its tangential stiffness.
    Tangent,
}

impl LawParams {
    /// K_s/K_n = 1/(2(1+ν)) (Eq. 36).
    #[inline]
    pub fn shear_ratio(&self) -> f64 {
        1.0 / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// Constants of one bond, fixed when the bond is created (Eqs. 17, 21, 30).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondGeom {
    /// d0: the equilibrium centre distance, the initial distance (Eq. 17) [m].
    pub d0: f64,
    /// Ā = α·π·r_c², the effective interface area (Eq. 21) [m²].
    pub area: f64,
    /// K_n0 = Ā·E0/d0, the initial normal stiffness (Eq. 30) [N/m].
    pub kn: f64,
    /// C_n, the local normal damping coefficient (Eqs. 27, 30) [N·s/m].
    pub cn: f64,
}

/// Why a bond stopped being cohesive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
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

/// History of one bond: everything the law needs from previous steps.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BondState {
    /// Undamaged elastic shear displacement u_s, kept in the current contact plane [m] (Eq. 34).
    pub shear_disp: DVec3,
    /// Plastic normal compaction δ_p ≥ 0 left by the trilinear law of Fig. 10 [m].
    pub plastic_compaction: f64,
    /// Normal (tension) damage d_n ∈ [0, 1] (Eq. 49a); never decreases.
    pub damage_normal: f64,
    /// Shear damage d_s ∈ [0, 1] (Eq. 49b); never decreases.
    pub damage_shear: f64,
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
#[inline(always)]
pub fn normal_law(
    p: &LawParams,
    g: &BondGeom,
    plastic_compaction: f64,
    damage_normal: f64,
    normal_disp: f64,
    cohesive: bool,
) -> NormalOutcome {
    let delta = -normal_disp;
    let delta_e = delta - plastic_compaction;
    if delta_e >= 0.0 {
        let trial = g.kn * delta_e;
        // Below LCS1·Ā the trial cannot exceed the envelope (which is ≥ min(K_n0·δ, LCS1·Ā)
        // and δ ≥ δ_e): skip evaluating it. Same result, fewer flops on the common path.
        if trial <= p.limit_compressive_stress[0] * g.area {
            return NormalOutcome {
                force: -trial,
                plastic_compaction,
                damage_normal,
                tangent_ratio: 1.0,
            };
        }
        let (envelope, tangent_ratio) = compression_envelope_and_tangent(p, g, delta);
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
        kin.normal_disp,
        cohesive,
    );
    next.plastic_compaction = normal.plastic_compaction;
    next.damage_normal = normal.damage_normal;
    if cohesive && next.damage_normal >= 1.0 {
        next.status = BondStatus::BrokenTension;
    }
    // The spring displacement is F_s/K_s of the undamaged spring: on the plastic branch with
    // `PlasticShear::Tangent` the increment is taken at the tangent stiffness.
    let shear_disp = match p.plastic_shear {
        PlasticShear::Tangent if normal.tangent_ratio < 1.0 => {
            state.shear_disp + normal.tangent_ratio * kin.shear_increment
        }
        _ => state.shear_disp + kin.shear_increment,
    };
    let compressive = (-normal.force).max(0.0);
    let shear;
    if next.status.is_broken() {
        next.shear_disp = coulomb_cap(shear_disp, ks, p.dynamic_friction, compressive);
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

    fn cement() -> LawParams {
        crate::specimen::default_specimen().law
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

    #[test]
    fn rotation_onto_plane_keeps_length_and_orthogonality() {
        let v = DVec3::new(1.0, 2.0, 0.0);
        let n = DVec3::new(0.01, -0.02, 1.0).normalize();
        let r = rotate_onto_plane(v, n, 0.3);
        assert!((r.length() - v.length()).abs() < 1e-12);
        assert!(r.dot(n).abs() < 1e-12);
    }
}
