//! The specimen file as written: TOML, units in the field names, unknown fields rejected,
//! keywords as enums (a misspelt keyword is refused by the parser, naming the allowed ones).

use super::units::PSI;
use crate::model::{
    DampingReading, FailureCriterion, HydrostaticStage, PlasticShear, PostFailureShear,
};
use serde::{Deserialize, Serialize};

/// Makes [`TestKind`] from the registry's list (`crate::registry`): one variant a test, its
/// keyword and aliases in the files, its label, its shape and the quantities it measures.
macro_rules! test_kinds {
    ($( $rig_variant:ident($module:ident::$rig:ident) {
        $( $(#[$doc:meta])* $kind:ident $keyword:literal [$($alias:literal),*] $label:literal
           $shape:ident confinement: $confinable:literal [$($quantity:ident),*] ),+ $(,)?
    } );+ $(;)?) => {
        /// The laboratory test a specimen file describes (the registry's list,
        /// `crate::registry`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
        pub enum TestKind {
            $($( $(#[$doc])* #[serde(rename = $keyword $(, alias = $alias)*)] $kind, )+)+
        }

        impl TestKind {
            /// Every test, in the registry's order.
            pub const ALL: &[TestKind] = &[$($(TestKind::$kind,)+)+];

            /// The test's name in reports ("UCS", "BTS", …).
            pub fn label(self) -> &'static str {
                match self { $($(TestKind::$kind => $label,)+)+ }
            }

            /// The keyword of a specimen file's `test`.
            pub fn keyword(self) -> &'static str {
                match self { $($(TestKind::$kind => $keyword,)+)+ }
            }

            /// The envelope the test's specimen has.
            pub fn shape(self) -> Shape {
                match self { $($(TestKind::$kind => Shape::$shape,)+)+ }
            }

            /// Whether the test can take a confining pressure (UCS and triaxial: a jacket or a
            /// cell).
            pub fn takes_confinement(self) -> bool {
                match self { $($(TestKind::$kind => $confinable,)+)+ }
            }

            /// Whether the test measures `quantity` (every test its peak).
            pub fn measures(self, quantity: Quantity) -> bool {
                let own: &[Quantity] = match self {
                    $($(TestKind::$kind => &[$(Quantity::$quantity),*],)+)+
                };
                quantity == Quantity::PeakStressMpa || own.contains(&quantity)
            }
        }
    };
}
crate::registry::lab_tests!(test_kinds);

/// Material parameters (the paper's Tables 2, 5, 6 and the DEM parameters of Tables 3–6).
#[derive(Clone, Debug, Deserialize, Serialize)]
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
    /// (the desktop lab's sweep, `Specimen::with_loading`); see
    /// [`super::lcs_at_confinement`].
    #[serde(default)]
    pub limit_compressive_stress_by_confinement: Vec<LcsRow>,
}

/// One row of `limit_compressive_stress_by_confinement`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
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
    /// The row's confining pressure [Pa].
    pub fn confinement_pa(&self) -> f64 {
        match (self.confinement_psi, self.confinement_mpa) {
            (Some(psi), _) => psi * PSI,
            (None, Some(mpa)) => mpa * 1e6,
            (None, None) => 0.0,
        }
    }
}

/// How α of Eq. 21 is written: a number, or "from-packing" (Eq. 22) or "calibrate-elastic".
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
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

