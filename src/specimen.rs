//! Specimen files: material, model, geometry, packing, loading and the paper's reported values,
//! in TOML with units in the field names. Unknown fields are rejected; every value is checked
//! against its allowed range with a message naming the file and the field.

use crate::law::{FailureCriterion, LawParams, PlasticShear};
use crate::pack::{Envelope, PackRequest};
use crate::world::{DampingReading, SolverSettings};
use serde::Deserialize;
use std::path::Path;

/// The specimen `demlab` runs with no arguments, and the tests' reference material: the cement
/// UCS of §10.1.1 (Tables 2, 3), embedded at build time.
pub const DEFAULT_SPECIMEN_TOML: &str = include_str!("../specimens/cement-ucs.toml");

/// [`DEFAULT_SPECIMEN_TOML`], parsed.
pub fn default_specimen() -> Specimen {
    Specimen::parse(
        DEFAULT_SPECIMEN_TOML,
        "specimens/cement-ucs.toml (embedded)",
    )
    .expect("the embedded specimen file is valid (tested)")
}

/// 1 psi in pascal.
pub const PSI: f64 = 6_894.757_293_168;

/// A bad specimen file. The message names the file, the field and what is allowed.
#[derive(Debug, thiserror::Error)]
pub enum SpecimenError {
    #[error("{file}: cannot read the file: {source}")]
    Read {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    #[error("{file}: field `{field}` = {value}: {allowed}")]
    Invalid {
        file: String,
        field: String,
        value: String,
        allowed: String,
    },
}

/// The laboratory test a specimen file describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TestKind {
    /// Uniaxial compressive strength: platens, optional jacket pressure (§10.1.1).
    Ucs,
    /// Hydrostatic confinement, then axial loading at constant confinement (§10.1.1).
    Triaxial,
    /// Uniaxial strain compaction: a rigid smooth wall prevents radial strain (§10.1.2).
    Usc,
    /// Brazilian tensile strength: a disc loaded across a diameter (§10.1.3).
    Bts,
}

impl TestKind {
    pub fn label(self) -> &'static str {
        match self {
            TestKind::Ucs => "UCS",
            TestKind::Triaxial => "triaxial",
            TestKind::Usc => "USC",
            TestKind::Bts => "BTS",
        }
    }
}

/// Material parameters (the paper's Tables 2, 5, 6 and the DEM parameters of Tables 3–6).
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// ρ [g/cm³].
    pub density_g_cc: f64,
    /// μ1, static friction of the intact interface (Eq. 42).
    pub static_friction: f64,
    /// μ2, dynamic friction after failure (Eq. 45).
    pub dynamic_friction: f64,
    /// E0 [GPa].
    pub young_modulus_gpa: f64,
    /// ν.
    pub poisson_ratio: f64,
    /// σ_t^f [MPa].
    pub tensile_strength_mpa: f64,
    /// τ_f [MPa].
    pub shear_strength_mpa: f64,
    /// LCS1, LCS2, LCS3 [MPa] (Fig. 10).
    pub limit_compressive_stress_mpa: [f64; 3],
    /// YRC1, YRC2, YRC3 (Fig. 10): the tangent above LCS_k is E0/YRC_k.
    pub young_modulus_reduction: [f64; 3],
    /// δ_n (Eq. 47).
    pub softening_normal: f64,
    /// δ_s (Eq. 47).
    pub softening_shear: f64,
    /// LCS1–3 at each confining pressure the paper gives a row for (cement: Table 3 for the
    /// 70 psi UCS, Table 4 for the triaxials), for runs at another confinement than the file's
    /// (the desktop lab's sweep, [`Specimen::with_loading`]); see [`lcs_at_confinement`].
    #[serde(default)]
    pub limit_compressive_stress_by_confinement: Vec<LcsRow>,
}

