//! Studies: what runs many sessions, above the session API (as the faces are): the validation
//! against the paper's tests and its convergence study ([`validate`]), and the calibration of
//! a material's micro parameters ([`calibrate`]).

pub mod calibrate;
pub mod validate;
