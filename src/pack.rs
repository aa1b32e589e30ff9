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

use crate::contact::CellGrid;
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Bump when the algorithm changes, so cached packings are not reused across versions.
const ALGORITHM_VERSION: u32 = 5;
/// Sweeps over which the radii grow to their final size.
const GROWTH_SWEEPS: usize = 400;
/// Upper bound on the relaxation sweeps after growth.
const MAX_RELAX_SWEEPS: usize = 3000;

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

/// Figures of a packing within interaction range β.
#[derive(Clone, Debug, serde::Serialize)]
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

/// Errors of the packer.
#[derive(Debug, thiserror::Error)]
pub enum PackError {
    #[error("cannot pack {0} spheres: need at least 2")]
    TooFew(usize),
    #[error(
        "the packing has an overlap of {overlap:.3} of r_i + r_j, beyond the interaction range \
         β = {beta}: lower the solid fraction"
    )]
    OverlapBeyondRange { overlap: f64, beta: f64 },
}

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
    let pairs = crate::contact::find_pairs(pos, 2.0 * r_max, |i, j| r[i] + r[j]);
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
    let totals = out
        .par_iter_mut()
        .enumerate()
        .map(|(i, o)| {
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
            *o = project_inside(xi + shift, ri, env);
            (sum, count, worst)
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold((0.0, 0usize, 0.0f64), |a, b| {
            (a.0 + b.0, a.1 + b.1, a.2.max(b.2))
        });
    let (sum, count, worst) = totals;
    (if count > 0 { sum / count as f64 } else { 0.0 }, worst)
}

/// Figures of a packing within interaction range β (Eqs. 16, 22).
pub fn stats(packing: &Packing, env: &Envelope, beta: f64) -> PackingStats {
    let n = packing.pos.len();
    let pairs = crate::contact::bonded_pairs(&packing.pos, &packing.radius, beta);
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
    let touching = crate::contact::find_pairs(&packing.pos, 2.0 * r_max, |i, j| {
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

/// Where packings are cached: `$DEMLAB_CACHE`, else `$XDG_CACHE_HOME/demlab`, else
/// `~/.cache/demlab`, else `.demlab-cache` in the working directory.
pub fn cache_dir() -> PathBuf {
    if let Ok(dir) = std::env::var("DEMLAB_CACHE") {
        return PathBuf::from(dir);
    }
    if let Ok(dir) = std::env::var("XDG_CACHE_HOME") {
        return Path::new(&dir).join("demlab");
    }
    if let Ok(home) = std::env::var("HOME") {
        return Path::new(&home).join(".cache").join("demlab");
    }
    PathBuf::from(".demlab-cache")
}

/// Pack, or load the packing from the cache if it was made before with the same request.
/// Returns the packing and whether it came from the cache.
pub fn pack_cached(req: &PackRequest) -> Result<(Packing, bool), PackError> {
    pack_cached_with_progress(req, &|_| {})
}

/// [`pack_cached`] with the packer's progress (0 to 1).
pub fn pack_cached_with_progress(
    req: &PackRequest,
    progress: &dyn Fn(f64),
) -> Result<(Packing, bool), PackError> {
    let path = cache_dir().join("packings").join(req.cache_key());
    if let Ok(text) = std::fs::read_to_string(&path)
        && let Some(p) = parse_csv(&text)
        && p.pos.len() == req.spheres
    {
        return Ok((p, true));
    }
    let packing = pack_with_progress(req, progress)?;
    let write = || -> std::io::Result<()> {
        std::fs::create_dir_all(path.parent().unwrap_or(Path::new(".")))?;
        // A private temporary name: concurrent runs may pack the same request at once.
        let tmp = path.with_extension(format!(
            "tmp.{}.{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::write(&tmp, to_csv(&packing))?;
        std::fs::rename(&tmp, &path)
    };
    // A cache that cannot be written only costs time next run.
    if let Err(e) = write() {
        eprintln!(
            "note: could not cache the packing at {}: {e}",
            path.display()
        );
    }
    Ok((packing, false))
}

/// `x,y,z,r,skin` rows in metres, with a header; f64 written exactly (shortest round-trip).
pub fn to_csv(p: &Packing) -> String {
    let mut s = String::with_capacity(p.pos.len() * 100);
    s.push_str("x,y,z,r,skin\n");
    for ((x, r), skin) in p.pos.iter().zip(&p.radius).zip(&p.skin) {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            x.x,
            x.y,
            x.z,
            r,
            u8::from(*skin)
        ));
    }
    s
}

/// Read the format of [`to_csv`]; `None` if malformed.
pub fn parse_csv(text: &str) -> Option<Packing> {
    let mut lines = text.lines();
    if lines.next()? != "x,y,z,r,skin" {
        return None;
    }
    let mut p = Packing::default();
    for line in lines {
        if line.is_empty() {
            continue;
        }
        let mut it = line.split(',');
        let mut f = || it.next()?.parse::<f64>().ok();
        let (x, y, z, r, skin) = (f()?, f()?, f()?, f()?, f()?);
        p.pos.push(DVec3::new(x, y, z));
        p.radius.push(r);
        p.skin.push(skin != 0.0);
    }
    Some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_is_exact() {
        let p = Packing {
            pos: vec![DVec3::new(0.1, -2e-5, 1.0 / 3.0)],
            radius: vec![1.234_567_890_123e-4],
            skin: vec![true],
        };
        assert_eq!(parse_csv(&to_csv(&p)), Some(p));
    }
}