fn d_one() -> f64 {
    1.0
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

/// Model parameters of the paper that are not material constants.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// α (Eq. 21): a number or "from-packing" (Eq. 22).
    #[serde(default)]
    pub alpha: AlphaSpec,
    /// α as the paper's table lists it, for the record.
    #[serde(default)]
    pub paper_alpha: Option<f64>,
    /// A factor on α however `alpha` sets it (Eq. 22 on the packing, a number, the elastic
    /// calibration), 0.1 to 10; 1 by default. `demlab calibrate --fit alpha_factor` fits it, so
    /// that a fit made at one sphere count carries to another with Eq. 22's own dependence on
    /// the packing (a fixed α fitted at 4,000 spheres gave the modulus +8 % at 42,000).
    #[serde(default = "d_one")]
    pub alpha_factor: f64,
    /// β, interaction range (Eq. 16), 0 to 0.5.
    #[serde(default = "d_beta")]
    pub interaction_range: f64,
    /// ξ (Eq. 27), 0 to 1.
    #[serde(default = "d_xi")]
    pub local_damping: f64,
    /// "fraction-of-critical" (Eq. 27) or "literal-eq30".
    #[serde(default)]
    pub local_damping_reading: DampingReading,
    /// α^t (Eq. 39), 0 to 1.
    #[serde(default = "d_global")]
    pub global_damping_translation: f64,
    /// α^r (Eq. 40), 0 to 1.
    #[serde(default = "d_global")]
    pub global_damping_rotation: f64,
    /// "uncoupled" (Fig. 7a) or "coupled" (Fig. 7b).
    #[serde(default)]
    pub failure_criterion: FailureCriterion,
    /// Δt = safety · Δt_cr, 0 to 1.
    #[serde(default = "d_safety")]
    pub time_step_safety: f64,
    /// How compressive plasticity acts on shear (§8): "authors" (the default: the authors'
    /// code's degradation factor), "strength-only" (Eq. 42 only), "tangent" (E_T/E0 on the
    /// steps on a plastic branch, Eqs. 36 and 53) or "persistent" (the tangent at the
    /// largest compaction, kept).
    #[serde(default)]
    pub plastic_shear: PlasticShear,
    /// The shear of a bond after it failed (Eq. 45): "coulomb" (the default: the paper's
    /// text, friction μ2 against the compressive force) or "frozen" (the authors' code as
    /// stored: the failing step's shear force kept, never capped).
    #[serde(default)]
    pub post_failure_shear: PostFailureShear,
    /// How a triaxial's hydrostatic stage is modelled (§10.1.1): "shifted-envelope" (the
    /// default: stage (a) elastic, Fig. 10 measured from the state at the start of stage
    /// (b)), "elastic" (stage (a) elastic, Fig. 10 from d0) or "plastic" (Fig. 10 from d0
    /// throughout).
    #[serde(default)]
    pub hydrostatic_stage: HydrostaticStage,
}

impl Default for ModelSpec {
    fn default() -> Self {
        ModelSpec {
            alpha: AlphaSpec::default(),
            paper_alpha: None,
            alpha_factor: d_one(),
            interaction_range: d_beta(),
            local_damping: d_xi(),
            local_damping_reading: DampingReading::default(),
            global_damping_translation: d_global(),
            global_damping_rotation: d_global(),
            failure_criterion: FailureCriterion::default(),
            time_step_safety: d_safety(),
            plastic_shear: PlasticShear::default(),
            post_failure_shear: PostFailureShear::default(),
            hydrostatic_stage: HydrostaticStage::default(),
        }
    }
}

/// The specimen's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// A right circular cylinder, axis z (UCS, triaxial, USC).
    Cylinder,
    /// A disc, axis z, loaded across a diameter (BTS).
    Disc,
}

/// Specimen shape: axis z for both; a disc's height is its thickness.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// "cylinder" or "disc".
    pub shape: Shape,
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
#[derive(Clone, Debug, Deserialize, Serialize)]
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
    crate::packing::MAX_OVERLAP
}

/// One unload–reload loop.
#[derive(Clone, Debug, Deserialize, Serialize)]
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

/// How the confining pressure becomes forces on the skin spheres (§10.1.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ConfinementTransfer {
    /// π r_i² p_c on each lateral skin sphere, the areas scaled so that they add up to the
    /// lateral area (the paper's approximation).
    #[default]
    ProjectedArea,
    /// Each skin sphere's tributary area on the lateral surface (a discrete Voronoi
    /// tessellation of the unrolled surface; the paper's reference [7]).
    Voronoi,
}

