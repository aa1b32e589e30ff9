//! Figures of a packing: porosity, coordination within β, α of Eq. 22, overlaps and gaps.

use super::{Envelope, Packing};
use std::f64::consts::PI;

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct PackingStats {
    pub spheres: usize,
    /// 1 − Σ V_sphere / V_envelope (overlaps not subtracted, as Eq. 22 reads it).
    pub porosity: f64,
    /// N_c: mean bonds per sphere within β (Eq. 16).
    pub coordination: f64,
    /// Histogram of bonds per sphere: `coordination_histogram[k]` spheres have k bonds.
    pub coordination_histogram: Vec<usize>,
    /// Largest overlap among all pairs, 1 − d/(r_i + r_j).
    pub max_overlap: f64,
    /// Largest gap among bonded pairs, d/(r_i + r_j) − 1.
    pub max_gap: f64,
    /// α = 40·P/N_c (Eq. 22).
    pub alpha: f64,
    pub skin_spheres: usize,
    /// Largest distance a sphere pokes out of the envelope, over its radius (0 = none).
    pub max_protrusion: f64,
    pub bonds: usize,
}

/// Figures of a packing within interaction range β (Eqs. 16, 22).
pub fn stats(packing: &Packing, env: &Envelope, beta: f64) -> PackingStats {
    let n = packing.pos.len();
    let pairs = crate::solver::grid::bonded_pairs(&packing.pos, &packing.radius, beta);
    let mut per = vec![0usize; n];
    let mut max_gap: f64 = 0.0;
    for &(i, j) in &pairs {
        per[i as usize] += 1;
        per[j as usize] += 1;
        let (i, j) = (i as usize, j as usize);
        let ratio =
            packing.pos[i].distance(packing.pos[j]) / (packing.radius[i] + packing.radius[j]);
        max_gap = max_gap.max(ratio - 1.0);
    }
    let r_max = packing.radius.iter().cloned().fold(0.0, f64::max);
    let touching = crate::solver::grid::find_pairs(&packing.pos, 2.0 * r_max, |i, j| {
        packing.radius[i] + packing.radius[j]
    });
    let max_overlap = touching
        .iter()
        .map(|&(i, j)| {
            let (i, j) = (i as usize, j as usize);
            1.0 - packing.pos[i].distance(packing.pos[j]) / (packing.radius[i] + packing.radius[j])
        })
        .fold(0.0, f64::max);
    let kmax = per.iter().cloned().max().unwrap_or(0);
    let mut hist = vec![0usize; kmax + 1];
    for &k in &per {
        hist[k] += 1;
    }
    let solid: f64 = packing
        .radius
        .iter()
        .map(|r| 4.0 / 3.0 * PI * r * r * r)
        .sum();
    let porosity = 1.0 - solid / env.volume();
    let coordination = 2.0 * pairs.len() as f64 / n.max(1) as f64;
    let max_protrusion = packing
        .pos
        .iter()
        .zip(&packing.radius)
        .map(|(p, &r)| {
            let lateral = p.truncate().length() + r - env.radius;
            let bottom = r - p.z;
            let top = p.z + r - env.height;
            lateral.max(bottom).max(top).max(0.0) / r
        })
        .fold(0.0, f64::max);
    PackingStats {
        spheres: n,
        porosity,
        coordination,
        coordination_histogram: hist,
        max_overlap,
        max_gap,
        alpha: if coordination > 0.0 {
            40.0 * porosity / coordination
        } else {
            f64::NAN
        },
        skin_spheres: packing.skin.iter().filter(|s| **s).count(),
        max_protrusion,
        bonds: pairs.len(),
    }
}
