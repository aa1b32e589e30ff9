//! A specimen with fields changed in its file's own text: what a script does to a specimen
//! (the Python `Specimen`'s item and property setters) before it runs it.
//!
//! The value is written into the text with toml_edit (layout and comments kept, the old value
//! noted beside the new) and the text parsed and checked again, so the edited text *is* the
//! specimen: a checkpoint carries it, `demlab resume` reads it back to the same run, and a bad
//! value gets the file's own message naming the field and its range.

use super::specimen::{Specimen, SpecimenError, lcs_at_confinement};
use super::units::PSI;

/// A field's path, `section.key` as the files write it (`material.tensile_strength_mpa`), or
/// a top-level key (`name`, `test`).
fn split(field: &str) -> Vec<&str> {
    field.split('.').map(str::trim).collect()
}

/// A value as one short line for the comment beside its replacement: a multi-line array
/// (the LCS table) folded, its comments dropped, and cut at 60 characters.
fn one_line(value: &toml_edit::Value) -> String {
    let text = value.clone().decorated("", "").to_string();
    let folded: Vec<&str> = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .filter(|l| !l.is_empty())
        .collect();
    let line = folded.join(" ");
    match line.char_indices().nth(60) {
        Some((k, _)) => format!("{}…", &line[..k]),
        None => line,
    }
}

impl Specimen {
    /// A field's value as the file holds it (with the defaults of the keys it leaves out), as
    /// JSON; `None` for a field the schema does not have.
    pub fn field(&self, field: &str) -> Option<serde_json::Value> {
        let mut v = serde_json::to_value(self.file()).ok()?;
        for key in split(field) {
            v = v.get(key)?.clone();
        }
        Some(v)
    }

    /// The whole file as JSON, defaults included.
    pub fn fields(&self) -> serde_json::Value {
        serde_json::to_value(self.file()).unwrap_or(serde_json::Value::Null)
    }

    /// The specimen with `edits` (field, value) written into its text and checked again, all
    /// at once (a confinement and the LCS the file's table gives it must change together).
    /// A field the schema lacks, a value of the wrong type or out of range: the file's error,
    /// naming the field.
    pub fn with_fields(
        &self,
        edits: &[(&str, toml_edit::Value)],
    ) -> Result<Specimen, SpecimenError> {
        self.with_fields_noted(edits, "set by a script")
    }

    /// [`Specimen::with_fields`] with `why` in the comment beside each new value.
    pub(crate) fn with_fields_noted(
        &self,
        edits: &[(&str, toml_edit::Value)],
        why: &str,
    ) -> Result<Specimen, SpecimenError> {
        let bad = |field: &str, value: String, allowed: String| SpecimenError::Invalid {
            file: self.origin().to_string(),
            field: field.to_string(),
            value,
            allowed,
        };
        let mut doc: toml_edit::DocumentMut =
            self.text().parse().map_err(|e| SpecimenError::Parse {
                file: self.origin().to_string(),
                message: format!("{e}"),
            })?;
        for (field, value) in edits {
            let keys = split(field);
            let Some((last, tables)) = keys.split_last() else {
                return Err(bad(field, String::new(), "name a field".into()));
            };
            // Optional fields the file leaves out read as null, so they are found too.
            if self.field(field).is_none() {
                return Err(bad(
                    field,
                    value.to_string().trim().to_string(),
                    "no such field: name one as the files write it, `section.key` \
                     (for example `material.tensile_strength_mpa`, `packing.spheres`)"
                        .into(),
                ));
            }
            let mut table = doc.as_table_mut();
            for key in tables {
                let item = table
                    .entry(key)
                    .or_insert(toml_edit::Item::Table(toml_edit::Table::new()));
                table = item.as_table_mut().ok_or_else(|| {
                    bad(
                        field,
                        value.to_string(),
                        format!("`{key}` is not a table of this file"),
                    )
                })?;
            }
            let note = match table.get(last).and_then(|i| i.as_value()) {
                Some(old) => format!("  # {why} (was {})", one_line(old)),
                None => format!("  # {why}"),
            };
            table.insert(
                last,
                toml_edit::Item::Value(value.clone().decorated(" ", note)),
            );
        }
        Specimen::parse(&doc.to_string(), self.origin())
    }

    /// The specimen at another confining pressure [MPa], written in the file's own unit (psi
    /// for the cement files), with the LCS of the file's confinement table at that pressure
    /// (as [`Specimen::with_loading`] sets them), in the text.
    pub fn with_confinement_mpa(&self, mpa: f64) -> Result<Specimen, SpecimenError> {
        self.with_fields(&self.confinement_edits(mpa))
    }