/// Which platens move (the paper does not say).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlatenDrive {
    /// The top platen moves, the bottom one is fixed (a loading piston, §10.1.1 step 6).
    #[default]
    Top,
    /// Both move toward each other at half the speed each (the authors' test driver).
    Symmetric,
}

/// What a UCS or triaxial test's platen follows on the axial stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlatenControl {
    /// The platen at `axial_strain_rate_per_s` (the paper's tests).
    #[default]
    AxialStrain,
    /// The platen servo-controlled so that the specimen's lateral strain grows at
    /// `lateral_strain_rate_per_s`: the circumferential-strain control by which rock labs
    /// follow a brittle specimen past its peak (the platen backs off where the stress would
    /// snap back under axial control).
    LateralStrain,
}

/// How the platens hold the specimen's ends laterally.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlatenEnds {
    /// Coulomb friction `platen_friction` between spheres and platens.
    #[default]
    Friction,
    /// The spheres within three radii of either end cannot move laterally (fully rough
    /// platens: the authors' test driver fixes their lateral velocity).
    Fixed,
}

/// What holds a uniaxial strain (USC) specimen's radius (§10.1.2: "the lateral displacement
/// of the sample is prevented").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum UscCell {
    /// A rigid, smooth cylindrical wall at the specimen's radius, touched by the skin spheres.
    #[default]
    SmoothWall,
    /// The authors' oedometric test driver (KRATOS `DEM_material_test_script`): every sphere
    /// within three radii of the lateral surface has its lateral velocity fixed at zero; no
    /// wall. The lateral stress is the held spheres' outward radial force over the lateral
    /// area.
    SkinShell,
}

/// How a Brazilian disc is loaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BrazilianLoading {
    /// Two flat steel platens (the paper's DEM).
    #[default]
    Flat,
    /// Curved steel jaws of radius 1.5 × the disc's radius (ISRM suggested method), their arc
    /// spanning ±`jaw_half_angle_deg` about the loading axis.
    CurvedJaws,
    /// Flat platens on bearing strips (ASTM C496): strips `strip_width_ratio` × D wide,
    /// `strip_thickness_mm` thick, of modulus `strip_modulus_gpa`, in series with the spheres.
    BearingStrips,
}

fn d_jaw_ratio() -> f64 {
    1.5
}
fn d_jaw_angle() -> f64 {
    30.0
}
fn d_strip_width() -> f64 {
    1.0 / 6.0
}
fn d_strip_thickness() -> f64 {
    3.2
}
fn d_strip_modulus() -> f64 {
    0.5
}

/// Loading programme.
#[derive(Clone, Debug, Deserialize, Serialize)]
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
    /// "projected-area" (π r_i² p_c scaled to the lateral area, §10.1.1) or "voronoi".
    #[serde(default)]
    pub confinement_transfer: ConfinementTransfer,
    /// "top" (the top platen moves) or "symmetric" (both, at half the speed).
    #[serde(default)]
    pub platen_drive: PlatenDrive,
    /// "friction" (`platen_friction`) or "fixed" (the end spheres held laterally).
    #[serde(default)]
    pub platen_ends: PlatenEnds,
    /// UCS and triaxial: "axial-strain" (the platen at the axial rate) or "lateral-strain"
    /// (servo-controlled at `lateral_strain_rate_per_s`).
    #[serde(default)]
    pub platen_control: PlatenControl,
    /// With `platen_control = "lateral-strain"`: the lateral strain rate [1/s]; by default the
    /// axial rate times the material's Poisson ratio, the elastic branch's pace unchanged.
    #[serde(default)]
    pub lateral_strain_rate_per_s: Option<f64>,
    /// USC only: "smooth-wall" (a rigid frictionless cell) or "skin-shell" (the authors'
    /// oedometric driver: the spheres within three radii of the lateral surface held
    /// laterally).
    #[serde(default)]
    pub usc_cell: UscCell,
    /// BTS only: "flat", "curved-jaws" (ISRM) or "bearing-strips" (ASTM C496).
    #[serde(default)]
    pub brazilian_loading: BrazilianLoading,
    /// Curved jaws: their radius over the disc's (ISRM: 1.5).
    #[serde(default = "d_jaw_ratio")]
    pub jaw_radius_ratio: f64,
    /// Curved jaws: half the angle their arc spans, seen from its centre [°].
    #[serde(default = "d_jaw_angle")]
    pub jaw_half_angle_deg: f64,
    /// Bearing strips: width over the disc's diameter (ASTM C496: 25 mm on 150 mm).
    #[serde(default = "d_strip_width")]
    pub strip_width_ratio: f64,
    /// Bearing strips: thickness [mm] (ASTM C496: 3.2 mm plywood).
    #[serde(default = "d_strip_thickness")]
    pub strip_thickness_mm: f64,
    /// Bearing strips: Young modulus across the strip [GPa] (plywood: about 0.5).
    #[serde(default = "d_strip_modulus")]
    pub strip_modulus_gpa: f64,
    #[serde(default)]
    pub cycles: Vec<CycleSpec>,
}

