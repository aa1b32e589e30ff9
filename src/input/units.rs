//! Units at the edges: the files and the command line speak psi, MPa, GPa, mm and g/cm³; the
//! solver works in SI.

/// 1 psi in pascal.
pub const PSI: f64 = 6_894.757_293_168;

/// The unit a pressure is given in (the cement files use psi, the others MPa).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PressureUnit {
    Psi,
    Mpa,
}

impl PressureUnit {
    /// A pressure in this unit, in pascal.
    pub fn to_pa(self, value: f64) -> f64 {
        match self {
            PressureUnit::Psi => value * PSI,
            PressureUnit::Mpa => value * 1e6,
        }
    }

    /// A pressure in pascal, in this unit.
    pub fn from_pa(self, pa: f64) -> f64 {
        match self {
            PressureUnit::Psi => pa / PSI,
            PressureUnit::Mpa => pa * 1e-6,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            PressureUnit::Psi => "psi",
            PressureUnit::Mpa => "MPa",
        }
    }
}
