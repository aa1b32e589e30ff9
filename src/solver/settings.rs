//! Numerical settings of the solver: one plain `Copy` struct, every field SI or dimensionless.

use crate::model::{DampingReading, InterfaceModel, LawParams};

/// Numerical settings of the solver. Every field is SI or dimensionless.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolverSettings {
    /// β, the interaction range of Eq. 16 (0 ≤ β ≤ 0.5; the paper uses 0.10).
    pub interaction_range: f64,
    /// α of Eq. 21, the effective-area factor (Eq. 22 or the specimen's value).
    pub alpha: f64,
    /// ξ of Eq. 27 (0 ≤ ξ ≤ 1; the paper uses 0.9).
    pub local_damping: f64,
    pub damping_reading: DampingReading,
    /// α^t of Eq. 39 (the paper uses 0.1).
    pub global_damping_translation: f64,
    /// α^r of Eq. 40 (the paper uses 0.1).
    pub global_damping_rotation: f64,
    /// Δt = safety · Δt_cr (Eqs. 12–14); 0 < safety ≤ 1.
    pub time_step_safety: f64,
    /// Verlet skin for new contacts, as a fraction of the smallest radius.
    pub contact_skin: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            interaction_range: 0.10,
            alpha: 1.0,
            local_damping: 0.9,
            damping_reading: DampingReading::FractionOfCritical,
            global_damping_translation: 0.1,
            global_damping_rotation: 0.1,
            time_step_safety: 0.8,
            contact_skin: 0.3,
        }
    }
}

impl SolverSettings {
    /// The model's interface constants (Eqs. 21, 27–30) with these settings.
    pub fn interface_model(&self, law: &LawParams) -> InterfaceModel {
        InterfaceModel {
            young_modulus: law.young_modulus,
            alpha: self.alpha,
            local_damping: self.local_damping,
            damping_reading: self.damping_reading,
        }
    }
}
