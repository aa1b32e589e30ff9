//! Material constants of the local constitutive model and the readings the paper leaves open.

/// Failure criterion in the tension–shear plane (Fig. 7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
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
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// What the shear force of a bond broken in an earlier step does (Eq. 45).
    pub post_failure_shear: PostFailureShear,
}

/// The shear of a bond after the step it failed in (§7: "the shear force … follows the
/// Coulomb friction law" once d_n or d_s reaches 1, Eqs. 45–46).
///
/// The paper's text is explicit, so Coulomb is the default. The authors' code as stored
/// (KRATOS `DEM_Dempack`, the reference notes §1.6) never touches the tangential force of a
/// failed bond again: the force the failing step left is turned with the contact plane and
/// kept, with no increment and no Coulomb cap (the notes read it as an omission; the
/// authors' earlier and later laws cap it). It is kept as a named option because the paper's
/// results came from that code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PostFailureShear {
    /// Eq. 45: |F_s| ≤ μ2·|F_n| in compression, no shear force once the pair has opened; the
    /// spring slides at the cap.
    #[default]
    Coulomb,
    /// The authors' code as stored: the failing step's shear force, turned with the plane,
    /// kept whatever the pair does.
    Frozen,
}

/// The readings of §8's coupling of compressive plasticity to shear ("plasticity effects in
/// the normal compressive direction also affect the evolution of the tangential forces"). Each
/// scales the shear increments of an intact bond by a factor g ≤ 1 (the spring stays the
/// undamaged one: F_s = K_s^d·u_s with u_s += g·Δu_s, Eqs. 35–36 with K_s·g).
///
/// The default is the authors' code's reading (KRATOS `DEM_Dempack`, the code the paper's
/// results came from): §8 says the tangential forces are affected but not how, and Eq. 36
/// ties K_s to K_n, which Fig. 10 degrades. The literal reading (through Eq. 42's strength
/// only) stays as `strength-only`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlasticShear {
    /// Through the strength only: 𝓕_s = τ_f·Ā + μ1·|F_nc| (Eq. 42) with the plastic F_nc;
    /// the shear spring keeps K_s = K_n0/(2(1+ν)): g = 1.
    StrengthOnly,
    /// Also through the stiffness, on the steps that load on a plastic branch of Fig. 10:
    /// g = E_T/E0 (Eq. 36 with K_n the tangent K_Tn of Eq. 53), 1 otherwise.
    Tangent,
    /// The authors' code (KRATOS `DEM_Dempack`), the default: a degradation factor kept per
    /// bond, the branch's slope over K_n0 while the bond loads on the envelope (Eq. 53's
    /// E_T/E0), the plastic unloading slope over K_n0 below its largest compaction (1: the
    /// paper unloads with K_n0, Eq. 52b), and 1 − d_n while the bond is open (Eq. 49a).
    #[default]
    Authors,
    /// The tangent at the largest compaction reached, kept through unloading and reloading
    /// (a crushed interface stays crushed), times 1 − d_n while the bond is open.
    Persistent,
}

/// How a triaxial's hydrostatic stage (a) is modelled (§10.1.1: "an average Young modulus
/// (deduced from the uniaxial strain compaction test) was chosen for modelling the hydrostatic
/// compaction of the sample during the application of the confining pressure", the goal being
/// "the structural behaviour of the sample during the axial compression phase").
///
/// The default is `shifted-envelope`: the text makes stage (a) elastic, and only measuring
/// Fig. 10 from the state stage (a) left keeps it so: with the envelope from d0 ("elastic"),
/// the bonds the cell pressure compressed past LCS1 (4000 psi is 27.6 MPa, Table 4's LCS1
/// 21 MPa) return to the envelope on the first step of stage (b), and stage (a) acts
/// plastically after all. The authors' test driver does not separate the stages (its cell
/// pressure follows the axial stress up to the target), so its code gives no reading here.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum HydrostaticStage {
    /// The full law of Fig. 10, from d0, in both stages.
    Plastic,
    /// Stage (a) elastic (no plasticity, no damage, E0: the files give no other modulus),
    /// then Fig. 10 from d0 in stage (b).
    Elastic,
    /// Stage (a) elastic, then Fig. 10 measured from each bond's state at the start of
    /// stage (b): its envelope shifted by the compaction the hydrostatic stage gave it (the
    /// default).
    #[default]
    ShiftedEnvelope,
}

impl LawParams {
    /// K_s/K_n = 1/(2(1+ν)) (Eq. 36).
    #[inline]
    pub fn shear_ratio(&self) -> f64 {
        1.0 / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// The same material, linear elastic: no limit in compression, tension or shear (the
    /// stiffnesses stay E0's).
    pub fn elastic(&self) -> LawParams {
        LawParams {
            tensile_strength: f64::INFINITY,
            shear_strength: f64::INFINITY,
            limit_compressive_stress: [f64::INFINITY; 3],
            ..*self
        }
    }
}

/// How C_n of Eq. 30 is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingReading {
    /// Eq. 27's words: c is "a fraction ξ of the critical damping" of the two-body system, so
    /// C_n = 2ξ·√(m_ij·K_n) and the pair's damping ratio is exactly ξ. demlab's default: with
    /// ξ = 0.9 the pair is just under-damped, as ξ ≤ 1 in Eq. 27 intends, and Eq. 13 uses the
    /// same ξ.
    #[default]
    FractionOfCritical,
    /// Eq. 30 taken literally: C_n = (2π·r_c·α·ξ/d_ij)·√(m_ij·K_n), a damping ratio of
    /// π·r_c·α·ξ/d_ij ≈ 1.4 for ξ = 0.9 and d ≈ 2r_c (over-damped; Δt shrinks about threefold).
    #[serde(rename = "literal-eq30")]
    LiteralEq30,
}
