//! demlab: a virtual rock- and concrete-mechanics laboratory.
//!
//! Bonded discrete elements with the local constitutive model of Oñate, Zárate, Miquel,
//! Santasusana, Celigueta et al., "A local constitutive model for the discrete element method.
//! Application to geomaterials and concrete". See `ARCHITECTURE.md` for the map.

pub mod contact;
pub mod frame;
pub mod lab;
pub mod law;
pub mod live;
pub mod pack;
pub mod particles;
pub mod record;
pub mod render;
pub mod session;
pub mod specimen;
pub mod validate;
pub mod world;
