//! A checked specimen: the file's values in range, converted to SI, ready for a session.

use super::schema::{AlphaSpec, LcsRow, Quantity, ReferenceSpec, Shape, SpecimenFile, TestKind};
use super::units::{PSI, PressureUnit};
use crate::model::{BondLaw, LawParams};
use crate::packing::{Envelope, PackRequest};
use crate::solver::SolverSettings;
use std::path::Path;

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

/// How α of Eq. 21 is set for a run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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

/// A checked specimen, SI inside. Its parts are read through methods and changed only by
/// making another checked specimen (`with_loading`, `input::edit`, a calibration's `apply`):
/// whatever holds a `Specimen` holds values its file's checks passed (but the elastic probe's,
/// [`Specimen::elastic_probe`], which says so).
#[derive(Clone, Debug)]
pub struct Specimen {
    file: SpecimenFile,
    /// The file's text, kept for the record.
    text: String,
    origin: String,
    law: LawParams,
    /// The bond law (`[bond_law]`; the paper's without it).
    bond_law: BondLaw,
    settings: SolverSettings,
    alpha: AlphaMode,
    /// ρ [kg/m³].
    density: f64,
    envelope: Envelope,
    /// The confining (or jacket) pressure [Pa].
    confinement: f64,
}

/// An allowed range of a field: `lo < v` (open) or `lo <= v`, and `v <= hi`.
#[derive(Clone, Copy)]
struct Range {
    lo: f64,
    hi: f64,
    lo_open: bool,
}

/// `lo < v <= hi`.
const fn above(lo: f64, hi: f64) -> Range {
    Range {
        lo,
        hi,
        lo_open: true,
    }
}

/// `lo <= v <= hi`.
const fn within(lo: f64, hi: f64) -> Range {
    Range {
        lo,
        hi,
        lo_open: false,
    }
}

/// Builds the errors of one file.
struct Checker<'a> {
    origin: &'a str,
}