    /// The edits that put the specimen at `mpa`: the confinement in the file's unit, and the
    /// LCS row of its confinement table there when it has one.
    pub(crate) fn confinement_edits(&self, mpa: f64) -> Vec<(&'static str, toml_edit::Value)> {
        let mut edits: Vec<(&str, toml_edit::Value)> = Vec::new();
        if self.file().loading.confinement_psi.is_some() {
            edits.push(("loading.confinement_psi", (mpa * 1e6 / PSI).into()));
        } else {
            edits.push(("loading.confinement_mpa", mpa.into()));
        }
        if mpa.is_finite()
            && let Some(lcs) = lcs_at_confinement(
                &self.file().material.limit_compressive_stress_by_confinement,
                mpa * 1e6,
            )
        {
            edits.push((
                "material.limit_compressive_stress_mpa",
                lcs.iter().copied().collect::<toml_edit::Array>().into(),
            ));
        }
        edits
    }
}

#[cfg(test)]
mod tests {
    use crate::input::{Specimen, SpecimenError, default_specimen};

    #[test]
    fn an_edit_is_written_into_the_text_and_read_back() {
        let s = default_specimen();
        let e = s
            .with_fields(&[("material.tensile_strength_mpa", 4.5.into())])
            .unwrap();
        assert_eq!(e.file().material.tensile_strength_mpa, 4.5);
        assert_eq!(e.law().tensile_strength, 4.5e6);
        // The text is the specimen: parsed again it gives the same values.
        let again = Specimen::parse(e.text(), e.origin()).unwrap();
        assert_eq!(again.file().material.tensile_strength_mpa, 4.5);
        assert!(e.text().contains("# set by a script (was"));
        assert_eq!(e.field("packing.spheres"), s.field("packing.spheres"));
    }

    #[test]
    fn a_multi_line_array_is_replaced_and_noted_on_one_line() {
        let s = default_specimen();
        let e = s
            .with_fields(&[(
                "material.limit_compressive_stress_by_confinement",
                toml_edit::Array::new().into(),
            )])
            .unwrap();
        assert!(
            e.file()
                .material
                .limit_compressive_stress_by_confinement
                .is_empty()
        );
        let e = e
            .with_fields(&[(
                "material.limit_compressive_stress_mpa",
                [85.0, 90.0, 110.0]
                    .into_iter()
                    .collect::<toml_edit::Array>()
                    .into(),
            )])
            .unwrap();
        assert_eq!(e.law().limit_compressive_stress, [85e6, 90e6, 110e6]);
        assert!(Specimen::parse(e.text(), "again").is_ok());
    }

    #[test]
    fn a_bad_edit_names_the_field_and_the_range() {
        let s = default_specimen();
        match s.with_fields(&[("material.poisson_ratio", 0.7.into())]) {
            Err(SpecimenError::Invalid { field, allowed, .. }) => {
                assert_eq!(field, "material.poisson_ratio");
                assert!(allowed.contains("0.5"), "{allowed}");
            }
            other => panic!("{other:?}"),
        }
        let msg = s
            .with_fields(&[("material.no_such_key", 1.0.into())])
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("material.no_such_key") && msg.contains("no such field"),
            "{msg}"
        );
    }

    #[test]
    fn a_confinement_takes_the_tables_lcs_and_the_files_unit() {
        let text = include_str!("../../specimens/cement-triaxial-500psi.toml");
        let s = Specimen::parse(text, "cement-triaxial-500psi.toml").unwrap();
        let mpa = 1000.0 * crate::input::PSI / 1e6;
        let e = s.with_confinement_mpa(mpa).unwrap();
        let w = s.with_loading(Some(mpa), Some(5.0)).unwrap();
        assert!((e.confinement() - w.confinement()).abs() < 1e-6);
        assert_eq!(
            e.file().material.limit_compressive_stress_mpa,
            w.file().material.limit_compressive_stress_mpa
        );
        assert!(e.file().loading.confinement_psi.is_some());
        // The loading is in the text: read back, it is the same specimen.
        let back = Specimen::parse(w.text(), "back").unwrap();
        assert_eq!(back.fields(), w.fields());
        assert_eq!(back.file().loading.axial_strain_rate_per_s, 5.0);
        assert!(w.text().contains("# set for this run (was"), "{}", w.text());
    }
}