/// One row of `limit_compressive_stress_by_confinement`.
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LcsRow {
    /// Confining pressure [psi]; give this or `confinement_mpa`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confinement_psi: Option<f64>,
    /// Confining pressure [MPa].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confinement_mpa: Option<f64>,
    /// LCS1–3 at that pressure [MPa].
    pub limit_compressive_stress_mpa: [f64; 3],
}

impl LcsRow {
    fn confinement_pa(&self) -> f64 {
        match (self.confinement_psi, self.confinement_mpa) {
            (Some(psi), _) => psi * PSI,
            (None, Some(mpa)) => mpa * 1e6,
            (None, None) => 0.0,
        }
    }
}

/// LCS1–3 [MPa] at confining pressure `p_pa` from rows sorted by pressure: piecewise linear
/// between the paper's rows, the nearest row beyond them. The interpolation is demlab's: the
/// paper gives the rows only (Table 4: LCS rises with confinement because the hydrostatic
/// stage is modelled with one average modulus, §10.1.1).
pub fn lcs_at_confinement(rows: &[LcsRow], p_pa: f64) -> Option<[f64; 3]> {
    let first = rows.first()?;
    let last = rows.last()?;
    if p_pa <= first.confinement_pa() {
        return Some(first.limit_compressive_stress_mpa);
    }
    if p_pa >= last.confinement_pa() {
        return Some(last.limit_compressive_stress_mpa);
    }
    let k = rows
        .windows(2)
        .position(|w| p_pa <= w[1].confinement_pa())?;
    let (a, b) = (&rows[k], &rows[k + 1]);
    let t = (p_pa - a.confinement_pa()) / (b.confinement_pa() - a.confinement_pa());
    let (la, lb) = (
        a.limit_compressive_stress_mpa,
        b.limit_compressive_stress_mpa,
    );
    Some([0, 1, 2].map(|i| la[i] + t * (lb[i] - la[i])))
}

/// How α of Eq. 21 is set for a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    /// Eq. 22, α = 40·P/N_c, evaluated on the packing: the paper's formula.
    FromPacking,
    /// A fixed value (the paper's tables list 1.0 for its meshes).
    Value(f64),
    /// α such that the packing's elastic Young modulus in a small-strain uniaxial probe equals
    /// E0: the paper's premise that E0 enters the contact law directly (§5.1), applied to a
    /// packing that is not the authors'. Calibrates on stiffness only, never on strength.
    CalibrateElastic,
}

impl AlphaMode {
    /// Parse "from-packing", "calibrate-elastic" or a positive number.
    pub fn parse(text: &str) -> Result<AlphaMode, String> {
        match text {
            "from-packing" => Ok(AlphaMode::FromPacking),
            "calibrate-elastic" => Ok(AlphaMode::CalibrateElastic),
            _ => match text.parse::<f64>() {
                Ok(a) if a > 0.0 && a <= 100.0 => Ok(AlphaMode::Value(a)),
                _ => Err(format!(
                    "{text}: must be a number > 0 and <= 100, \"from-packing\" (Eq. 22) or \"calibrate-elastic\""
                )),
            },
        }
    }

    pub fn label(&self) -> String {
        match self {
            AlphaMode::FromPacking => "Eq. 22".into(),
            AlphaMode::Value(a) => format!("fixed {a}"),
            AlphaMode::CalibrateElastic => "calibrated on E0".into(),
        }
    }
}

/// α of Eq. 21 as written: a number, or "from-packing" (Eq. 22) or "calibrate-elastic".
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(untagged)]
pub enum AlphaSpec {
    Value(f64),
    Keyword(String),
}

impl Default for AlphaSpec {
    fn default() -> Self {
        AlphaSpec::Keyword("from-packing".into())
    }
}

fn d_beta() -> f64 {
    0.10
}
fn d_xi() -> f64 {
    0.9
}
fn d_global() -> f64 {
    0.1
}
fn d_safety() -> f64 {
    0.8
}
fn d_reading() -> String {
    "fraction-of-critical".into()
}
fn d_criterion() -> String {
    "uncoupled".into()
}

