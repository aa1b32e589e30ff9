//! Dense, stress-free sphere packings of cylinders and discs.
//!
//! Method: radius expansion with geometric relaxation (a force-biased algorithm in the spirit of
//! Mościński–Bargieł). Centres start uniformly at random inside the envelope with small radii;
//! the solid fraction then rises linearly to the target over a fixed schedule of sweeps, each of
//! which pushes every overlapping pair apart (Jacobi sweep: both spheres move, the smaller one
//! more, in proportion to the other's volume) and projects every sphere back inside the envelope,
//! which makes the ends flat and the lateral surface smooth (every outer sphere rests on the
//! envelope, none pokes out); then the packing is relaxed until the overlaps stop improving.
//!
//! The specimens ask for a solid fraction (Σ V_sphere / V_envelope) of 0.78, well above random
//! close packing (0.64), so the jammed packing keeps overlaps; the mesh repair then shrinks the
//! spheres of the pairs that overlap by more than the allowance (0.09 of r_i + r_j by default).
//! That is intended: the paper's mesher left overlaps and gaps too (§4.2), the model bonds every
//! pair within the interaction range at its initial distance (Eqs. 16–17), so a packing whose
//! every overlap lies within β is stress-free when the bonds are created, and the overlaps bring
//! the packing to the paper's quasi-optimal mesh (P ≈ 0.25, N_c ≈ 10 within β: α ≈ 1 in Eq. 22).
//! [`PackingStats::max_overlap`] reports the largest overlap; a session refuses one beyond β.
//!
//! Everything is deterministic for a seed: the random numbers come from a seeded PCG stream,
//! each sweep is a pure function of the previous positions, and the grid search returns sorted
//! pairs, so the result does not depend on the thread count.

mod cache;
mod generate;
mod stats;

pub use cache::{cache_dir, pack_cached, pack_cached_with_progress, parse_csv, to_csv};
pub use generate::{MAX_OVERLAP, pack, pack_with_progress};
pub use stats::{PackingStats, stats};

use glam::DVec3;
use std::f64::consts::PI;

/// Bump when the algorithm changes, so cached packings are not reused across versions.
const ALGORITHM_VERSION: u32 = 5;

/// A right circular cylinder, axis z, base at z = 0, axis through x = y = 0. A disc is a short
/// cylinder (its height is the thickness).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelope {
    pub radius: f64,
    pub height: f64,
}

impl Envelope {
    pub fn volume(&self) -> f64 {
        PI * self.radius * self.radius * self.height
    }
    pub fn lateral_area(&self) -> f64 {
        2.0 * PI * self.radius * self.height
    }
}

/// What to pack.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PackRequest {
    pub envelope: Envelope,
    pub spheres: usize,
    /// Radii uniform in [r_min, ratio·r_min].
    pub radius_ratio: f64,
    /// Σ sphere volumes / envelope volume to reach.
    pub solid_fraction: f64,
    pub seed: u64,
    /// Largest overlap, as a fraction of r_i + r_j, that the mesh repair leaves (default
    /// [`MAX_OVERLAP`]); it must stay below β so every overlapping pair is bonded
    /// (`Session::new` checks).
    pub max_overlap: f64,
}

impl PackRequest {
    /// A file name that identifies the packing for the cache.
    pub fn cache_key(&self) -> String {
        format!(
            "v{}_cyl_r{:.6e}_h{:.6e}_n{}_ratio{:.4}_phi{:.4}_ov{:.4}_seed{}.csv",
            ALGORITHM_VERSION,
            self.envelope.radius,
            self.envelope.height,
            self.spheres,
            self.radius_ratio,
            self.solid_fraction,
            self.max_overlap,
            self.seed
        )
    }
}

/// Spheres of a packed specimen, with the lateral skin marked.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Packing {
    pub pos: Vec<DVec3>,
    pub radius: Vec<f64>,
    /// Lateral skin: spheres whose outer surface lies within half a radius of the lateral
    /// envelope. These carry the confining pressure.
    pub skin: Vec<bool>,
}

/// Errors of the packer.
#[derive(Debug, thiserror::Error)]
pub enum PackError {
    #[error("cannot pack {0} spheres: need at least 2")]
    TooFew(usize),
}
