//! A sphere's bonds without the world's bond adjacency (issue 38).
//!
//! The tracker's walks over an event's neighbourhood read each sphere's bonds. One process reads
//! them from the world's adjacency, which its steps gather over. Rank 0 of a distributed run
//! steps over its own bonds' adjacency alone and keeps of the rest what the end of the run
//! reads (every bond's pair, sorted by (i, j), and every initial position); the whole adjacency
//! (4 B a sphere and 8 a bond: 44 MB at 10⁶ spheres) it would hold for the tracker alone is
//! replaced by this: a sphere's *forward* bonds (those it is the first sphere of) are a range
//! of the sorted pairs (rank 0 keeps them compressed by their first sphere, whose offsets are
//! these ranges: [`crate::solver::PairList`]), its *backward* ones (it is the second) are
//! found among the spheres of the cells around it in a cell list over the initial positions —
//! the linked-cell search of every DEM code (Allen & Tildesley, *Computer Simulation of
//! Liquids*, 1987, §5.3.2), a cell as wide as the longest bond, so that a bonded partner lies
//! in one of the 27 cells about a sphere (the contact search's [`CellGrid`]; 4 B a sphere and
//! 4 a cell: with a list of its own of the forward ranges, 4 B a sphere more, it measured
//! 9.3 B a sphere at 20,000 spheres, 9 MB at 10⁶).
//!
//! [`Neighbourhood::bonds_of`] gives the bonds in the adjacency's order (partner order: the
//! backward ones by their first sphere, then the forward ones by their second), so the walks
//! find the same sets in the same order either way.

use crate::solver::grid::CellGrid;
use crate::solver::{BondPairs, World};
use glam::DVec3;

/// A sphere's bonds from the sorted pairs and a cell list over the initial positions.
#[derive(Clone, Debug, Default)]
pub struct Neighbourhood {
    /// The initial positions binned into cells as wide as the longest bond.
    grid: CellGrid,
}

impl Neighbourhood {
    /// The neighbourhood of the spheres at `x0` bonded by `pairs` (sorted by (i, j), i < j).
    pub fn new(x0: &[DVec3], pairs: BondPairs) -> Neighbourhood {
        let longest = pairs
            .iter()
            .map(|[i, j]| x0[i as usize].distance(x0[j as usize]))
            .fold(0.0f64, f64::max);
        let grid = if pairs.is_empty() {
            CellGrid::default()
        } else {
            CellGrid::build(x0, longest.max(f64::MIN_POSITIVE))
        };
        Neighbourhood { grid }
    }

    /// The bonds of sphere `k` (indices of `pairs`, the list this was made of; `x0` its
    /// initial positions) into `out`, in partner order, as the world's adjacency gives them.
    pub fn bonds_of(&self, k: usize, x0: &[DVec3], pairs: BondPairs, out: &mut Vec<usize>) {
        out.clear();
        if pairs.is_empty() {
            return;
        }
        // A backward bond's first sphere is below k, in one of the 27 cells about it.
        self.grid.for_each_near(x0[k], |m| {
            if m < k
                && let Some(b) = pairs.find_second(pairs.of_spheres(&(m..m + 1)), k as u32)
            {
                out.push(b);
            }
        });
        // By first sphere, as the pairs are sorted.
        out.sort_unstable();
        out.extend(pairs.of_spheres(&(k..k + 1)));
    }

    /// Bytes it holds (capacity).
    pub fn memory_bytes(&self) -> usize {
        self.grid.memory_bytes()
    }
}

/// The bonds of sphere `k` into `out`, in partner order: from the world's adjacency where it
/// holds one, else from the neighbourhood's cell list (the same bonds in the same order).
pub(super) fn bonds_of(
    world: &World,
    k: usize,
    grid: &mut Option<Neighbourhood>,
    out: &mut Vec<usize>,
) {
    if world.holds_bond_adjacency() {
        out.clear();
        out.extend(world.bonds_of(k));
        return;
    }
    let (x0, pairs) = (world.initial_positions(), world.bond_pairs());
    grid.get_or_insert_with(|| Neighbourhood::new(x0, pairs))
        .bonds_of(k, x0, pairs, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::bonds::Adjacency;

    #[test]
    fn a_spheres_bonds_are_the_adjacencys_in_its_order() {
        // A jittered lattice of 6 × 5 × 4 spheres, each bonded to the neighbours within 1.5
        // spacings, and a few long bonds across it.
        let mut x0 = Vec::new();
        for z in 0..4 {
            for y in 0..5 {
                for x in 0..6 {
                    let k = x0.len() as f64;
                    let jitter = DVec3::new((k * 0.37).sin(), (k * 0.71).cos(), (k * 1.3).sin());
                    x0.push(DVec3::new(x as f64, y as f64, z as f64) + 0.1 * jitter);
                }
            }
        }
        let n = x0.len();
        let mut pairs = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                if x0[i].distance(x0[j]) < 1.5 || (i % 17 == 0 && j == n - 1 - i % 5) {
                    pairs.push([i as u32, j as u32]);
                }
            }
        }
        let adjacency = Adjacency::of_pairs(n, &pairs);
        let grid = Neighbourhood::new(&x0, BondPairs::List(&pairs));
        let mut out = Vec::new();
        for k in 0..n {
            grid.bonds_of(k, &x0, BondPairs::List(&pairs), &mut out);
            let expected: Vec<usize> = adjacency.pairs_of(k).collect();
            assert_eq!(out, expected, "sphere {k}");
        }
    }

    #[test]
    fn no_spheres_or_no_bonds_give_no_bonds() {
        let _ = Neighbourhood::new(&[], BondPairs::List(&[]));
        let x0 = [DVec3::ZERO, DVec3::X];
        let grid = Neighbourhood::new(&x0, BondPairs::List(&[]));
        let mut out = vec![7];
        grid.bonds_of(1, &x0, BondPairs::List(&[]), &mut out);
        assert!(out.is_empty());
    }
}
