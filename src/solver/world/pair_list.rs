//! Every bond's pair as rank 0 keeps it while it stores its own bonds alone (issue 38): the
//! topology the acoustic emission's neighbourhoods and the end of a run read.
//!
//! The bond list is sorted by its first sphere, so its first spheres are the offsets of a
//! compressed sparse row (LAMMPS' and every sparse matrix's layout): 4 B a sphere and 4 B a
//! bond (the second spheres) where the pairs took 8 B a bond — 24 MB instead of 40 MB at 10⁶
//! spheres and five bonds a sphere. A pair is read back by a binary search of its first sphere
//! (log₂ N steps, on the acoustic emission's walks and the end's measures alone); the whole
//! list in order by walking the offsets. The list's first bonds may be left out where the
//! rank stores them as its own list's first (rank 0's own bonds are the list's first range,
//! 5 MB of second spheres at 10⁶ on 4 ranks): [`BondPairs::Split`] reads them there.
//! [`BondPairs`] is what [`super::World::bond_pairs`] gives: the bonds' own list where every
//! bond is stored, or this.

use std::ops::Range;

/// Sorted bond pairs, compressed by their first sphere.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PairList {
    /// The first bonds left out (held in the rank's own list: [`BondPairs::Split`]).
    skip: usize,
    /// Bonds `first[i]..first[i + 1]` have sphere i first (n + 1 offsets into the whole list;
    /// empty for no list).
    first: Vec<u32>,
    /// Each bond's second sphere from `skip` on, in the list's order.
    second: Vec<u32>,
}

impl PairList {
    /// The list of `pairs` (sorted by their first sphere, each i < j) of `n` spheres, made in
    /// the pairs' own buffer (the second spheres moved down in it, the rest given back).
    pub fn compress(pairs: Vec<[u32; 2]>, n: usize) -> PairList {
        PairList::compress_after(pairs, n, 0)
    }

    /// [`PairList::compress`] leaving out the first `skip` bonds' second spheres (a whole
    /// number of first spheres' bonds, held in the rank's own list).
    pub fn compress_after(pairs: Vec<[u32; 2]>, n: usize, skip: usize) -> PairList {
        let mut first = vec![0u32; n + 1];
        for &[i, _] in &pairs {
            first[i as usize + 1] += 1;
        }
        for i in 0..n {
            first[i + 1] += first[i];
        }
        debug_assert!(
            skip == 0 || first.contains(&(skip as u32)),
            "a sphere's bonds split"
        );
        let mut second: Vec<u32> = pairs.into_iter().skip(skip).map(|[_, j]| j).collect();
        second.shrink_to_fit();
        PairList {
            skip,
            first,
            second,
        }
    }

    /// The pairs as a list again, the first left out (`head`, from the rank's own list) before.
    pub fn expand(&self, head: &[[u32; 2]]) -> Vec<[u32; 2]> {
        assert_eq!(head.len(), self.skip, "the pairs left out of the list");
        let mut all = Vec::with_capacity(self.len());
        all.extend_from_slice(head);
        all.extend(self.iter());
        all
    }

    /// The first bonds left out.
    pub fn skip(&self) -> usize {
        self.skip
    }

