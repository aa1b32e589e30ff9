//! Studies: what runs many sessions, above the session API (as the faces are): the validation
//! against the paper's tests and its convergence study ([`validate`]), the calibration of a
//! material's micro parameters ([`calibrate`]), and the handing out of a study's runs to the
//! ranks of `mpirun` ([`farm`]).

pub mod calibrate;
pub mod farm;
pub mod validate;
