//! The bond laws demlab knows, one file a law and one registry line, as a LAMMPS bond style
//! registers itself.
//!
//! The paper's local constitutive model ([`crate::model::bond`], §5–§8) is the default and is
//! not listed: the solver runs it with its vector kernels and its bits. A law listed in
//! [`bond_laws!`] is one file of this folder: its coefficients (a specimen file's `[bond_law]`
//! table, `law = "<keyword>"` and the law's own fields), their checks, the history it keeps a
//! bond, its force and torque update and its failure rule ([`RegisteredLaw`]). The solver
//! evaluates it bond by bond (scalar, in parallel, the same bits on any thread count) and
//! gives it what it asks for: the spheres' orientations ([`RegisteredLaw::READS_ORIENTATIONS`],
//! integrated as LAMMPS' `fix nve/bpm/sphere` does), torques on the two spheres that are not
//! the force's moment (a couple), four numbers of history a bond. Rigs, outputs, studies,
//! Python and the window read a bond's status, broken step and force, which every law sets.
//!
//! A bond that fails stays in the bond list with its status set (the crack of the AE, the
//! fragments and the pictures); what it does afterwards is its law's choice.

pub mod bpm_rotational;

use super::bond::{BondState, BondStatus};
use super::geom::BondGeom;
use super::params::LawParams;
use glam::{DQuat, DVec3};

/// The laws beyond the paper's, one line each: the variant, its file's type, its keyword in a
/// specimen file (`[bond_law] law = "…"`). Append new laws at the end: a law's place is its tag
/// in a checkpoint.
macro_rules! bond_laws {
    ($then:ident) => {
        $then! {
            /// LAMMPS' `bond_style bpm/rotational` (Wang 2009; Mora & Wang 2009).
            BpmRotational(bpm_rotational::BpmRotational) "bpm-rotational",
        }
    };
}

/// What a law reads of the two spheres of a bond this step (i the pair's first, j its
/// second; positions at step n, velocities and spins at n − ½ as the integrator keeps them).
#[derive(Clone, Copy, Debug)]
pub struct PairBodies {
    pub pos: [DVec3; 2],
    pub vel: [DVec3; 2],
    pub omega: [DVec3; 2],
    /// Orientations (identity at the start of the run); identity for a law that does not read
    /// them.
    pub orientation: [DQuat; 2],
    pub radius: [f64; 2],
    /// Masses [kg].
    pub mass: [f64; 2],
}

/// The pair's relative motion as the paper's law measures it (Eqs. 26, 34), for a law that
/// treats its failed bonds as frictional contacts ([`crate::model::contact_law`]).
#[derive(Clone, Copy, Debug)]
pub struct PairIncrement {
    /// Unit vector from i to j.
    pub n: DVec3,
    /// Centre distance [m].
    pub d: f64,
    /// (v_j − v_i)·n [m/s].
    pub normal_vel: f64,
    /// The shear displacement increment at the contact point this step [m] (Eq. 34).
    pub shear_increment: DVec3,
    /// The pair's spin about n this step [rad], to turn a stored spring with the plane.
    pub twist: f64,
}

/// What a law gives the two spheres: the force on i (j takes its opposite) and the torques on
/// each, whole (not per radius).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairLoads {
    pub force_on_i: DVec3,
    pub torque_on_i: DVec3,
    pub torque_on_j: DVec3,
}

/// The stiffnesses a bond offers a sphere, for the critical time step (Eqs. 12–14): normal,
/// shear (at the contact), bending and twisting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawStiffness {
    /// [N/m]
    pub normal: f64,
    /// [N/m]
    pub shear: f64,
    /// [N·m/rad]
    pub bending: f64,
    /// [N·m/rad]
    pub twisting: f64,
    /// Its largest dashpot on the relative velocity [N·s/m].
    pub dashpot: f64,
    /// Its largest dashpot on the relative spin, the sliding one's moment included
    /// [N·m·s/rad].
    pub rotational_dashpot: f64,
}

/// A field of a `[bond_law]` table out of its range: the field, the value, what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct LawFieldError {
    pub field: String,
    pub value: String,
    pub allowed: String,
}

/// A bond law beyond the paper's: one file, one line in [`bond_laws!`].
pub trait RegisteredLaw:
    Copy + std::fmt::Debug + PartialEq + serde::Serialize + serde::de::DeserializeOwned + Send + Sync
{
    /// Whether the law reads the spheres' orientations (the solver then integrates them).
    const READS_ORIENTATIONS: bool;

    /// Check the coefficients as read from the file (ranges, consistency).
    fn check(&self) -> Result<(), LawFieldError>;

    /// The history a new bond keeps (its reference state), from the spheres at its creation.
    fn history_at_creation(&self, bodies: &PairBodies) -> [f64; 4];

    /// One step of a bond: the loads on its spheres, its state (status, broken step, spring)
    /// updated. `contact` is the paper's material, for a law whose failed bonds act as the
    /// paper's frictional contacts; `geom` the bond's constants by the paper's Eqs. 17, 21, 30.
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        contact: &LawParams,
        geom: &BondGeom,
        bodies: &PairBodies,
        increment: &PairIncrement,
        history: &[f64; 4],
        state: &mut BondState,
        dt: f64,
    ) -> PairLoads;

    /// The stiffnesses of an intact bond (for the time step); `contact` as for `evaluate`.
    fn stiffness(&self, contact: &LawParams, geom: &BondGeom, bodies: &PairBodies) -> LawStiffness;
}

