//! demlab: a virtual rock- and concrete-mechanics laboratory.
//!
//! Bonded discrete elements with the local constitutive model of Oñate, Zárate, Miquel,
//! Santasusana, Celigueta et al., "A local constitutive model for the discrete element method.
//! Application to geomaterials and concrete". See `ARCHITECTURE.md` for the map.
//!
//! The layers, from the physics up:
//! - [`model`]: the constitutive model as pure functions over one interface;
//! - [`solver`]: particles, neighbour search, interactions and the time loop;
//! - [`packing`]: dense sphere packings of the specimens;
//! - [`input`]: specimen files, their checks and units;
//! - [`lab`]: the test rigs, their measurements, the validation against the paper;
//! - [`session`]: one run of one test, on the caller's thread or its own, and its checkpoints;
//! - [`study`]: what runs many sessions: the validation against the paper, the calibration;
//! - [`output`]: CSV, summaries, frames, renders, plots and recordings;
//! - [`parallel`]: the MPI ranks of a run across machines (feature `mpi`).
//!
//! The `demlab` command line (`src/bin/demlab`), the desktop lab (`ui/`) and the Python package
//! (`python/`, `import demlab`) are faces over [`session::Session`].

pub mod input;
pub mod lab;
pub mod model;
pub mod output;
pub mod packing;
pub mod parallel;
mod registry;
pub mod session;
pub mod solver;
pub mod study;
