//! The virtual laboratory of the paper's §10: rigs around a [`World`](crate::solver::World),
//! the samples they measure and what the results mean.
//!
//! Conventions: the cylinder axis is z; the BTS disc lies in the x–y plane (thickness along z)
//! and is loaded along y, so the splitting opens in x (Fig. 21). Stresses and strains are
//! positive in compression (rock mechanics): axial strain is the platen approach over the
//! initial height, radial strain is −Δρ/ρ0 of the skin spheres near mid-height (negative when
//! the specimen bulges), volumetric strain is ε_a + 2ε_r.
//!
//! - [`rigs`]: one file per test behind the [`Rig`] trait;
//! - [`platens`], [`confinement`], [`programme`]: what the rigs share;
//! - [`profile`]: what each test shows (its stress, axes, view, curves), given by its rig;
//! - [`localisation`]: where along the axis a specimen broke (the fracture pattern's measure);
//! - [`sample`], [`summary`], [`analysis`]: what they report; [`affine`]: what the law alone
//!   gives a USC under uniform strain, to measure the packing against;
//!
//! The validation against the paper and the calibration run sessions, so they sit above
//! them, in [`crate::study`].

pub mod ae;
pub mod affine;
pub mod analysis;
pub mod band;
pub mod confinement;
pub mod eigen;
pub mod fragments;
pub mod localisation;
pub mod platens;
pub mod profile;
pub mod programme;
pub mod rigs;
pub mod sample;
pub mod servo;
pub mod summary;

pub use analysis::{
    BranchCensus, ConstrainedElastic, ORIENTATION_BINS, OrientationBin, USC_PLATEAU_STRAINS,
    axial_ratio, band_mean_mpa, branch_census, constrained_elastic, differential_plateau_mpa,
    orientation_study, secant_elastic,
};
pub use band::{BandProfile, band_profile, local_axial_strain};
pub use confinement::{SkinAreas, skin_areas, tributary_areas};
pub use localisation::{
    DamagePlane, DamageProfile, broken_heights, broken_midpoints, damage_plane, damage_profile,
};
pub use profile::{Curve, CurveGroup, TestProfile};
pub use programme::{Peak, Programme, Stage};
pub use rigs::{AnyRig, LabTest, Rig};
pub use sample::Sample;
pub use summary::Summary;
