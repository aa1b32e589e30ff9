//! The packing algorithm: radius expansion with Jacobi overlap relaxation and projection into
//! the envelope, then the mesh repair and a Morton re-order (see the module above).

use super::{Envelope, PackError, PackRequest, Packing};
use crate::solver::grid::CellGrid;
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Sweeps over which the radii grow to their final size.
const GROWTH_SWEEPS: usize = 400;
/// Upper bound on the relaxation sweeps after growth.
const MAX_RELAX_SWEEPS: usize = 3000;

/// Pack spheres into the envelope.
pub fn pack(req: &PackRequest) -> Result<Packing, PackError> {
    pack_with_progress(req, &|_| {})
}

/// [`pack`], telling `progress` the fraction done (0 to 1) as it goes.
pub fn pack_with_progress(req: &PackRequest, progress: &dyn Fn(f64)) -> Result<Packing, PackError> {
    if req.spheres < 2 {
        return Err(PackError::TooFew(req.spheres));
    }
    let env = req.envelope;
    let mut rng = Pcg64::seed_from_u64(req.seed);
    let shape: Vec<f64> = (0..req.spheres)
        .map(|_| 1.0 + (req.radius_ratio - 1.0) * rng.random::<f64>())
        .collect();
    let shape_volume: f64 = shape.iter().map(|s| 4.0 / 3.0 * PI * s * s * s).sum();
    let final_scale = (req.solid_fraction * env.volume() / shape_volume).cbrt();
    let mut scale = final_scale * (0.25 / req.solid_fraction).cbrt().min(1.0);
    let mut pos: Vec<DVec3> = (0..req.spheres)
        .map(|_| {
            loop {
                let x = (2.0 * rng.random::<f64>() - 1.0) * env.radius;
                let y = (2.0 * rng.random::<f64>() - 1.0) * env.radius;
                if x * x + y * y <= env.radius * env.radius {
                    break DVec3::new(x, y, rng.random::<f64>() * env.height);
                }
            }
        })
        .collect();
    let mut radius: Vec<f64> = shape.iter().map(|s| s * scale).collect();
    for (p, &r) in pos.iter_mut().zip(&radius) {
        *p = project_inside(*p, r, &env);
    }
    let mut next = pos.clone();
    // Growth: the solid fraction rises linearly to the target over a fixed schedule, each step
    // followed by a relaxation sweep; then relaxation until the mean overlap settles.
    let start_scale = scale;
    for k in 1..=GROWTH_SWEEPS {
        let phi0 = (start_scale / final_scale).powi(3);
        let phi = phi0 + (1.0 - phi0) * k as f64 / GROWTH_SWEEPS as f64;
        scale = final_scale * phi.cbrt();
        for (r, s) in radius.iter_mut().zip(&shape) {
            *r = s * scale;
        }
        relax_sweep(&pos, &radius, &env, &mut next);
        std::mem::swap(&mut pos, &mut next);
        if k % 8 == 0 {
            progress(0.85 * k as f64 / GROWTH_SWEEPS as f64);
        }
    }
    let mut reference = f64::INFINITY;
    for k in 0..MAX_RELAX_SWEEPS {
        let (mean_overlap, _) = relax_sweep(&pos, &radius, &env, &mut next);
        std::mem::swap(&mut pos, &mut next);
        if mean_overlap < 1e-6 {
            break;
        }
        // Every 25 sweeps: stop once the mean overlap improved by less than 0.5 %.
        if k % 25 == 0 {
            if mean_overlap > reference * 0.995 {
                break;
            }
            reference = mean_overlap;
        }
    }
    progress(0.95);
    repair_overlaps(&pos, &mut radius, req.max_overlap);
    let (pos, radius) = morton_order(pos, radius);
    progress(1.0);
    let skin = pos
        .iter()
        .zip(&radius)
        .map(|(p, &r)| p.truncate().length() + r >= env.radius - 0.5 * r)
        .collect();
    Ok(Packing { pos, radius, skin })
}

/// Spread the low 21 bits of `v` to every third bit.
fn spread_bits(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | x << 32) & 0x1f_0000_0000_ffff;
    x = (x | x << 16) & 0x1f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// Sort the spheres along a Morton (Z-order) curve, so that neighbours in space are
/// neighbours in memory: the time loop then reads its particle and bond arrays nearly in order.
fn morton_order(pos: Vec<DVec3>, radius: Vec<f64>) -> (Vec<DVec3>, Vec<f64>) {
    let (lo, hi) = pos.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let scale = ((1u64 << 21) - 1) as f64 / (hi - lo).max_element().max(f64::MIN_POSITIVE);
    let key = |p: DVec3| {
        let q = (p - lo) * scale;
        spread_bits(q.x as u64) | spread_bits(q.y as u64) << 1 | spread_bits(q.z as u64) << 2
    };
    let mut order: Vec<(u64, usize)> = pos.iter().enumerate().map(|(i, p)| (key(*p), i)).collect();
    order.sort_unstable();
    (
        order.iter().map(|&(_, i)| pos[i]).collect(),
        order.iter().map(|&(_, i)| radius[i]).collect(),
    )
}