macro_rules! make_bond_law {
    ($($(#[$doc:meta])* $variant:ident($($ty:ident)::+) $keyword:literal,)+) => {
        /// The bond law of a run: the paper's (the default) or a registered one with its
        /// coefficients.
        #[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
        pub enum BondLaw {
            /// The paper's local constitutive model (§5–§8), run by the solver's kernels.
            #[default]
            Paper,
            $($(#[$doc])* $variant($($ty)::+),)+
        }

        impl BondLaw {
            /// The keywords a `[bond_law]` table's `law` takes.
            pub const KEYWORDS: &[&str] = &["paper", $($keyword,)+];

            /// The keyword of this law.
            pub fn keyword(&self) -> &'static str {
                match self {
                    BondLaw::Paper => "paper",
                    $(BondLaw::$variant(_) => $keyword,)+
                }
            }

            /// Whether the solver must integrate orientations for it.
            pub fn reads_orientations(&self) -> bool {
                match self {
                    BondLaw::Paper => false,
                    $(BondLaw::$variant(_) => <$($ty)::+ as RegisteredLaw>::READS_ORIENTATIONS,)+
                }
            }

            /// Read a `[bond_law]` table: `law` picks the law, its other fields are the law's
            /// coefficients (unknown fields refused), checked by the law.
            pub fn from_table(table: &toml::Table) -> Result<BondLaw, LawFieldError> {
                let keyword = match table.get("law") {
                    Some(toml::Value::String(s)) => s.as_str(),
                    other => {
                        return Err(LawFieldError {
                            field: "bond_law.law".into(),
                            value: other.map_or("(missing)".into(), |v| v.to_string()),
                            allowed: format!("one of {:?}", BondLaw::KEYWORDS),
                        })
                    }
                };
                let mut rest = table.clone();
                rest.remove("law");
                let parse_error = |e: toml::de::Error| LawFieldError {
                    field: format!("bond_law ({keyword})"),
                    value: "the table".into(),
                    allowed: e.message().to_string(),
                };
                match keyword {
                    "paper" if rest.is_empty() => Ok(BondLaw::Paper),
                    "paper" => Err(LawFieldError {
                        field: "bond_law".into(),
                        value: format!("{:?}", rest.keys().collect::<Vec<_>>()),
                        allowed: "no other field: the paper's law reads [material] and [model]"
                            .into(),
                    }),
                    $($keyword => {
                        let law: $($ty)::+ = toml::Value::Table(rest)
                            .try_into()
                            .map_err(parse_error)?;
                        law.check()?;
                        Ok(BondLaw::$variant(law))
                    })+
                    other => Err(LawFieldError {
                        field: "bond_law.law".into(),
                        value: format!("\"{other}\""),
                        allowed: format!("one of {:?}", BondLaw::KEYWORDS),
                    }),
                }
            }

            /// A registered law's reference history for a new bond (zeros for the paper's).
            pub fn history_at_creation(&self, bodies: &PairBodies) -> [f64; 4] {
                match self {
                    BondLaw::Paper => [0.0; 4],
                    $(BondLaw::$variant(l) => l.history_at_creation(bodies),)+
                }
            }

            /// One step of a bond by a registered law ([`RegisteredLaw::evaluate`]); the
            /// paper's law is the solver's (this returns no load for it).
            #[allow(clippy::too_many_arguments)]
            #[inline]
            pub fn evaluate(
                &self,
                contact: &LawParams,
                geom: &BondGeom,
                bodies: &PairBodies,
                increment: &PairIncrement,
                history: &[f64; 4],
                state: &mut BondState,
                dt: f64,
            ) -> PairLoads {
                match self {
                    BondLaw::Paper => PairLoads::default(),
                    $(BondLaw::$variant(l) => {
                        l.evaluate(contact, geom, bodies, increment, history, state, dt)
                    })+
                }
            }

            /// A registered law's stiffnesses (none for the paper's: the solver knows them).
            pub fn stiffness(
                &self,
                contact: &LawParams,
                geom: &BondGeom,
                bodies: &PairBodies,
            ) -> Option<LawStiffness> {
                match self {
                    BondLaw::Paper => None,
                    $(BondLaw::$variant(l) => Some(l.stiffness(contact, geom, bodies)),)+
                }
            }
        }
    };
}

bond_laws!(make_bond_law);

impl BondLaw {
    /// Whether this is the paper's law (run by the solver's own kernels).
    pub fn is_paper(&self) -> bool {
        matches!(self, BondLaw::Paper)
    }
}

/// Set a failed bond's status and breaking step (a law's failure rule calls it once).
pub fn mark_broken(state: &mut BondState, status: BondStatus) {
    debug_assert!(status.is_broken());
    if !state.status.is_broken() {
        state.status = status;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        text.parse().unwrap()
    }

    #[test]
    fn a_table_names_its_law_and_bad_ones_say_what_is_allowed() {
        assert_eq!(
            BondLaw::from_table(&table("law = \"paper\"")).unwrap(),
            BondLaw::Paper
        );
        let e = BondLaw::from_table(&table("law = \"jcfpm\"")).unwrap_err();
        assert_eq!(e.field, "bond_law.law");
        assert!(e.allowed.contains("bpm-rotational"), "{e:?}");
        let e = BondLaw::from_table(&table("Kr = 1.0")).unwrap_err();
        assert_eq!(e.value, "(missing)");
        let e = BondLaw::from_table(&table("law = \"paper\"\nKr = 1.0")).unwrap_err();
        assert_eq!(e.field, "bond_law");
    }
}