    /// Every bond's count, those left out too.
    pub fn len(&self) -> usize {
        self.skip + self.second.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bond `k`'s pair (one of those held: `skip` or above).
    pub fn get(&self, k: usize) -> [u32; 2] {
        let i = self.first.partition_point(|&f| f as usize <= k) - 1;
        [i as u32, self.second[k - self.skip]]
    }

    /// The bonds whose first sphere is one of `spheres`.
    pub fn of_spheres(&self, spheres: &Range<usize>) -> Range<usize> {
        if self.first.is_empty() {
            return 0..0;
        }
        self.first[spheres.start] as usize..self.first[spheres.end] as usize
    }

    /// Every pair held (from `skip` on) in the list's order.
    pub fn iter(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        let skip = self.skip;
        self.first
            .windows(2)
            .enumerate()
            .filter(move |(_, w)| w[0] as usize >= skip)
            .flat_map(move |(i, w)| {
                self.second[w[0] as usize - skip..w[1] as usize - skip]
                    .iter()
                    .map(move |&j| [i as u32, j])
            })
    }

    /// Bytes held (capacity).
    pub fn memory_bytes(&self) -> usize {
        4 * (self.first.capacity() + self.second.capacity())
    }
}

/// Every bond's pair as a world holds it: a list, or compressed ([`PairList`]) after the
/// first bonds, which are the rank's own list's first (`head`: empty where none are left
/// out).
#[derive(Clone, Copy, Debug)]
pub enum BondPairs<'a> {
    List(&'a [[u32; 2]]),
    Split {
        head: &'a [[u32; 2]],
        tail: &'a PairList,
    },
}

impl<'a> BondPairs<'a> {
    pub fn len(&self) -> usize {
        match self {
            BondPairs::List(p) => p.len(),
            BondPairs::Split { tail, .. } => tail.len(),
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
            BondPairs::Split { head, tail } => match head.get(k) {
                Some(&pair) => pair,
                None => tail.get(k),
            },
        }
    }

    /// The bonds whose first sphere is one of `spheres` (a range, the list being sorted).
    pub fn of_spheres(&self, spheres: &Range<usize>) -> Range<usize> {
        match self {
            BondPairs::List(p) => {
                p.partition_point(|p| (p[0] as usize) < spheres.start)
                    ..p.partition_point(|p| (p[0] as usize) < spheres.end)
            }
            BondPairs::Split { tail, .. } => tail.of_spheres(spheres),
        }
    }

    /// The bond of `forward` (the bonds of one first sphere, [`BondPairs::of_spheres`]) whose
    /// second sphere is `j`, if one is (a binary search: they are sorted by it).
    pub fn find_second(&self, forward: Range<usize>, j: u32) -> Option<usize> {
        // A first sphere's bonds lie all in the head or all after it.
        let at = match self {
            BondPairs::List(p) => p[forward.clone()].binary_search_by_key(&j, |p| p[1]),
            BondPairs::Split { head, .. } if forward.start < head.len() => {
                head[forward.clone()].binary_search_by_key(&j, |p| p[1])
            }
            BondPairs::Split { tail, .. } => {
                tail.second[forward.start - tail.skip..forward.end - tail.skip].binary_search(&j)
            }
        };
        at.ok().map(|at| forward.start + at)
    }

    /// Every pair in the list's order.
    pub fn iter(&self) -> Box<dyn Iterator<Item = [u32; 2]> + 'a> {
        match *self {
            BondPairs::List(p) => Box::new(p.iter().copied()),
            BondPairs::Split { head, tail } => Box::new(head.iter().copied().chain(tail.iter())),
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
        assert_eq!(list.expand(&[]), pairs);
        let compressed = BondPairs::Split {
            head: &[],
            tail: &list,
        };
        for (k, &p) in pairs.iter().enumerate() {
            assert_eq!(list.get(k), p, "bond {k}");
            assert_eq!(compressed.get(k), p);
        }
        // Spheres 0–2's bonds (the first five) in a list of their own, the rest compressed.
        let tail = PairList::compress_after(pairs.clone(), 7, 5);
        let split = BondPairs::Split {
            head: &pairs[..5],
            tail: &tail,
        };
        assert_eq!(split.len(), pairs.len());
        assert_eq!(split.iter().collect::<Vec<_>>(), pairs);
        assert_eq!(tail.expand(&pairs[..5]), pairs);
        assert_eq!(tail.memory_bytes(), 4 * (8 + 2));
        for (k, &p) in pairs.iter().enumerate() {
            assert_eq!(split.get(k), p, "bond {k} of the split list");
        }
        for (i, j) in [(2, 4), (2, 5), (4, 5), (5, 6), (5, 5)] {
            let forward = split.of_spheres(&(i..i + 1));
            assert_eq!(
                split.find_second(forward.clone(), j),
                BondPairs::List(&pairs).find_second(forward, j),
                "{i}-{j}"
            );
        }
        let list_of = BondPairs::List(&pairs);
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
                compressed.of_spheres(&r),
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