/// Largest overlap 1 − d/(r_i + r_j) a packing keeps by default: just inside the paper's
/// β = 0.1, so every overlapping pair is bonded. With solid fraction 0.78 it gives the
/// paper's quasi-optimal mesh (P ≈ 0.26, N_c ≈ 9.5, α ≈ 1.1: Eq. 22's premise, §5.1).
pub const MAX_OVERLAP: f64 = 0.09;

/// Mesh repair: the few pairs that the relaxation left overlapping by more than
/// `max_overlap` (force chains of the jammed packing) get their smaller sphere shrunk to that
/// overlap; where that would take the smaller sphere below half its radius, both spheres of
/// the pair shrink by the common factor that brings the pair to the allowance instead. Every
/// pair's proposal resolves that pair on its own and shrinking never deepens another overlap,
/// so one pass (each sphere taking its smallest proposal) leaves every overlap within it.
fn repair_overlaps(pos: &[DVec3], radius: &mut [f64], max_overlap: f64) {
    let r_max = radius.iter().cloned().fold(0.0, f64::max);
    let r = &*radius;
    let pairs = crate::solver::grid::find_pairs(pos, 2.0 * r_max, |i, j| r[i] + r[j]);
    let mut new = radius.to_vec();
    for (i, j) in pairs {
        let (i, j) = (i as usize, j as usize);
        let d = pos[i].distance(pos[j]);
        let reach = d / (1.0 - max_overlap);
        if r[i] + r[j] > reach {
            let (small, big) = if (r[i], i) < (r[j], j) {
                (i, j)
            } else {
                (j, i)
            };
            let allowed = reach - r[big];
            if allowed >= 0.5 * r[small] {
                new[small] = new[small].min(allowed);
            } else {
                let f = reach / (r[i] + r[j]);
                new[small] = new[small].min(f * r[small]);
                new[big] = new[big].min(f * r[big]);
            }
        }
    }
    radius.copy_from_slice(&new);
}

/// Keep a sphere inside the envelope: ρ + r ≤ R and r ≤ z ≤ H − r.
#[inline]
fn project_inside(p: DVec3, r: f64, env: &Envelope) -> DVec3 {
    let mut q = p;
    let rho = q.truncate().length();
    let limit = (env.radius - r).max(0.0);
    if rho > limit && rho > 0.0 {
        let s = limit / rho;
        q.x *= s;
        q.y *= s;
    }
    q.z = q.z.clamp(
        r.min(0.5 * env.height),
        (env.height - r).max(0.5 * env.height),
    );
    q
}

/// One Jacobi sweep: each sphere moves by its share of every overlap, then back inside the
/// envelope. Returns the mean and the largest overlap over the overlapping pairs, each over
/// the smaller radius of the pair.
fn relax_sweep(pos: &[DVec3], radius: &[f64], env: &Envelope, out: &mut [DVec3]) -> (f64, f64) {
    let r_max = radius.iter().cloned().fold(0.0, f64::max);
    let grid = CellGrid::build(pos, 2.0 * r_max);
    // Spheres are visited cell by cell (the grid's order), so consecutive spheres share their
    // neighbours in the caches; each result is still a function of its own sphere alone and
    // is put back in index order, so the sweep's outcome does not depend on the visit order.
    let visited: Vec<(u32, DVec3, f64, usize, f64)> = grid
        .items()
        .par_iter()
        .map(|&i| {
            let i = i as usize;
            let (xi, ri) = (pos[i], radius[i]);
            let vi = ri * ri * ri;
            let mut shift = DVec3::ZERO;
            let mut worst: f64 = 0.0;
            let mut sum = 0.0;
            let mut count = 0usize;
            grid.for_each_near(xi, |j| {
                if j == i {
                    return;
                }
                let rj = radius[j];
                let dx = xi - pos[j];
                let d2 = dx.length_squared();
                let reach = ri + rj;
                if d2 < reach * reach {
                    let d = d2.sqrt();
                    let overlap = reach - d;
                    let rel = overlap / ri.min(rj);
                    worst = worst.max(rel);
                    sum += rel;
                    count += 1;
                    let vj = rj * rj * rj;
                    let dir = if d > 0.0 {
                        dx / d
                    } else {
                        // Coincident centres: separate along a direction fixed by the indices.
                        DVec3::new(1.0, (i as f64).sin(), (j as f64).cos()).normalize()
                    };
                    // 0.5: under-relaxation, an overlap shared among many neighbours.
                    shift += dir * (0.5 * overlap * vj / (vi + vj));
                }
            });
            (
                i as u32,
                project_inside(xi + shift, ri, env),
                sum,
                count,
                worst,
            )
        })
        .collect();
    let mut per = vec![(0.0, 0usize, 0.0f64); pos.len()];
    for (i, p, sum, count, worst) in visited {
        out[i as usize] = p;
        per[i as usize] = (sum, count, worst);
    }
    // Summed in index order: the same totals whatever the visit order.
    let (sum, count, worst) = per.into_iter().fold((0.0, 0usize, 0.0f64), |a, b| {
        (a.0 + b.0, a.1 + b.1, a.2.max(b.2))
    });
    (if count > 0 { sum / count as f64 } else { 0.0 }, worst)
}
