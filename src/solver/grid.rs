//! Neighbour search on a grid (paper §4.3): a uniform cell list built by counting sort,
//! linear in N.
//!
//! Used to create the bonds at start (Eq. 16) and to find new frictional contacts during the
//! run within a Verlet skin. Every result is sorted by `(i, j)` with `i < j`, so it does not
//! depend on the number of threads.

use glam::DVec3;
use rayon::prelude::*;

/// A uniform grid of cubic cells over the bounding box of a point set.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    origin: DVec3,
    inv_cell: f64,
    dims: [usize; 3],
    /// `start[c]..start[c+1]` indexes `items` for cell c.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl CellGrid {
    /// Bin `pos` into cells of edge at least `cell` [m]. The edge grows if the box would need
    /// more than 8 cells per point (a particle that flew far away must not exhaust memory).
    pub fn build(pos: &[DVec3], cell: f64) -> Self {
        assert!(cell > 0.0 && cell.is_finite(), "cell size must be positive");
        let (lo, hi) = bounding_box(pos);
        let extent = (hi - lo).max(DVec3::splat(cell));
        let mut edge = cell;
        let max_cells = (8 * pos.len()).max(64) as f64;
        loop {
            let cells = (extent / edge).ceil();
            if cells.x * cells.y * cells.z <= max_cells {
                break;
            }
            edge *= 1.25;
        }
        let dims = [
            ((extent.x / edge).ceil() as usize).max(1),
            ((extent.y / edge).ceil() as usize).max(1),
            ((extent.z / edge).ceil() as usize).max(1),
        ];
        let mut grid = CellGrid {
            origin: lo,
            inv_cell: 1.0 / edge,
            dims,
            start: Vec::new(),
            items: Vec::new(),
        };
        let ncell = dims[0] * dims[1] * dims[2];
        let cell_of: Vec<u32> = pos.par_iter().map(|&p| grid.cell_index(p) as u32).collect();
        let mut count = vec![0u32; ncell + 1];
        for &c in &cell_of {
            count[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; pos.len()];
        for (i, &c) in cell_of.iter().enumerate() {
            items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        grid.start = count;
        grid.items = items;
        grid
    }

    #[inline]
    fn coords(&self, p: DVec3) -> [usize; 3] {
        let q = (p - self.origin) * self.inv_cell;
        [
            (q.x.max(0.0) as usize).min(self.dims[0] - 1),
            (q.y.max(0.0) as usize).min(self.dims[1] - 1),
            (q.z.max(0.0) as usize).min(self.dims[2] - 1),
        ]
    }

    #[inline]
    fn cell_index(&self, p: DVec3) -> usize {
        let c = self.coords(p);
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// The points cell by cell (cells in z, y, x order; within a cell by index): a spatially
    /// coherent order to visit them in.
    pub fn items(&self) -> &[u32] {
        &self.items
    }

    /// Bytes it holds (capacity).
    pub fn memory_bytes(&self) -> usize {
        4 * (self.start.capacity() + self.items.capacity())
    }

    /// Call `f(j)` for every point in the 27 cells around `p`.
    #[inline]
    pub fn for_each_near(&self, p: DVec3, mut f: impl FnMut(usize)) {
        let c = self.coords(p);
        let lo = |k: usize| c[k].saturating_sub(1);
        let hi = |k: usize| (c[k] + 1).min(self.dims[k] - 1);
        for z in lo(2)..=hi(2) {
            for y in lo(1)..=hi(1) {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let a = self.start[row + lo(0)] as usize;
                let b = self.start[row + hi(0) + 1] as usize;
                for &j in &self.items[a..b] {
                    f(j as usize);
                }
            }
        }
    }
}

fn bounding_box(pos: &[DVec3]) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for &p in pos {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    if pos.is_empty() {
        (DVec3::ZERO, DVec3::ZERO)
    } else {
        (lo, hi)
    }
}

/// All pairs `i < j` whose centre distance is below `reach(i, j)`, sorted by `(i, j)`.
/// `max_reach` bounds every `reach` and sets the cell size.
pub fn find_pairs(
    pos: &[DVec3],
    max_reach: f64,
    reach: impl Fn(usize, usize) -> f64 + Sync,
) -> Vec<(u32, u32)> {
    find_pairs_where(pos, max_reach, reach, |_, _| true)
}

/// [`find_pairs`] keeping only the pairs `keep` accepts (asked after the distance test).
///
/// Memory: each chunk of particles collects its pairs in one vector and the result is their
/// exact concatenation, so the search holds about twice its result at most (a vector per
/// particle cost some 80 bytes per sphere more at a million spheres).
pub fn find_pairs_where(
    pos: &[DVec3],
    max_reach: f64,
    reach: impl Fn(usize, usize) -> f64 + Sync,
    keep: impl Fn(usize, usize) -> bool + Sync,
) -> Vec<(u32, u32)> {
    const CHUNK: usize = 4096;
    let grid = CellGrid::build(pos, max_reach);
    let per_chunk: Vec<Vec<(u32, u32)>> = (0..pos.len().div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut out = Vec::new();
            let mut found = Vec::new();
            for i in c * CHUNK..((c + 1) * CHUNK).min(pos.len()) {
                found.clear();
                grid.for_each_near(pos[i], |j| {
                    if j > i {
                        let r = reach(i, j);
                        if pos[i].distance_squared(pos[j]) < r * r && keep(i, j) {
                            found.push(j as u32);
                        }
                    }
                });
                found.sort_unstable();
                out.extend(found.iter().map(|&j| (i as u32, j)));
            }
            out
        })
        .collect();
    let mut pairs = Vec::with_capacity(per_chunk.iter().map(Vec::len).sum());
    for chunk in per_chunk {
        pairs.extend_from_slice(&chunk);
    }
    pairs
}

/// The O(N²) reference for [`find_pairs`], for tests.
pub fn brute_force_pairs(pos: &[DVec3], reach: impl Fn(usize, usize) -> f64) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let r = reach(i, j);
            if pos[i].distance_squared(pos[j]) < r * r {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}

/// Pairs bonded at start: spheres within the interaction range
/// `1 − β ≤ d/(r_i + r_j) ≤ 1 + β` (Eq. 16). Sorted by `(i, j)`.
pub fn bonded_pairs(pos: &[DVec3], radius: &[f64], beta: f64) -> Vec<(u32, u32)> {
    let r_max = radius.iter().cloned().fold(0.0, f64::max);
    let reach = |i: usize, j: usize| (1.0 + beta) * (radius[i] + radius[j]) * (1.0 + 1e-12);
    find_pairs(pos, 2.0 * r_max * (1.0 + beta) * (1.0 + 1e-9), reach)
        .into_iter()
        .filter(|&(i, j)| {
            let (i, j) = (i as usize, j as usize);
            let ratio = pos[i].distance(pos[j]) / (radius[i] + radius[j]);
            (1.0 - beta..=1.0 + beta).contains(&ratio)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_handles_a_single_point_and_an_outlier() {
        let pos = vec![DVec3::ZERO, DVec3::splat(1e6)];
        let pairs = find_pairs(&pos, 1.0, |_, _| 1.0);
        assert!(pairs.is_empty());
    }
}
