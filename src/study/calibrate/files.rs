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

/// `text` (a specimen file) with the calibrated values written in place and a header saying
/// how they were found. Keys keep their comments; the old value is noted beside the new.
pub fn calibrated_text(text: &str, outcome: &Outcome, header: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let value_of = |p: Parameter| {
        outcome
            .parameters
            .iter()
            .position(|q| *q == p)
            .map(|k| outcome.end[k])
    };
    // The values exactly as `apply` makes them, the same products in the same order, and
    // written in full: a DEM run's peak moves by a few per cent when a strength changes in
    // its fifth digit (the shale's BTS at 8,000 spheres: 4.95 against 5.09 MPa with the
    // values rounded to four decimals), so a rounded file would not reproduce the
    // calibration's responses.
    let fitted = || {
        outcome
            .parameters
            .iter()
            .copied()
            .zip(outcome.end.iter().copied())
    };
    let tau_of = |old: f64| {
        fitted().fold(old, |tau, (p, v)| match p {
            Parameter::ShearStrength => v,
            Parameter::CompressiveScale => tau * v,
            _ => tau,
        })
    };
    let lcs_of = |old: f64| {
        fitted().fold(old, |lcs, (p, v)| match p {
            Parameter::LcsScale | Parameter::CompressiveScale => lcs * v,
            _ => lcs,
        })
    };
    let moves_tau =
        fitted().any(|(p, _)| matches!(p, Parameter::ShearStrength | Parameter::CompressiveScale));
    let moves_lcs =
        fitted().any(|(p, _)| matches!(p, Parameter::LcsScale | Parameter::CompressiveScale));
    let mut section = String::new();
    for line in &mut lines {
        let trimmed = line.trim_start();
        if trimmed.starts_with('[') {
            section = trimmed
                .split('#')
                .next()
                .unwrap_or("")
                .trim()
                .trim_matches(['[', ']'])
                .to_string();
            continue;
        }
        let key = trimmed.split('=').next().unwrap_or("").trim().to_string();
        let key = key.as_str();
        let set = |line: &mut String, new: String| {
            let comment = line.split_once('#').map(|(_, c)| c.trim().to_string());
            let old = line
                .split('=')
                .nth(1)
                .unwrap_or("")
                .split('#')
                .next()
                .unwrap_or("")
                .trim()
                .to_string();
            *line = format!(
                "{key} = {new}  # calibrated (was {old}){}",
                comment.map(|c| format!("; {c}")).unwrap_or_default()
            );
        };
        match (section.as_str(), key) {
            ("model", "alpha") => {
                if let Some(a) = value_of(Parameter::Alpha) {
                    set(line, format!("{a}"));
                }
            }
            ("material", "young_modulus_gpa") => {
                if let Some(e) = value_of(Parameter::YoungModulus) {
                    set(line, format!("{e}"));
                }
            }
            ("material", "tensile_strength_mpa") => {
                if let Some(v) = value_of(Parameter::TensileStrength) {
                    set(line, format!("{v}"));
                }
            }
            ("material", "shear_strength_mpa") if moves_tau => {
                let old: f64 = line
                    .split('=')
                    .nth(1)
                    .and_then(|v| v.split('#').next())
                    .and_then(|v| v.trim().parse().ok())
                    .unwrap_or(0.0);
                set(line, format!("{}", tau_of(old)));
            }
            _ => {}
        }
        // LCS arrays: the file's own row and the rows of the table, wherever they stand.
        if moves_lcs && line.contains("limit_compressive_stress_mpa") && section == "material" {
            *line = scale_arrays(line, &lcs_of);
        }
    }
    format!("{header}{}\n", lines.join("\n"))
}

/// Every `limit_compressive_stress_mpa = [a, b, c]` in `line` with its values mapped by `f`.
pub(super) fn scale_arrays(line: &str, f: &dyn Fn(f64) -> f64) -> String {
    let key = "limit_compressive_stress_mpa";
    let mut out = String::new();
    let mut rest = line;
    while let Some(k) = rest.find(key) {
        out += &rest[..k + key.len()];
        rest = &rest[k + key.len()..];
        if let (Some(a), Some(b)) = (rest.find('['), rest.find(']')) {
            let values: Vec<String> = rest[a + 1..b]
                .split(',')
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .map(|x| format!("{}", f(x)))
                        .unwrap_or_else(|_| v.trim().to_string())
                })
                .collect();
            out += &rest[..a];
            out += &format!("[{}]", values.join(", "));
            rest = &rest[b + 1..];
        }
    }
    out + rest
}
