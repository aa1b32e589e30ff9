//! The end figures of a test, as the JSON summary and the validation table report them.

/// End figures of a test (issue fields; BTS: the peak is σ_t).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Summary {
    pub specimen: String,
    pub test: String,
    pub peak_stress_mpa: f64,
    pub strain_at_peak: f64,
    pub young_modulus_gpa: Option<f64>,
    pub poisson_ratio: Option<f64>,
    /// USC: the mean differential stress (axial − lateral) over 2–5 % axial strain, Fig. 13's
    /// plateau [MPa]; `None` for the other tests or a run that stopped before 5 %.
    pub usc_plateau_mpa: Option<f64>,
    /// USC: the secant constrained modulus Δσ_ax/Δε_ax between ¼ and ½ of LCS1/E0 axial strain,
    /// the elastic part of Fig. 12 [GPa] (`lab::analysis::constrained_elastic`).
    pub constrained_modulus_gpa: Option<f64>,
    /// USC: K0 = Δσ_lat/Δσ_ax over the same strains (ν/(1 − ν) for an elastic continuum).
    pub lateral_stress_ratio: Option<f64>,
    pub broken_bonds_tension: usize,
    pub broken_bonds_shear: usize,
    pub bonds: usize,
    pub spheres: usize,
    pub steps: u64,
    pub dt_s: f64,
    pub wall_s: f64,
    pub alpha: f64,
    /// How α was set: "Eq. 22", "fixed …" or "calibrated on E0".
    pub alpha_mode: String,
    pub porosity: f64,
    pub coordination: f64,
    pub confinement_mpa: f64,
    pub confinement_area_factor: f64,
    pub finished: bool,
    pub stopped_reason: Option<String>,
    /// The share of the broken bonds inside the densest slab a third of the specimen's height
    /// thick, 1/3 (damage spread over the height) to 1 (all in one slab): how localised the
    /// fracture is along the axis (`lab::localisation`); `None` for a disc or under ten broken
    /// bonds.
    pub damage_localisation: Option<f64>,
    /// The centre of that slab, as a fraction of the height from the bottom.
    pub damage_band_centre: Option<f64>,
    /// The share of the broken bonds in each tenth of the height, bottom to top.
    pub damage_by_tenth: Option<Vec<f64>>,
    /// The angle from the cross-section of the plane fitted through the broken bonds as a
    /// height over it [°]: 0 a slab across the axis, an inclined band's angle
    /// (`lab::damage_plane`).
    pub damage_plane_tilt_deg: Option<f64>,
    /// The share of the broken bonds' heights that plane explains, 0 to 1.
    pub damage_plane_fit: Option<f64>,
    /// The compressive axial strain of each tenth of the height, bottom to top, from the
    /// spheres' displacements (`lab::band_profile`): where the specimen shortened.
    pub axial_strain_by_tenth: Option<Vec<Option<f64>>>,
    /// The lateral strain of each tenth, extension positive (the radial displacement's
    /// least-squares slope against the distance from the axis): where it bulged.
    pub lateral_strain_by_tenth: Option<Vec<Option<f64>>>,
    /// The mean plastic compaction δ_p/d0 of the bonds in each tenth (Eqs. 52–53): where
    /// Fig. 10's envelope crushed them.
    pub plastic_compaction_by_tenth: Option<Vec<f64>>,
    /// The share of the broken bonds in the inner half of the cross-section's area: 0.5 even
    /// across it, ≈ 0.71 a split through the axis, near 0 damage at the rim (a cone's flanks).
    pub damage_core_share: Option<f64>,
    /// The same share in each tenth of the height (`None` under ten broken bonds there).
    pub damage_core_share_by_tenth: Option<Vec<Option<f64>>>,
    /// The volumetric strain of the tenth with the most broken bonds, dilation positive: above 0
    /// a crush band that bulges as it breaks, below 0 a compaction band.
    pub damage_band_dilation: Option<f64>,
    /// How it cracked, as a rock lab's acoustic emission records it (`lab::ae`): events, energy,
    /// b-values, σ_ci, σ_cd, Felicity ratios; `None` when the file turns AE off.
    #[serde(flatten)]
    pub acoustic_emission: Option<crate::lab::ae::AeSummary>,
    /// The pieces the intact bonds hold together at the end (single loose spheres included).
    pub fragments: Option<usize>,
    /// The largest piece's share of the specimen's mass.
    pub largest_fragment_share: Option<f64>,
    /// The figures of a test that no other test has, by name with their unit (`Rig::summarise`:
    /// a direct tension test's crack plane, say); written after the common ones.
    #[serde(flatten)]
    pub figures: std::collections::BTreeMap<String, f64>,
}
