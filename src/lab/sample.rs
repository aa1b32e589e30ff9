//! One row of a test's time series, in the units a rock-mechanics lab reports: stresses in
//! MPa, positive in compression; strains dimensionless, the radial strain negative when the
//! specimen bulges.

/// One row of the time series.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    pub step: u64,
    pub time_s: f64,
    pub axial_strain: f64,
    pub radial_strain: f64,
    pub volumetric_strain: f64,
    pub axial_stress_mpa: f64,
    pub deviatoric_stress_mpa: f64,
    pub confinement_mpa: f64,
    /// USC: radial stress the wall carries [MPa].
    pub lateral_stress_mpa: f64,
    /// BTS: platen load [N].
    pub bts_load_n: f64,
    /// BTS: σ_t = 2P/(π·D·t) [MPa].
    pub bts_stress_mpa: f64,
    pub broken_tension: usize,
    pub broken_shear: usize,
    /// Frictional contacts in touch between spheres that were never bonded: the contacts a
    /// compaction creates as pores close (§4.3, Eq. 45).
    pub contacts: usize,
}

impl Sample {
    /// USC: axial minus lateral stress, the "differential stress" of Fig. 13 [MPa].
    pub fn differential_stress_mpa(&self) -> f64 {
        self.axial_stress_mpa - self.lateral_stress_mpa
    }
}
