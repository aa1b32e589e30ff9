//! demlab-ui: the desktop lab. A window over the same run API as the command line
//! ([`demlab::session::live::LiveRun`]): choose a specimen and its loading, start, pause, step and
//! reset the run, watch the specimen in 3D (orbit, zoom, pan, colour fields, broken bonds, a
//! section plane) and the stress–strain curve grow, record to .rrd, export PNGs, and run a
//! confinement sweep to see the brittle–ductile transition.

pub mod app;
pub mod view3d;

pub use app::{DEFAULT_SPHERES, LabApp, LaunchOptions, Tab};
