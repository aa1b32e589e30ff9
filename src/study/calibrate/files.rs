//! The calibrated specimen files: the material's files with the fitted values written in.

use super::*;

/// The specimen files of `material`'s material in `dir` (its other tests: triaxials, USC, …).
pub fn material_files(dir: &Path, material: &Specimen) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .filter(|p| Specimen::load(p).is_ok_and(|s| same_material(&s, material)))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The calibrated files of every test of `material`'s material in its file's folder, written
/// into `out` (made if missing) with a header saying how they were found, and the outcome as
/// `calibration.json` beside them: what `demlab calibrate --out` and Python's
/// `demlab.calibrate(out=)` write. Files of a calibration that did not converge say so in
/// their header (drafts). Returns the specimen files written.
pub fn write_calibrated_files(
    out: &Path,
    material: &Specimen,
    o: &Outcome,
    secs: f64,
) -> Result<Vec<PathBuf>, CalibrateError> {
    let io = |path: &Path, e: std::io::Error| {
        CalibrateError::Setup(format!("cannot write {}: {e}", path.display()))
    };
    std::fs::create_dir_all(out).map_err(|e| io(out, e))?;
    let dir = Path::new(&material.origin())
        .parent()
        .map(|d| d.to_path_buf())
        .unwrap_or_default();
    let list = |items: Vec<String>| items.join(", ");
    let header = format!(
        "# Calibrated by `demlab calibrate` ({}, {}, {} seeds, {} iterations, {} in \
         {secs:.0} s; {}):\n# targets {}\n# reached {}\n# parameters {}\n",
        if o.converged {
            "converged"
        } else {
            "NOT converged"
        },
        o.spheres
            .map_or("the files' sphere counts".to_string(), |n| format!(
                "{n} spheres"
            )),
        o.seeds,
        o.iterations,
        o.runs_made(),
        o.reason,
        list(
            o.targets
                .iter()
                .map(|(r, v)| format!("{}={v}", r.key()))
                .collect()
        ),
        list(
            o.targets
                .iter()
                .zip(&o.responses)
                .map(|((r, _), v)| format!("{}={v:.4}", r.key()))
                .collect()
        ),
        list(
            o.parameters
                .iter()
                .zip(o.start.iter().zip(&o.end))
                .map(|(p, (a, b))| format!("{} {a:.4} -> {b:.4}", p.key()))
                .collect()
        ),
    );
    let mut written = Vec::new();
    for path in material_files(&dir, material) {
        let spec = Specimen::load(&path)?;
        let target = out.join(path.file_name().expect("a file name"));
        let new = calibrated_text(&spec, o, &header)?;
        // What is written must read back as a valid specimen.
        Specimen::parse(&new, &target.display().to_string())?;
        std::fs::write(&target, new).map_err(|e| io(&target, e))?;
        written.push(target);
    }
    let report = out.join("calibration.json");
    let json = serde_json::to_string_pretty(o).map_err(|e| CalibrateError::Setup(e.to_string()))?;
    std::fs::write(&report, json).map_err(|e| io(&report, e))?;
    Ok(written)
}

/// The text of `spec`'s file with the calibrated values written in place and a header saying
/// how they were found. The values are those of [`apply`] (the same products in the same order,
/// from the one table of [`Parameter::effects`]), written in full: a DEM run's peak moves by a
/// few per cent when a strength changes in its fifth digit (the shale's BTS at 8,000 spheres:
/// 4.95 against 5.09 MPa with the values rounded to four decimals), so a rounded file would
/// not reproduce the calibration's responses. The file's layout and comments stay (toml_edit);
/// a changed scalar notes its old value beside the new one.
pub fn calibrated_text(
    spec: &Specimen,
    outcome: &Outcome,
    header: &str,
) -> Result<String, CalibrateError> {
    let values: Vec<(Parameter, f64)> = outcome
        .parameters
        .iter()
        .copied()
        .zip(outcome.end.iter().copied())
        .collect();
    let calibrated = apply(spec, &values)?.file().clone();
    let bad = |e: String| CalibrateError::Setup(format!("{}: {e}", spec.origin()));
    let mut doc: toml_edit::DocumentMut = spec.text().parse().map_err(|e| bad(format!("{e}")))?;
    let mut fields: Vec<Field> = Vec::new();
    for (p, _) in &values {
        for (f, _) in p.effects() {
            if !fields.contains(f) {
                fields.push(*f);
            }
        }
    }
    let m = &calibrated.material;
    for field in fields {
        let (section, key, new) = match field {
            Field::Alpha => ("model", "alpha", calibrated_alpha(&calibrated)),
            Field::AlphaFactor => ("model", "alpha_factor", calibrated.model.alpha_factor),
            Field::YoungModulus => ("material", "young_modulus_gpa", m.young_modulus_gpa),
            Field::TensileStrength => ("material", "tensile_strength_mpa", m.tensile_strength_mpa),
            Field::ShearStrength => ("material", "shear_strength_mpa", m.shear_strength_mpa),
            Field::Lcs => {
                let table = &mut doc["material"];
                set_array(
                    &mut table["limit_compressive_stress_mpa"],
                    &m.limit_compressive_stress_mpa,
                );
                if let Some(rows) = table["limit_compressive_stress_by_confinement"].as_array_mut()
                {
                    for (row, new) in rows
                        .iter_mut()
                        .zip(&m.limit_compressive_stress_by_confinement)
                    {
                        if let Some(t) = row.as_inline_table_mut()
                            && let Some(v) = t.get_mut("limit_compressive_stress_mpa")
                        {
                            set_array_value(v, &new.limit_compressive_stress_mpa);
                        }
                    }
                }
                continue;
            }
        };
        let item = &mut doc[section][key];
        if item.is_none() {
            // A key the file leaves at its default (`alpha_factor`): added, with its note.
            *item = toml_edit::value(
                toml_edit::Value::from(new).decorated(" ", "  # calibrated (the default was 1)"),
            );
            continue;
        }
        let Some(value) = item.as_value_mut() else {
            return Err(bad(format!(
                "`{section}.{key}` is not a value to calibrate"
            )));
        };
        let old = value.clone().decorated("", "").to_string();
        let comment = value
            .decor()
            .suffix()
            .and_then(|s| s.as_str())
            .and_then(|s| s.split_once('#'))
            .map(|(_, c)| format!("; {}", c.trim()))
            .unwrap_or_default();
        *value = toml_edit::Value::from(new)
            .decorated(" ", format!("  # calibrated (was {old}){comment}"));
    }
    Ok(format!("{header}{doc}"))
}

/// The α a calibrated file holds (a fitted α is a value).
fn calibrated_alpha(file: &crate::input::SpecimenFile) -> f64 {
    match file.model.alpha {
        AlphaSpec::Value(a) => a,
        _ => f64::NAN,
    }
}

/// `item`'s array values replaced by `values`, its decor (the comment after it) kept.
fn set_array(item: &mut toml_edit::Item, values: &[f64]) {
    if let Some(v) = item.as_value_mut() {
        set_array_value(v, values);
    }
}

fn set_array_value(value: &mut toml_edit::Value, values: &[f64]) {
    let decor = value.decor().clone();
    let mut array: toml_edit::Array = values.iter().copied().collect();
    *array.decor_mut() = decor;
    *value = toml_edit::Value::Array(array);
}