/// Model parameters of the paper that are not material constants.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// α (Eq. 21): a number or "from-packing" (Eq. 22).
    #[serde(default)]
    pub alpha: AlphaSpec,
    /// α as the paper's table lists it, for the record.
    #[serde(default)]
    pub paper_alpha: Option<f64>,
    /// β, interaction range (Eq. 16), 0 to 0.5.
    #[serde(default = "d_beta")]
    pub interaction_range: f64,
    /// ξ (Eq. 27), 0 to 1.
    #[serde(default = "d_xi")]
    pub local_damping: f64,
    /// "fraction-of-critical" (Eq. 27) or "literal-eq30".
    #[serde(default = "d_reading")]
    pub local_damping_reading: String,
    /// α^t (Eq. 39), 0 to 1.
    #[serde(default = "d_global")]
    pub global_damping_translation: f64,
    /// α^r (Eq. 40), 0 to 1.
    #[serde(default = "d_global")]
    pub global_damping_rotation: f64,
    /// "uncoupled" (Fig. 7a) or "coupled" (Fig. 7b).
    #[serde(default = "d_criterion")]
    pub failure_criterion: String,
    /// Δt = safety · Δt_cr, 0 to 1.
    #[serde(default = "d_safety")]
    pub time_step_safety: f64,
    /// How compressive plasticity acts on shear (§8): "strength-only" (Eq. 42) or
    /// "tangent" (also the shear stiffness follows E_T/E0, Eqs. 36 and 53).
    #[serde(default = "d_plastic_shear")]
    pub plastic_shear: String,
}

fn d_plastic_shear() -> String {
    "strength-only".into()
}

impl Default for ModelSpec {
    fn default() -> Self {
        ModelSpec {
            alpha: AlphaSpec::default(),
            paper_alpha: None,
            interaction_range: d_beta(),
            local_damping: d_xi(),
            local_damping_reading: d_reading(),
            global_damping_translation: d_global(),
            global_damping_rotation: d_global(),
            failure_criterion: d_criterion(),
            time_step_safety: d_safety(),
            plastic_shear: d_plastic_shear(),
        }
    }
}

/// Specimen shape: axis z for both; a disc's height is its thickness.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// "cylinder" or "disc".
    pub shape: String,
    pub diameter_mm: f64,
    /// Cylinder height [mm].
    #[serde(default)]
    pub height_mm: Option<f64>,
    /// Disc thickness [mm].
    #[serde(default)]
    pub thickness_mm: Option<f64>,
}

fn d_ratio() -> f64 {
    2.0
}
fn d_phi() -> f64 {
    0.78
}
fn d_seed() -> u64 {
    1
}

/// How to pack the specimen.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct PackingSpec {
    /// Sphere count (the paper's, by default).
    pub spheres: usize,
    /// r_max/r_min of the uniform radius distribution, 1 to 5.
    #[serde(default = "d_ratio")]
    pub radius_ratio: f64,
    /// Σ V_sphere / V_envelope to pack to, 0.3 to 0.8 (above about 0.66 the spheres overlap;
    /// 0.78 by default, with `max_overlap` 0.09: P ≈ 0.26, N_c ≈ 9.5, the paper's mesh).
    #[serde(default = "d_phi")]
    pub solid_fraction: f64,
    #[serde(default = "d_seed")]
    pub seed: u64,
    /// Largest initial overlap the packer leaves, as a fraction of r_i + r_j (0.09 by
    /// default; below β). Overlaps are stress-free: bonds start at their initial distance.
    /// A random close packing without overlaps (solid fraction 0.64) has P = 0.36 and
    /// N_c ≈ 8.3 within β = 0.1; the overlaps bring both to the paper's mesh.
    #[serde(default = "d_max_overlap")]
    pub max_overlap: f64,
}

