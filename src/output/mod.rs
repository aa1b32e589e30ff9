//! What a run shows and keeps: the time series (CSV), the end figures (JSON), frames and
//! renders (PNG), plots, Rerun recordings, all through one pipeline ([`Outputs`]).
//!
//! - [`pipeline`]: [`Outputs::create`] / [`Outputs::update`] / [`Outputs::finish`], shared by
//!   the command line and the desktop lab;
//! - [`curves`]: what each test plots, for the plots, the recordings and the window;
//! - [`frame`]: the display state of one step, serialisable;
//! - [`render`], [`plot`], [`raster`]: the CPU renderer, line plots and their primitives;
//! - [`csv`]: the sample rows; [`record`]: Rerun recordings (feature `record`); [`vtk`]:
//!   ParaView files (spheres, bonds, cracks, walls) and their collections.
//! - [`ae`]: the acoustic-emission catalogue, the fragments and the AE picture;
//! - [`lammps`]: a packing and its bonds as a LAMMPS data file (`atom_style bpm/sphere`);
//! - [`sweep`]: the picture of a confinement sweep (sections, strength, localisation).

pub mod ae;
pub mod csv;
pub mod curves;
pub mod frame;
pub mod lammps;
pub mod pipeline;
pub mod plot;
pub mod raster;
#[cfg(feature = "record")]
pub mod record;
pub mod render;
pub mod sweep;
pub mod vtk;

pub use frame::Frame;
pub use pipeline::{CheckpointOptions, OutputError, OutputOptions, Outputs, PngOptions};