impl Checker<'_> {
    fn bad(&self, field: &str, value: String, allowed: &str) -> SpecimenError {
        SpecimenError::Invalid {
            file: self.origin.to_string(),
            field: field.to_string(),
            value,
            allowed: allowed.to_string(),
        }
    }

    fn range(&self, field: &str, v: f64, r: Range) -> Result<f64, SpecimenError> {
        let ok = v.is_finite() && (if r.lo_open { v > r.lo } else { v >= r.lo }) && v <= r.hi;
        if ok {
            Ok(v)
        } else {
            let lo_s = if r.lo_open { "> " } else { ">= " };
            Err(self.bad(
                field,
                format!("{v}"),
                &format!("must be {lo_s}{} and <= {}", r.lo, r.hi),
            ))
        }
    }

    /// Every `(field, value, range)` of the table `section`.
    fn section(&self, section: &str, checks: &[(&str, f64, Range)]) -> Result<(), SpecimenError> {
        for &(field, v, r) in checks {
            self.range(&format!("{section}.{field}"), v, r)?;
        }
        Ok(())
    }

    /// A pressure given as psi or MPa (one of them, or neither for none).
    fn pressure(
        &self,
        field_psi: &str,
        psi: Option<f64>,
        mpa: Option<f64>,
    ) -> Result<f64, SpecimenError> {
        let field_mpa = field_psi.replace("_psi", "_mpa");
        match (psi, mpa) {
            (Some(_), Some(_)) => Err(self.bad(
                field_psi,
                "both given".into(),
                &format!("give `{field_psi}` or `{field_mpa}`, not both"),
            )),
            (Some(psi), None) => Ok(self.range(field_psi, psi, within(0.0, 1e6))? * PSI),
            (None, Some(mpa)) => Ok(self.range(&field_mpa, mpa, within(0.0, 1e4))? * 1e6),
            (None, None) => Ok(0.0),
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

    /// Check a parsed file: every value in its range, the sections consistent with each other,
    /// one section after the other; then convert to SI.
    pub fn from_file(
        file: SpecimenFile,
        text: String,
        origin: &str,
    ) -> Result<Specimen, SpecimenError> {
        let c = Checker { origin };
        let law = check_material(&c, &file)?;
        let (settings, alpha) = check_model(&c, &file)?;
        let envelope = check_geometry(&c, &file)?;
        check_packing(&c, &file)?;
        let confinement = check_loading(&c, &file)?;
        check_references(&c, &file)?;
        check_acoustic_emission(&c, &file)?;
        let bond_law = match &file.bond_law {
            None => BondLaw::Paper,
            Some(table) => {
                BondLaw::from_table(table).map_err(|e| c.bad(&e.field, e.value, &e.allowed))?
            }
        };
        Ok(Specimen {
            bond_law,
            density: file.material.density_g_cc * 1000.0,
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

    /// The file as written (its sections, keywords and values in the file's units).
    pub fn file(&self) -> &SpecimenFile {
        &self.file
    }

    /// The file's text, as read (a checkpoint carries it).
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Where the file came from (its path), as messages name it.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The bond law's constants in SI (Tables 2–6 and the readings the file chose).
    pub fn law(&self) -> &LawParams {
        &self.law
    }

    /// The bond law the file chose (`[bond_law]`): the paper's, or a registered one with its
    /// coefficients. With a registered law, [`Specimen::law`]'s material still sets the
    /// contacts of spheres that were never bonded and the platens'.
    pub fn bond_law(&self) -> &BondLaw {
        &self.bond_law
    }

    /// The solver's settings in SI (β, ξ, damping, α as the file sets it).
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// How α of Eq. 21 is set.
    pub fn alpha(&self) -> AlphaMode {
        self.alpha
    }

    /// ρ [kg/m³].
    pub fn density(&self) -> f64 {
        self.density
    }

    /// The specimen's envelope [m].
    pub fn envelope(&self) -> Envelope {
        self.envelope
    }

    /// The confining (or jacket) pressure [Pa].
    pub fn confinement(&self) -> f64 {
        self.confinement
    }

    /// The specimen of `alpha = "calibrate-elastic"`'s probes: a UCS of the same packing and
    /// material with unbreakable bonds (their strengths and compressive limits 10³⁰ Pa, which
    /// no file may hold: the probe measures the elastic modulus only), frictionless platens,
    /// no confinement and no cycles, loaded to 3·10⁻⁴ axial strain at the file's rate.
    pub fn elastic_probe(&self) -> Specimen {
        let mut probe = self.clone();
        probe.file.test = TestKind::Ucs;
        probe.confinement = 0.0;
        let loading = &mut probe.file.loading;
        loading.platen_friction = 0.0;
        loading.cycles.clear();
        loading.max_axial_strain = 3e-4;
        let unbreakable = 1e30;
        probe.law.tensile_strength = unbreakable;
        probe.law.shear_strength = unbreakable;
        probe.law.limit_compressive_stress = [unbreakable; 3];
        probe
    }

    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// The same specimen with another confining pressure [MPa] (the LCS of the file's table
    /// following it, Table 4) and/or axial strain rate [1/s], written into the file's own text
    /// and checked as the file's own values are (the window's loading controls, the sweep and
    /// `run --confinement-psi` use this): a checkpoint of such a run carries the loading it ran
    /// with, and `resume` and every MPI rank read it back.
    pub fn with_loading(
        &self,
        confinement_mpa: Option<f64>,
        axial_strain_rate_per_s: Option<f64>,
    ) -> Result<Specimen, SpecimenError> {
        let mut edits: Vec<(&str, toml_edit::Value)> = Vec::new();
        if let Some(mpa) = confinement_mpa {
            edits.extend(self.confinement_edits(mpa));
        }
        if let Some(rate) = axial_strain_rate_per_s {
            edits.push(("loading.axial_strain_rate_per_s", rate.into()));
        }
        if edits.is_empty() {
            return Ok(self.clone());
        }
        self.with_fields_noted(&edits, "set for this run")
    }

    /// The unit the file gives its confinement in (psi for the cement files, else MPa).
    pub fn pressure_unit(&self) -> PressureUnit {
        if self.file.loading.confinement_psi.is_some() {
            PressureUnit::Psi
        } else {
            PressureUnit::Mpa
        }
    }

    /// The confining pressure in the unit the file uses.
    pub fn confinement_in_file_unit(&self) -> (f64, PressureUnit) {
        let unit = self.pressure_unit();
        (unit.from_pa(self.confinement), unit)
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
    pub fn reference(&self, quantity: Quantity) -> Option<&ReferenceSpec> {
        self.file.reference.iter().find(|r| r.quantity == quantity)
    }
}

/// `[material]`: Tables 2–6 in range, LCS non-decreasing, the LCS table consistent; the law's
/// constants in SI.
fn check_material(c: &Checker, file: &SpecimenFile) -> Result<LawParams, SpecimenError> {
    let m = &file.material;
    c.section(
        "material",
        &[
            ("density_g_cc", m.density_g_cc, above(0.0, 30.0)),
            ("static_friction", m.static_friction, within(0.0, 10.0)),
            ("dynamic_friction", m.dynamic_friction, within(0.0, 10.0)),
            ("young_modulus_gpa", m.young_modulus_gpa, above(0.0, 2000.0)),
            ("poisson_ratio", m.poisson_ratio, above(-1.0, 0.5)),
            (
                "tensile_strength_mpa",
                m.tensile_strength_mpa,
                above(0.0, 1e5),
            ),
            ("shear_strength_mpa", m.shear_strength_mpa, above(0.0, 1e5)),
        ],
    )?;
    for k in 0..3 {
        let lcs = format!("material.limit_compressive_stress_mpa[{k}]");
        c.range(&lcs, m.limit_compressive_stress_mpa[k], above(0.0, 1e6))?;
        // YRC ≥ 1: the envelope is never steeper than K_n0, which keeps the return exact.
        let yrc = format!("material.young_modulus_reduction[{k}]");
        c.range(&yrc, m.young_modulus_reduction[k], within(1.0, 1e6))?;
    }
    let lcs = m.limit_compressive_stress_mpa;
    if !(lcs[0] <= lcs[1] && lcs[1] <= lcs[2]) {
        return Err(c.bad(
            "material.limit_compressive_stress_mpa",
            format!("{lcs:?}"),
            "must be non-decreasing: LCS1 <= LCS2 <= LCS3 (Fig. 10)",
        ));
    }
    c.section(
        "material",
        &[
            ("softening_normal", m.softening_normal, within(0.0, 100.0)),
            ("softening_shear", m.softening_shear, within(0.0, 100.0)),
        ],
    )?;
    let md = &file.model;
    Ok(LawParams {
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
        failure_criterion: md.failure_criterion,
        plastic_shear: md.plastic_shear,
        post_failure_shear: md.post_failure_shear,
    })
}

/// `[model]`: α, β, ξ, the damping and the time-step safety in range; the solver settings.
fn check_model(
    c: &Checker,
    file: &SpecimenFile,
) -> Result<(SolverSettings, AlphaMode), SpecimenError> {
    let md = &file.model;
    let alpha = match &md.alpha {
        AlphaSpec::Value(a) => AlphaMode::Value(c.range("model.alpha", *a, above(0.0, 100.0))?),
        AlphaSpec::Keyword(k) => AlphaMode::parse(k).map_err(|_| {
            c.bad(
                "model.alpha",
                format!("\"{k}\""),
                "must be a number > 0, \"from-packing\" (Eq. 22) or \"calibrate-elastic\"",
            )
        })?,
    };
    c.section(
        "model",
        &[
            ("alpha_factor", md.alpha_factor, within(0.1, 10.0)),
            ("interaction_range", md.interaction_range, within(0.0, 0.5)),
            ("local_damping", md.local_damping, within(0.0, 1.0)),
            (
                "global_damping_translation",
                md.global_damping_translation,
                within(0.0, 1.0),
            ),
            (
                "global_damping_rotation",
                md.global_damping_rotation,
                within(0.0, 1.0),
            ),
            ("time_step_safety", md.time_step_safety, above(0.0, 1.0)),
        ],
    )?;
    let settings = SolverSettings {
        interaction_range: md.interaction_range,
        alpha: match alpha {
            AlphaMode::Value(a) => a,
            _ => 1.0,
        },
        local_damping: md.local_damping,
        damping_reading: md.local_damping_reading,
        global_damping_translation: md.global_damping_translation,
        global_damping_rotation: md.global_damping_rotation,
        time_step_safety: md.time_step_safety,
        ..SolverSettings::default()
    };
    Ok((settings, alpha))
}

/// `[geometry]`: a cylinder with a height or a disc with a thickness, matching the test.
fn check_geometry(c: &Checker, file: &SpecimenFile) -> Result<Envelope, SpecimenError> {
    let g = &file.geometry;
    c.range("geometry.diameter_mm", g.diameter_mm, above(0.0, 1e5))?;
    let length = match (g.shape, g.height_mm, g.thickness_mm) {
        (Shape::Cylinder, Some(h), None) => c.range("geometry.height_mm", h, above(0.0, 1e5))?,
        (Shape::Disc, None, Some(t)) => c.range("geometry.thickness_mm", t, above(0.0, 1e5))?,
        (Shape::Cylinder, _, _) => {
            return Err(c.bad(
                "geometry.height_mm",
                format!("{:?}", g.height_mm),
                "a cylinder needs `height_mm` (and no `thickness_mm`)",
            ));
        }
        (Shape::Disc, _, _) => {
            return Err(c.bad(
                "geometry.thickness_mm",
                format!("{:?}", g.thickness_mm),
                "a disc needs `thickness_mm` (and no `height_mm`)",
            ));
        }
    };
    if g.shape != file.test.shape() {
        return Err(c.bad(
            "geometry.shape",
            format!("{:?}", g.shape).to_lowercase(),
            &format!(
                "a {} test needs a \"{}\"",
                file.test.label(),
                format!("{:?}", file.test.shape()).to_lowercase()
            ),
        ));
    }
    Ok(Envelope {
        radius: 0.5e-3 * g.diameter_mm,
        height: 1e-3 * length,
    })
}

/// `[[reference]]`: each quantity one the file's test measures (the registry's list: a BTS has
/// no modulus, only a USC has Fig. 13's plateau), the values positive.
fn check_references(c: &Checker, file: &SpecimenFile) -> Result<(), SpecimenError> {
    for (k, r) in file.reference.iter().enumerate() {
        if !file.test.measures(r.quantity) {
            return Err(c.bad(
                &format!("reference[{k}].quantity"),
                r.quantity.key().to_string(),
                &format!("a quantity a {} test measures", file.test.label()),
            ));
        }
        for (field, v) in [("experiment", r.experiment), ("paper_dem", r.paper_dem)] {
            if let Some(v) = v {
                c.range(&format!("reference[{k}].{field}"), v, above(0.0, 1e4))?;
            }
        }
    }
    Ok(())
}

/// The sphere counts a packing may have (`packing.spheres`, and a validation's scaled counts).
pub const SPHERE_RANGE: std::ops::RangeInclusive<usize> = 50..=5_000_000;

/// `[packing]`: the count, the radius ratio, the solid fraction and the overlap below β.
fn check_acoustic_emission(c: &Checker, file: &SpecimenFile) -> Result<(), SpecimenError> {
    let ae = &file.acoustic_emission;
    c.range(
        "acoustic_emission.space_window_diameters",
        ae.space_window_diameters,
        within(0.5, 50.0),
    )?;
    c.range(
        "acoustic_emission.time_window_crossings",
        ae.time_window_crossings,
        within(0.1, 100.0),
    )?;
    Ok(())
}

fn check_packing(c: &Checker, file: &SpecimenFile) -> Result<(), SpecimenError> {
    let p = &file.packing;
    if !SPHERE_RANGE.contains(&p.spheres) {
        return Err(c.bad(
            "packing.spheres",
            p.spheres.to_string(),
            &format!(
                "must be between {} and {}",
                SPHERE_RANGE.start(),
                SPHERE_RANGE.end()
            ),
        ));
    }
    c.section(
        "packing",
        &[
            ("radius_ratio", p.radius_ratio, within(1.0, 5.0)),
            ("solid_fraction", p.solid_fraction, within(0.3, 0.8)),
        ],
    )?;
    let beta = file.model.interaction_range;
    if !(p.max_overlap >= 0.0 && p.max_overlap < beta) {
        return Err(c.bad(
            "packing.max_overlap",
            format!("{}", p.max_overlap),
            &format!(
                "0 to below model.interaction_range = {beta} (an overlap beyond β would start unbonded and loaded)"
            ),
        ));
    }
    Ok(())
}

/// `[loading]`: the confinement (for UCS and triaxial only), rates, limits, friction and
/// cycles; returns the confining pressure [Pa].
fn check_loading(c: &Checker, file: &SpecimenFile) -> Result<f64, SpecimenError> {
    let l = &file.loading;
    let m = &file.material;
    let confinement = c.pressure(
        "loading.confinement_psi",
        l.confinement_psi,
        l.confinement_mpa,
    )?;
    check_lcs_table(
        c,
        &m.limit_compressive_stress_by_confinement,
        m.limit_compressive_stress_mpa,
        confinement,
    )?;
    if confinement > 0.0 && !file.test.takes_confinement() {
        return Err(c.bad(
            "loading.confinement_mpa",
            format!("{} MPa", confinement / 1e6),
            "USC and BTS tests take no confining pressure",
        ));
    }
    c.section(
        "loading",
        &[
            (
                "axial_strain_rate_per_s",
                l.axial_strain_rate_per_s,
                above(0.0, 1e4),
            ),
            ("max_axial_strain", l.max_axial_strain, above(0.0, 0.5)),
            (
                "stop_below_peak_fraction",
                l.stop_below_peak_fraction,
                within(0.0, 1.0),
            ),
            ("platen_friction", l.platen_friction, within(0.0, 10.0)),
            ("jaw_radius_ratio", l.jaw_radius_ratio, above(1.0, 10.0)),
            ("jaw_half_angle_deg", l.jaw_half_angle_deg, above(0.0, 90.0)),
            ("strip_width_ratio", l.strip_width_ratio, above(0.0, 1.0)),
            (
                "strip_thickness_mm",
                l.strip_thickness_mm,
                above(0.0, 100.0),
            ),
            ("strip_modulus_gpa", l.strip_modulus_gpa, above(0.0, 1000.0)),
        ],
    )?;
    if l.platen_control == crate::input::PlatenControl::LateralStrain {
        // The compression rig is the one that servoes on its lateral strain.
        if !file.test.takes_confinement() {
            return Err(c.bad(
                "loading.platen_control",
                "\"lateral-strain\"".to_string(),
                "\"axial-strain\" for this test: lateral-strain control drives UCS and \
                 triaxial tests",
            ));
        }
        if !l.cycles.is_empty() {
            return Err(c.bad(
                "loading.cycles",
                format!("{} cycles", l.cycles.len()),
                "none with platen_control = \"lateral-strain\" (the servo's target runs on \
                 through an unloading)",
            ));
        }
        if let Some(rate) = l.lateral_strain_rate_per_s {
            c.range("loading.lateral_strain_rate_per_s", rate, above(0.0, 1e4))?;
        }
    }
    let mut last = 0.0;
    for (k, cy) in l.cycles.iter().enumerate() {
        let at = format!("loading.cycles[{k}].unload_at_axial_strain");
        c.range(
            &at,
            cy.unload_at_axial_strain,
            above(last, l.max_axial_strain),
        )?;
        last = cy.unload_at_axial_strain;
        let to = format!("loading.cycles[{k}].unload_to_deviatoric_mpa");
        c.range(&to, cy.unload_to_deviatoric_mpa, within(0.0, 1e5))?;
    }
    Ok(confinement)
}

/// The LCS-by-confinement table: each row one pressure and LCS1 ≤ LCS2 ≤ LCS3, sorted by
/// pressure, and in agreement with the file's own LCS row at the file's confinement.
fn check_lcs_table(
    c: &Checker,
    rows: &[LcsRow],
    lcs: [f64; 3],
    confinement: f64,
) -> Result<(), SpecimenError> {
    let table_field = "material.limit_compressive_stress_by_confinement";
    for (k, row) in rows.iter().enumerate() {
        let field = format!("{table_field}[{k}]");
        match (row.confinement_psi, row.confinement_mpa) {
            (Some(psi), None) => c.range(&field, psi, within(0.0, 1e6))?,
            (None, Some(mpa)) => c.range(&field, mpa, within(0.0, 1e4))?,
            _ => {
                return Err(c.bad(
                    &field,
                    "no or both pressures".into(),
                    "give `confinement_psi` or `confinement_mpa` in each row",
                ));
            }
        };
        let l = row.limit_compressive_stress_mpa;
        if !(l[0] > 0.0 && l[0] <= l[1] && l[1] <= l[2] && l[2].is_finite()) {
            return Err(c.bad(
                &field,
                format!("{l:?}"),
                "LCS must be positive and non-decreasing: LCS1 <= LCS2 <= LCS3 (Fig. 10)",
            ));
        }
        if k > 0 && row.confinement_pa() <= rows[k - 1].confinement_pa() {
            return Err(c.bad(
                &field,
                format!("{} MPa", row.confinement_pa() / 1e6),
                "rows must be sorted by strictly increasing confinement",
            ));
        }
    }
    if let Some(at) = lcs_at_confinement(rows, confinement)
        && (0..3).any(|i| (at[i] - lcs[i]).abs() > 1e-9 * lcs[i].max(1.0))
    {
        return Err(c.bad(
            table_field,
            format!("{at:?} at this file's confinement"),
            &format!(
                "must agree with `material.limit_compressive_stress_mpa` = {lcs:?} at the \
                 file's own confinement ({} MPa)",
                confinement / 1e6
            ),
        ));
    }
    Ok(())
}

/// toml's message with line and column made explicit, and the field it is about (the key on
/// that line, under its table) where the error points at a value.
fn describe_toml_error(e: &toml::de::Error, text: &str) -> String {
    let msg = e.message().trim().to_string();
    let Some(span) = e.span() else {
        return msg;
    };
    let before = &text[..span.start.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map(|k| k + 1).unwrap_or(0) + 1;
    match field_at(text, line) {
        Some(field) => format!("line {line}, column {col}: field `{field}`: {msg}"),
        None => format!("line {line}, column {col}: {msg}"),
    }
}

/// `table.key` for the `key = value` line `line` (1-based), if that line is one.
fn field_at(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let here = lines.get(line.checked_sub(1)?)?;
    let (key, _) = here.split_once('=')?;
    let key = key.trim();
    if key.is_empty() || key.starts_with(['{', '[', '#']) {
        return None;
    }
    // The table is the nearest `[table]` or `[[table]]` header above.
    let table = lines[..line - 1]
        .iter()
        .rev()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(['[', ']']).trim().to_string());
    Some(match table {
        Some(t) if !t.is_empty() => format!("{t}.{key}"),
        _ => key.to_string(),
    })
}