fn d_max_overlap() -> f64 {
    crate::pack::MAX_OVERLAP
}

/// One unload–reload loop.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct CycleSpec {
    /// Axial strain at which unloading starts.
    pub unload_at_axial_strain: f64,
    /// Unload until the deviatoric stress falls to this [MPa].
    #[serde(default)]
    pub unload_to_deviatoric_mpa: f64,
}

fn d_rate() -> f64 {
    5.0
}
fn d_max_strain() -> f64 {
    0.02
}
fn d_stop_fraction() -> f64 {
    0.6
}
fn d_platen_friction() -> f64 {
    0.3
}

/// Loading programme.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct LoadingSpec {
    /// Confining (or jacket) pressure [psi]; give this or `confinement_mpa`, not both.
    #[serde(default)]
    pub confinement_psi: Option<f64>,
    /// Confining pressure [MPa].
    #[serde(default)]
    pub confinement_mpa: Option<f64>,
    /// Platen strain rate: platen speed over the initial height (or diameter for BTS) [1/s].
    #[serde(default = "d_rate")]
    pub axial_strain_rate_per_s: f64,
    /// End of the test at this axial strain.
    #[serde(default = "d_max_strain")]
    pub max_axial_strain: f64,
    /// End of the test once the stress fell below this fraction of the peak after it.
    #[serde(default = "d_stop_fraction")]
    pub stop_below_peak_fraction: f64,
    /// Sphere–platen Coulomb friction.
    #[serde(default = "d_platen_friction")]
    pub platen_friction: f64,
    /// How the confining pressure becomes forces on the skin: "projected-area" (π r_i² p_c
    /// scaled to the lateral area, §10.1.1) or "voronoi" (each skin sphere's tributary area
    /// on the lateral surface).
    #[serde(default = "d_transfer")]
    pub confinement_transfer: String,
    #[serde(default)]
    pub cycles: Vec<CycleSpec>,
}

fn d_transfer() -> String {
    "projected-area".into()
}

/// A value the paper reports.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// "peak_stress_mpa" (UCS, triaxial: peak axial stress; BTS: σ_t), "young_modulus_gpa", ...
    pub quantity: String,
    #[serde(default)]
    pub experiment: Option<f64>,
    #[serde(default)]
    pub paper_dem: Option<f64>,
    /// Where in the paper the value comes from.
    pub source: String,
}

/// A specimen file as written.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpecimenFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// "ucs", "triaxial", "usc" or "bts".
    pub test: TestKind,
    /// Where the parameters come from in the paper.
    #[serde(default)]
    pub source: String,
    pub material: MaterialSpec,
    #[serde(default)]
    pub model: ModelSpec,
    pub geometry: GeometrySpec,
    pub packing: PackingSpec,
    pub loading: LoadingSpec,
    #[serde(default)]
    pub reference: Vec<ReferenceSpec>,
}

/// A checked specimen, SI inside.
#[derive(Clone, Debug)]
pub struct Specimen {
    pub file: SpecimenFile,
    /// The file's text, kept for the record.
    pub text: String,
    pub origin: String,
    pub law: LawParams,
    pub settings: SolverSettings,
    pub alpha: AlphaMode,
    pub density: f64,
    pub envelope: Envelope,
    pub confinement: f64,
}

