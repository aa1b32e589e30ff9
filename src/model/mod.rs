//! The local constitutive model of Oñate et al. as pure functions over one interface
//! (paper §4–§8), with no particles, grids or time loops.
//!
//! A law takes the bond's constants ([`BondGeom`]), its history ([`BondState`]) and the
//! relative motion of the pair this step ([`BondKinematics`]) and returns the forces and the
//! new history; unit and integration tests drive these functions alone to reproduce the 1-D
//! force–displacement curves of Figs. 8 and 10.
//!
//! - [`params`]: material constants (Tables 2–6) and the readings the paper leaves open;
//! - [`geom`]: the constants of one bond ([`BondGeom`]), apart from the laws that read them;
//! - [`pair`]: interface constants from two spheres (Eqs. 21, 27–30), run once per interface;
//! - [`normal`]: tension damage (§7) and the compressive envelope of Fig. 10 (§8);
//! - [`shear`]: shear strength (Eq. 42), Coulomb friction (Eq. 45), objective rotation;
//! - [`bond`]: the full law of a bond, normal then shear then viscous;
//! - [`contact`]: pairs that were never bonded;
//! - [`laws`]: the registry of bond laws beyond the paper's (`bpm-rotational`, …);
//! - [`wall`]: spheres against the rig's platens and cell wall, and the global damping (§6).
//!
//! Sign conventions used throughout:
//! - `n` points from particle i to particle j; the normal displacement `u_n = d − d0` is positive
//!   when the bond opens (Eq. 26 with the equilibrium distance d0 of Eq. 17);
//! - the normal force `f_n` is positive in tension; the force on i is `f_n·n + f_s`, on j its
//!   opposite (Eq. 18a);
//! - the shear displacement `u_s` is the displacement of j's contact point relative to i's
//!   (Eq. 34), so the shear force on i is `+K_s·u_s` (the spring drags i along with j).

pub mod bond;
pub mod contact;
pub mod geom;
pub mod laws;
pub mod normal;
pub mod pair;
pub mod params;
pub mod shear;
pub mod wall;

pub use bond::{
    BondForce, BondKinematics, BondState, BondStatus, bond_law, bond_law_with_shear_ratio,
    shear_degradation, strain_energy,
};
pub use contact::contact_law;
pub use geom::BondGeom;
pub use laws::BondLaw;
pub use normal::{
    NormalOutcome, compression_envelope, compression_envelope_and_tangent, linear_softening_damage,
    normal_law, secant_factor, shifted_envelope_and_tangent, tangent_at_plastic_compaction,
};
pub use pair::{InterfaceModel, normal_stiffness, reduced_mass};
pub use params::{
    DampingReading, FailureCriterion, HydrostaticStage, LawParams, PlasticShear, PostFailureShear,
};
pub use shear::{coulomb_cap, rotate_onto_plane, shear_strength};
