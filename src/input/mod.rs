//! Input: specimen files (TOML, units in the field names), their checks, and the units.
//!
//! [`schema`] is the file as written (serde, unknown fields rejected, keywords as enums);
//! [`specimen`] checks every value against its range with a message naming the file and the
//! field, and converts to SI; [`edit`] changes fields in a file's own text (a script's
//! overrides); [`units`] holds the conversions at the edges.

pub mod edit;
pub mod schema;
pub mod specimen;
pub mod units;

pub use schema::{
    AlphaSpec, BrazilianLoading, ConfinementTransfer, CycleSpec, GeometrySpec, LcsRow, LoadingSpec,
    MaterialSpec, ModelSpec, PackingSpec, PlatenControl, PlatenDrive, PlatenEnds, Quantity,
    ReferenceSpec, Shape, SpecimenFile, TestKind, UscCell,
};
pub use specimen::{AlphaMode, SPHERE_RANGE, Specimen, SpecimenError, lcs_at_confinement};
pub use units::{PSI, PressureUnit};

/// The specimen `demlab` runs with no arguments, and the tests' reference material: the cement
/// UCS of §10.1.1 (Tables 2, 3), embedded at build time.
pub const DEFAULT_SPECIMEN_TOML: &str = include_str!("../../specimens/cement-ucs.toml");

/// [`DEFAULT_SPECIMEN_TOML`], parsed.
pub fn default_specimen() -> Specimen {
    Specimen::parse(
        DEFAULT_SPECIMEN_TOML,
        "specimens/cement-ucs.toml (embedded)",
    )
    .expect("the embedded specimen file is valid (tested)")
}