impl Specimen {
    /// Read and check a specimen file.
    pub fn load(path: &Path) -> Result<Specimen, SpecimenError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SpecimenError::Read {
            file: origin.clone(),
            source,
        })?;
        Specimen::parse(&text, &origin)
    }

    /// Parse and check specimen text; `origin` names it in messages.
    pub fn parse(text: &str, origin: &str) -> Result<Specimen, SpecimenError> {
        let file: SpecimenFile = toml::from_str(text).map_err(|e| SpecimenError::Parse {
            file: origin.to_string(),
            message: describe_toml_error(&e, text),
        })?;
        Specimen::from_file(file, text.to_string(), origin)
    }

    fn from_file(
        file: SpecimenFile,
        text: String,
        origin: &str,
    ) -> Result<Specimen, SpecimenError> {
        let bad = |field: &str, value: String, allowed: &str| SpecimenError::Invalid {
            file: origin.to_string(),
            field: field.to_string(),
            value,
            allowed: allowed.to_string(),
        };
        let check = |field: &str, v: f64, lo: f64, hi: f64, lo_open: bool| {
            let ok = v.is_finite() && (if lo_open { v > lo } else { v >= lo }) && v <= hi;
            if ok {
                Ok(v)
            } else {
                let lo_s = if lo_open { "> " } else { ">= " };
                Err(bad(
                    field,
                    format!("{v}"),
                    &format!("must be {lo_s}{lo} and <= {hi}"),
                ))
            }
        };
        let m = &file.material;
        check("material.density_g_cc", m.density_g_cc, 0.0, 30.0, true)?;
        check(
            "material.static_friction",
            m.static_friction,
            0.0,
            10.0,
            false,
        )?;
        check(
            "material.dynamic_friction",
            m.dynamic_friction,
            0.0,
            10.0,
            false,
        )?;
        check(
            "material.young_modulus_gpa",
            m.young_modulus_gpa,
            0.0,
            2000.0,
            true,
        )?;
        check("material.poisson_ratio", m.poisson_ratio, -1.0, 0.5, true)?;
        check(
            "material.tensile_strength_mpa",
            m.tensile_strength_mpa,
            0.0,
            1e5,
            true,
        )?;
        check(
            "material.shear_strength_mpa",
            m.shear_strength_mpa,
            0.0,
            1e5,
            true,
        )?;
        for k in 0..3 {
            check(
                &format!("material.limit_compressive_stress_mpa[{k}]"),
                m.limit_compressive_stress_mpa[k],
                0.0,
                1e6,
                true,
            )?;
            check(
                &format!("material.young_modulus_reduction[{k}]"),
                m.young_modulus_reduction[k],
                1.0,
                1e6,
                false,
            )?;
        }
        let lcs = m.limit_compressive_stress_mpa;
        if !(lcs[0] <= lcs[1] && lcs[1] <= lcs[2]) {
            return Err(bad(
                "material.limit_compressive_stress_mpa",
                format!("{lcs:?}"),
                "must be non-decreasing: LCS1 <= LCS2 <= LCS3 (Fig. 10)",
            ));
        }
        check(
            "material.softening_normal",
            m.softening_normal,
            0.0,
            100.0,
            false,
        )?;
        check(
            "material.softening_shear",
            m.softening_shear,
            0.0,
            100.0,
            false,
        )?;

        let md = &file.model;
        let alpha = match &md.alpha {
            AlphaSpec::Value(a) => AlphaMode::Value(check("model.alpha", *a, 0.0, 100.0, true)?),
            AlphaSpec::Keyword(k) => AlphaMode::parse(k).map_err(|_| {
                bad(
                    "model.alpha",
                    format!("\"{k}\""),
                    "must be a number > 0, \"from-packing\" (Eq. 22) or \"calibrate-elastic\"",
                )
            })?,
        };
        check(
            "model.interaction_range",
            md.interaction_range,
            0.0,
            0.5,
            false,
        )?;
        check("model.local_damping", md.local_damping, 0.0, 1.0, false)?;
        check(
            "model.global_damping_translation",
            md.global_damping_translation,
            0.0,
            1.0,
            false,
        )?;
        check(
            "model.global_damping_rotation",
            md.global_damping_rotation,
            0.0,
            1.0,
            false,
        )?;
        check(
            "model.time_step_safety",
            md.time_step_safety,
            0.0,
            1.0,
            true,
        )?;
        let keyword = |field: &str, value: &str, options: &[&str], allowed: &str| {
            options
                .iter()
                .position(|k| *k == value)
                .ok_or_else(|| bad(field, format!("\"{value}\""), allowed))
        };
        let damping_reading = [
            DampingReading::FractionOfCritical,
            DampingReading::LiteralEq30,
        ][keyword(
            "model.local_damping_reading",
            &md.local_damping_reading,
            &["fraction-of-critical", "literal-eq30"],
            "must be \"fraction-of-critical\" (Eq. 27) or \"literal-eq30\"",
        )?];
        let failure_criterion = [FailureCriterion::Uncoupled, FailureCriterion::Coupled][keyword(
            "model.failure_criterion",
            &md.failure_criterion,
            &["uncoupled", "coupled"],
            "must be \"uncoupled\" (Fig. 7a) or \"coupled\" (Fig. 7b)",
        )?];
        let plastic_shear = [PlasticShear::StrengthOnly, PlasticShear::Tangent][keyword(
            "model.plastic_shear",
            &md.plastic_shear,
            &["strength-only", "tangent"],
            "must be \"strength-only\" (Eq. 42) or \"tangent\" (Eqs. 36, 53)",
        )?];

        let g = &file.geometry;
        check("geometry.diameter_mm", g.diameter_mm, 0.0, 1e5, true)?;
        let length = match (g.shape.as_str(), g.height_mm, g.thickness_mm) {
            ("cylinder", Some(h), None) => check("geometry.height_mm", h, 0.0, 1e5, true)?,
            ("disc", None, Some(t)) => check("geometry.thickness_mm", t, 0.0, 1e5, true)?,
            ("cylinder", _, _) => {
                return Err(bad(
                    "geometry.height_mm",
                    format!("{:?}", g.height_mm),
                    "a cylinder needs `height_mm` (and no `thickness_mm`)",
                ));
            }
            ("disc", _, _) => {
                return Err(bad(
                    "geometry.thickness_mm",
                    format!("{:?}", g.thickness_mm),
                    "a disc needs `thickness_mm` (and no `height_mm`)",
                ));
            }
            (other, _, _) => {
                return Err(bad(
                    "geometry.shape",
                    format!("\"{other}\""),
                    "must be \"cylinder\" or \"disc\"",
                ));
            }
        };
        if (file.test == TestKind::Bts) != (g.shape == "disc") {
            return Err(bad(
                "geometry.shape",
                format!("\"{}\"", g.shape),
                "a BTS test needs a \"disc\"; UCS, triaxial and USC need a \"cylinder\"",
            ));
        }

        let p = &file.packing;
        if p.spheres < 50 || p.spheres > 5_000_000 {
            return Err(bad(
                "packing.spheres",
                p.spheres.to_string(),
                "must be between 50 and 5000000",
            ));
        }
        check("packing.radius_ratio", p.radius_ratio, 1.0, 5.0, false)?;
        check("packing.solid_fraction", p.solid_fraction, 0.3, 0.8, false)?;
        if !(p.max_overlap >= 0.0 && p.max_overlap < md.interaction_range) {
            return Err(bad(
                "packing.max_overlap",
                format!("{}", p.max_overlap),
                &format!(
                    "0 to below model.interaction_range = {} (an overlap beyond β would start unbonded and loaded)",
                    md.interaction_range
                ),
            ));
        }

        let l = &file.loading;
        let confinement = match (l.confinement_psi, l.confinement_mpa) {
            (Some(_), Some(_)) => {
                return Err(bad(
                    "loading.confinement_psi",
                    "both given".into(),
                    "give `confinement_psi` or `confinement_mpa`, not both",
                ));
            }
            (Some(psi), None) => check("loading.confinement_psi", psi, 0.0, 1e6, false)? * PSI,
            (None, Some(mpa)) => check("loading.confinement_mpa", mpa, 0.0, 1e4, false)? * 1e6,
            (None, None) => 0.0,
        };
        let rows = &m.limit_compressive_stress_by_confinement;
        let table_field = "material.limit_compressive_stress_by_confinement";
        for (k, row) in rows.iter().enumerate() {
            let field = format!("{table_field}[{k}]");
            match (row.confinement_psi, row.confinement_mpa) {
                (Some(psi), None) => check(&field, psi, 0.0, 1e6, false)?,
                (None, Some(mpa)) => check(&field, mpa, 0.0, 1e4, false)?,
                _ => {
                    return Err(bad(
                        &field,
                        "no or both pressures".into(),
                        "give `confinement_psi` or `confinement_mpa` in each row",
                    ));
                }
            };
            let l = row.limit_compressive_stress_mpa;
            if !(l[0] > 0.0 && l[0] <= l[1] && l[1] <= l[2] && l[2].is_finite()) {
                return Err(bad(
                    &field,
                    format!("{l:?}"),
                    "LCS must be positive and non-decreasing: LCS1 <= LCS2 <= LCS3 (Fig. 10)",
                ));
            }
            if k > 0 && row.confinement_pa() <= rows[k - 1].confinement_pa() {
                return Err(bad(
                    &field,
                    format!("{} MPa", row.confinement_pa() / 1e6),
                    "rows must be sorted by strictly increasing confinement",
                ));
            }
        }
        if let Some(at) = lcs_at_confinement(rows, confinement)
            && (0..3).any(|i| (at[i] - lcs[i]).abs() > 1e-9 * lcs[i].max(1.0))
        {
            return Err(bad(
                table_field,
                format!("{at:?} at this file's confinement"),
                &format!(
                    "must agree with `material.limit_compressive_stress_mpa` = {lcs:?} at the \
                     file's own confinement ({} MPa)",
                    confinement / 1e6
                ),
            ));
        }
        if confinement > 0.0 && matches!(file.test, TestKind::Usc | TestKind::Bts) {
            return Err(bad(
                "loading.confinement_mpa",
                format!("{} MPa", confinement / 1e6),
                "USC and BTS tests take no confining pressure",
            ));
        }
        check(
            "loading.axial_strain_rate_per_s",
            l.axial_strain_rate_per_s,
            0.0,
            1e4,
            true,
        )?;
        check(
            "loading.max_axial_strain",
            l.max_axial_strain,
            0.0,
            0.5,
            true,
        )?;
        check(
            "loading.stop_below_peak_fraction",
            l.stop_below_peak_fraction,
            0.0,
            1.0,
            false,
        )?;
        check(
            "loading.platen_friction",
            l.platen_friction,
            0.0,
            10.0,
            false,
        )?;
        if !matches!(
            l.confinement_transfer.as_str(),
            "projected-area" | "voronoi"
        ) {
            return Err(bad(
                "loading.confinement_transfer",
                format!("\"{}\"", l.confinement_transfer),
                "must be \"projected-area\" (§10.1.1) or \"voronoi\"",
            ));
        }
        let mut last = 0.0;
        for (k, c) in l.cycles.iter().enumerate() {
            let f = format!("loading.cycles[{k}].unload_at_axial_strain");
            check(&f, c.unload_at_axial_strain, last, l.max_axial_strain, true)?;
            last = c.unload_at_axial_strain;
            check(
                &format!("loading.cycles[{k}].unload_to_deviatoric_mpa"),
                c.unload_to_deviatoric_mpa,
                0.0,
                1e5,
                false,
            )?;
        }

        let law = LawParams {
            young_modulus: m.young_modulus_gpa * 1e9,
            poisson_ratio: m.poisson_ratio,
            tensile_strength: m.tensile_strength_mpa * 1e6,
            shear_strength: m.shear_strength_mpa * 1e6,
            static_friction: m.static_friction,
            dynamic_friction: m.dynamic_friction,
            limit_compressive_stress: lcs.map(|v| v * 1e6),
            young_reduction: m.young_modulus_reduction,
            softening_normal: m.softening_normal,
            softening_shear: m.softening_shear,
            failure_criterion,
            plastic_shear,
        };
        let settings = SolverSettings {
            interaction_range: md.interaction_range,
            alpha: match alpha {
                AlphaMode::Value(a) => a,
                _ => 1.0,
            },
            local_damping: md.local_damping,
            damping_reading,
            global_damping_translation: md.global_damping_translation,
            global_damping_rotation: md.global_damping_rotation,
            time_step_safety: md.time_step_safety,
            ..SolverSettings::default()
        };
        let envelope = Envelope {
            radius: 0.5e-3 * g.diameter_mm,
            height: 1e-3 * length,
        };
        Ok(Specimen {
            density: m.density_g_cc * 1000.0,
            text,
            origin: origin.to_string(),
            law,
            settings,
            alpha,
            envelope,
            confinement,
            file,
        })
    }

    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// The same specimen with another confining pressure [MPa] and/or axial strain rate
    /// [1/s], checked as the file's own values are (the GUI's loading controls and the
    /// confinement sweep use this). The text gets a comment that says what changed.
    pub fn with_loading(
        &self,
        confinement_mpa: Option<f64>,
        axial_strain_rate_per_s: Option<f64>,
    ) -> Result<Specimen, SpecimenError> {
        let mut file = self.file.clone();
        let mut note = String::new();
        if let Some(mpa) = confinement_mpa {
            if file.loading.confinement_psi.is_some() {
                file.loading.confinement_psi = Some(mpa * 1e6 / PSI);
            } else {
                file.loading.confinement_mpa = Some(mpa);
            }
            note.push_str(&format!("\n# run with confinement {mpa} MPa"));
            if let Some(lcs) = lcs_at_confinement(
                &file.material.limit_compressive_stress_by_confinement,
                mpa * 1e6,
            ) {
                file.material.limit_compressive_stress_mpa = lcs;
                note.push_str(&format!(
                    " and LCS {:.2}/{:.2}/{:.2} MPa from the file's table",
                    lcs[0], lcs[1], lcs[2]
                ));
            }
        }
        if let Some(rate) = axial_strain_rate_per_s {
            file.loading.axial_strain_rate_per_s = rate;
            note.push_str(&format!("\n# run with axial strain rate {rate} 1/s"));
        }
        if note.is_empty() {
            return Ok(self.clone());
        }
        Specimen::from_file(file, format!("{}{note}\n", self.text), &self.origin)
    }

    /// The confining pressure in the unit the file uses: (value, "psi" or "MPa").
    pub fn confinement_in_file_unit(&self) -> (f64, &'static str) {
        if self.file.loading.confinement_psi.is_some() {
            (self.confinement / PSI, "psi")
        } else {
            (self.confinement * 1e-6, "MPa")
        }
    }

    pub fn test(&self) -> TestKind {
        self.file.test
    }

    /// The packing request for `spheres` (default: the file's count) and `seed`.
    pub fn pack_request(&self, spheres: Option<usize>, seed: Option<u64>) -> PackRequest {
        PackRequest {
            envelope: self.envelope,
            spheres: spheres.unwrap_or(self.file.packing.spheres),
            radius_ratio: self.file.packing.radius_ratio,
            solid_fraction: self.file.packing.solid_fraction,
            seed: seed.unwrap_or(self.file.packing.seed),
            max_overlap: self.file.packing.max_overlap,
        }
    }

    /// The paper's reported value of a quantity, if any.
    pub fn reference(&self, quantity: &str) -> Option<&ReferenceSpec> {
        self.file.reference.iter().find(|r| r.quantity == quantity)
    }
}

/// toml's message with line and column made explicit.
fn describe_toml_error(e: &toml::de::Error, text: &str) -> String {
    let msg = e.message().trim().to_string();
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map(|k| k + 1).unwrap_or(0) + 1;
            format!("line {line}, column {col}: {msg}")
        }
        None => msg,
    }
}