/// A quantity the validation compares with the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// UCS, triaxial, USC: the peak axial stress; BTS: σ_t [MPa].
    PeakStressMpa,
    /// The secant Young modulus between 20 % and 50 % of the peak [GPa].
    YoungModulusGpa,
    /// The secant Poisson ratio over the same range [-].
    PoissonRatio,
    /// USC: the mean differential stress (axial − lateral) over 2–5 % axial strain, the
    /// plateau of Fig. 13 [MPa].
    UscPlateauMpa,
}

impl Quantity {
    /// The name as the files and the JSON rows write it.
    pub fn key(self) -> &'static str {
        match self {
            Quantity::PeakStressMpa => "peak_stress_mpa",
            Quantity::YoungModulusGpa => "young_modulus_gpa",
            Quantity::PoissonRatio => "poisson_ratio",
            Quantity::UscPlateauMpa => "usc_plateau_mpa",
        }
    }
}

/// A value the paper reports.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    pub quantity: Quantity,
    #[serde(default)]
    pub experiment: Option<f64>,
    #[serde(default)]
    pub paper_dem: Option<f64>,
    /// Where in the paper the value comes from.
    pub source: String,
}

/// The acoustic emission a run records (`lab::ae`): every failed bond a crack, cracks close in
/// space and time one event (Hazzard, Young & Maxwell 2000; YADE, Caulk 2018).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AcousticEmissionSpec {
    /// Record it (the catalogue, the summary's AE figures): on by default.
    #[serde(default = "d_true")]
    pub enabled: bool,
    /// λ: a crack joins an event within this many mean sphere diameters of one of its cracks,
    /// and the event's energy sums the bonds within it (H&Y 2000: "a few diameters").
    #[serde(default = "d_ae_space")]
    pub space_window_diameters: f64,
    /// The time window: this many times the time a P wave takes to cross λ (the time a crack
    /// front needs to cross the cluster).
    #[serde(default = "d_one")]
    pub time_window_crossings: f64,
}

impl Default for AcousticEmissionSpec {
    fn default() -> Self {
        AcousticEmissionSpec {
            enabled: true,
            space_window_diameters: d_ae_space(),
            time_window_crossings: 1.0,
        }
    }
}

fn d_true() -> bool {
    true
}
fn d_ae_space() -> f64 {
    3.0
}

/// A specimen file as written.
#[derive(Clone, Debug, Deserialize, Serialize)]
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
    pub acoustic_emission: AcousticEmissionSpec,
    /// The bond law, if not the paper's: `law = "<keyword>"` and its coefficients
    /// ([`crate::model::laws`]), read and checked by the law.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bond_law: Option<toml::Table>,
    #[serde(default)]
    pub reference: Vec<ReferenceSpec>,
}
