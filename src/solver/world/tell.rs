//! The measuring rank tells the others which bonds it watches (issue 38).
//!
//! The acoustic emission's events watch the bonds around their cracks, which only rank 0 finds
//! (it alone keeps the bonds' topology); every rank probes its own of them each step
//! ([`World::probe_step`]). So rank 0 broadcasts the watched list whenever it may have changed
//! — as the change since it last told it (the bonds no longer watched, the bonds newly watched
//! or read otherwise: a few a step where the whole list is thousands), each rank applying it
//! to the list it was told before.

use super::{Reads, World};

/// What rank 0 told the others last: the list they hold.
#[derive(Clone, Debug, Default)]
pub(crate) struct Told {
    bonds: Vec<u32>,
    reads: Vec<Reads>,
}

/// The change from the list (`old`, `old_reads`) to (`new`, `new_reads`), both sorted by bond,
/// as bytes: the count and bonds of those dropped, then the count and (bond, reads) of those
/// added or read otherwise (little-endian u32s, a byte of reads).
pub(crate) fn encode_change(
    (old, old_reads): (&[u32], &[Reads]),
    (new, new_reads): (&[u32], &[Reads]),
    out: &mut Vec<u8>,
) {
    out.clear();
    let (mut dropped, mut set) = (Vec::new(), Vec::new());
    let (mut i, mut j) = (0, 0);
    while i < old.len() || j < new.len() {
        match (old.get(i), new.get(j)) {
            (Some(&a), Some(&b)) if a == b => {
                if old_reads[i] != new_reads[j] {
                    set.push((b, new_reads[j]));
                }
                i += 1;
                j += 1;
            }
            (Some(&a), Some(&b)) if a < b => {
                dropped.push(a);
                i += 1;
            }
            (Some(&a), None) => {
                dropped.push(a);
                i += 1;
            }
            (_, Some(&b)) => {
                set.push((b, new_reads[j]));
                j += 1;
            }
            (None, None) => unreachable!(),
        }
    }
    out.extend_from_slice(&(dropped.len() as u32).to_le_bytes());
    for b in dropped {
        out.extend_from_slice(&b.to_le_bytes());
    }
    out.extend_from_slice(&(set.len() as u32).to_le_bytes());
    for (b, r) in set {
        out.extend_from_slice(&b.to_le_bytes());
        out.push(r);
    }
}

/// The list (`bonds`, `reads`, sorted by bond) changed by [`encode_change`]'s `bytes`.
pub(crate) fn apply_change(bytes: &[u8], bonds: &mut Vec<u32>, reads: &mut Vec<Reads>) {
    let u32_at =
        |k: usize| u32::from_le_bytes([bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]]);
    let dropped = u32_at(0) as usize;
    let gone: Vec<u32> = (0..dropped).map(|k| u32_at(4 + 4 * k)).collect();
    let at = 4 + 4 * dropped;
    let set: Vec<(u32, Reads)> = (0..u32_at(at) as usize)
        .map(|k| (u32_at(at + 4 + 5 * k), bytes[at + 8 + 5 * k]))
        .collect();
    let (old, old_reads) = (std::mem::take(bonds), std::mem::take(reads));
    let (mut i, mut g, mut s) = (0, 0, 0);
    while i < old.len() || s < set.len() {
        let next_set = set.get(s).map(|x| x.0);
        match old.get(i) {
            Some(&b) if next_set.is_none_or(|n| b < n) => {
                if gone.get(g) == Some(&b) {
                    g += 1;
                } else {
                    bonds.push(b);
                    reads.push(old_reads[i]);
                }
                i += 1;
            }
            Some(&b) if next_set == Some(b) => {
                bonds.push(b);
                reads.push(set[s].1);
                i += 1;
                s += 1;
            }
            _ => {
                bonds.push(set[s].0);
                reads.push(set[s].1);
                s += 1;
            }
        }
    }
}

impl World {
    /// The bonds the measuring rank watches (`asked`, sorted) and what it reads of each
    /// (`reads`), from rank 0 to every rank of a distributed world, which probes its own of them
    /// at each [`World::probe_step`]: the change since rank 0 last told it (see the module). A
    /// collective whenever the list may have changed; nothing in one process.
    pub fn broadcast_watched(&mut self, asked: &mut Vec<u32>, reads: &mut Vec<Reads>) {
        let root = self.receives_probes();
        let told = &mut self.probe_scratch.told;
        let Some(part) = self.partition.as_deref_mut() else {
            return;
        };
        let mut bytes = Vec::new();
        if root {
            encode_change((&told.bonds, &told.reads), (asked, reads), &mut bytes);
            told.bonds.clone_from(asked);
            told.reads.clone_from(reads);
        }
        part.broadcast_counted(&mut bytes);
        if !root {
            apply_change(&bytes, asked, reads);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_list_changed_by_its_change_is_the_new_list() {
        let old: (Vec<u32>, Vec<Reads>) = (vec![2, 5, 7, 9, 12], vec![1, 2, 3, 1, 2]);
        let new: (Vec<u32>, Vec<Reads>) = (vec![1, 5, 7, 10, 12, 20], vec![2, 2, 1, 3, 2, 1]);
        let mut bytes = Vec::new();
        encode_change((&old.0, &old.1), (&new.0, &new.1), &mut bytes);
        // Dropped 2 and 9; set 1, 7 (read otherwise), 10 and 20.
        assert_eq!(bytes.len(), 4 + 2 * 4 + 4 + 4 * 5);
        let (mut bonds, mut reads) = old.clone();
        apply_change(&bytes, &mut bonds, &mut reads);
        assert_eq!((bonds, reads), new);
        // From nothing (a first telling) and to nothing (every event closed).
        encode_change((&[], &[]), (&new.0, &new.1), &mut bytes);
        let (mut bonds, mut reads) = (Vec::new(), Vec::new());
        apply_change(&bytes, &mut bonds, &mut reads);
        assert_eq!((bonds.clone(), reads.clone()), new);
        encode_change((&new.0, &new.1), (&[], &[]), &mut bytes);
        apply_change(&bytes, &mut bonds, &mut reads);
        assert!(bonds.is_empty() && reads.is_empty());
    }
}
