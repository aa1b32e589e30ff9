//! Every bond's pair as rank 0 keeps it while it stores its own bonds alone (issue 38): the
//! topology the acoustic emission's neighbourhoods and the end of a run read.
//!
//! The bond list is sorted by its first sphere, so its first spheres are the offsets of a
//! compressed sparse row (LAMMPS' and every sparse matrix's layout): 4 B a sphere and 4 B a
//! bond (the second spheres) where the pairs took 8 B a bond — 24 MB instead of 40 MB at 10⁶
//! spheres and five bonds a sphere. A pair is read back by a binary search of its first sphere
//! (log₂ N steps, on the acoustic emission's walks and the end's measures alone); the whole
//! list in order by walking the offsets. [`BondPairs`] is what [`super::World::bond_pairs`]
//! gives: the bonds' own list where every bond is stored, or this.

use std::ops::Range;

/// Sorted bond pairs, compressed by their first sphere.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PairList {
    /// Bonds `first[i]..first[i + 1]` have sphere i first (n + 1 offsets; empty for no list).
    first: Vec<u32>,
    /// Each bond's second sphere, in the list's order.
    second: Vec<u32>,
}

impl PairList {
    /// The list of `pairs` (sorted by their first sphere, each i < j) of `n` spheres, made in
    /// the pairs' own buffer (the second spheres moved down in it, the rest given back).
    pub fn compress(pairs: Vec<[u32; 2]>, n: usize) -> PairList {
        let mut first = vec![0u32; n + 1];
        for &[i, _] in &pairs {
            first[i as usize + 1] += 1;
        }
        for i in 0..n {
            first[i + 1] += first[i];
        }
        let mut second: Vec<u32> = pairs.into_iter().map(|[_, j]| j).collect();
        second.shrink_to_fit();
        PairList { first, second }
    }

    /// The pairs as a list again.
    pub fn expand(&self) -> Vec<[u32; 2]> {
        self.iter().collect()
    }

    pub fn len(&self) -> usize {
        self.second.len()
    }

    pub fn is_empty(&self) -> bool {
        self.second.is_empty()
    }

    /// Bond `k`'s pair.
    pub fn get(&self, k: usize) -> [u32; 2] {
        let i = self.first.partition_point(|&f| f as usize <= k) - 1;
        [i as u32, self.second[k]]
    }

    /// The bonds whose first sphere is one of `spheres`.
    pub fn of_spheres(&self, spheres: &Range<usize>) -> Range<usize> {
        if self.first.is_empty() {
            return 0..0;
        }
        self.first[spheres.start] as usize..self.first[spheres.end] as usize
    }

    /// Every pair in the list's order.
    pub fn iter(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        self.first.windows(2).enumerate().flat_map(move |(i, w)| {
            self.second[w[0] as usize..w[1] as usize]
                .iter()
                .map(move |&j| [i as u32, j])
        })
    }

    /// Bytes held (capacity).
    pub fn memory_bytes(&self) -> usize {
        4 * (self.first.capacity() + self.second.capacity())
    }
}

/// Every bond's pair as a world holds it: a list, or compressed ([`PairList`]).
#[derive(Clone, Copy, Debug)]
pub enum BondPairs<'a> {
    List(&'a [[u32; 2]]),
    Compressed(&'a PairList),
}

impl<'a> BondPairs<'a> {
    pub fn len(&self) -> usize {
        match self {
            BondPairs::List(p) => p.len(),
            BondPairs::Compressed(p) => p.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bond `k`'s pair.
    #[inline]
    pub fn get(&self, k: usize) -> [u32; 2] {
        match self {
            BondPairs::List(p) => p[k],
            BondPairs::Compressed(p) => p.get(k),
        }
    }

    /// The bonds whose first sphere is one of `spheres` (a range, the list being sorted).
    pub fn of_spheres(&self, spheres: &Range<usize>) -> Range<usize> {
        match self {
            BondPairs::List(p) => {
                p.partition_point(|p| (p[0] as usize) < spheres.start)
                    ..p.partition_point(|p| (p[0] as usize) < spheres.end)
            }
            BondPairs::Compressed(p) => p.of_spheres(spheres),
        }
    }

    /// The bond of `forward` (the bonds of one first sphere, [`BondPairs::of_spheres`]) whose
    /// second sphere is `j`, if one is (a binary search: they are sorted by it).
    pub fn find_second(&self, forward: Range<usize>, j: u32) -> Option<usize> {
        let at = match self {
            BondPairs::List(p) => p[forward.clone()].binary_search_by_key(&j, |p| p[1]),
            BondPairs::Compressed(p) => p.second[forward.clone()].binary_search(&j),
        };
        at.ok().map(|at| forward.start + at)
    }

    /// Every pair in the list's order.
    pub fn iter(&self) -> Box<dyn Iterator<Item = [u32; 2]> + 'a> {
        match *self {
            BondPairs::List(p) => Box::new(p.iter().copied()),
            BondPairs::Compressed(p) => Box::new(p.iter()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_compressed_list_reads_back_every_pair() {
        // Spheres 0 and 3 with no bond first, the last with none.
        let pairs = vec![[1, 2], [1, 5], [2, 3], [2, 4], [2, 6], [4, 5], [5, 6]];
        let list = PairList::compress(pairs.clone(), 7);
        assert_eq!(list.len(), pairs.len());
        assert_eq!(list.expand(), pairs);
        for (k, &p) in pairs.iter().enumerate() {
            assert_eq!(list.get(k), p, "bond {k}");
            assert_eq!(BondPairs::Compressed(&list).get(k), p);
        }
        let (list_of, compressed) = (BondPairs::List(&pairs), BondPairs::Compressed(&list));
        for (i, j) in [(2, 4), (2, 5), (1, 5), (0, 1), (6, 6)] {
            let forward = list_of.of_spheres(&(i..i + 1));
            assert_eq!(
                compressed.find_second(forward.clone(), j),
                list_of.find_second(forward, j)
            );
        }
        assert_eq!(compressed.find_second(2..5, 4), Some(3));
        for r in [0..7, 0..1, 2..3, 3..5, 6..7, 4..4] {
            assert_eq!(
                BondPairs::Compressed(&list).of_spheres(&r),
                BondPairs::List(&pairs).of_spheres(&r),
                "{r:?}"
            );
        }
        assert_eq!(list.memory_bytes(), 4 * (8 + 7));
        let empty = PairList::default();
        assert!(empty.is_empty() && empty.iter().next().is_none());
        assert_eq!(empty.of_spheres(&(0..0)), 0..0);
    }
}
