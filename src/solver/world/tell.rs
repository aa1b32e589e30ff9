//! The measuring rank tells the others which bonds it watches (issue 38).
//!
//! The acoustic emission's events watch the bonds around their cracks, which only rank 0 finds
//! (it alone keeps the bonds' topology); every rank probes its own of them each step
//! ([`World::probe_step`]). So rank 0 broadcasts the watched list whenever it may have changed
//! — as the change since it last told it (the bonds no longer watched, the bonds newly watched
//! or read otherwise: a few a step where the whole list is thousands), each rank applying it
//! to the list it was told before.

use super::{Reads, World};

/// What rank 0 told the others last (the list they hold), and the message's buffer: kept
/// between tellings so a step that tells allocates nothing once they have grown. On the other
/// ranks the list's vectors are where the changed list is made before it is swapped in.
#[derive(Clone, Debug, Default)]
pub(crate) struct Told {
    bonds: Vec<u32>,
    reads: Vec<Reads>,
    bytes: Vec<u8>,
}

/// The walk from the list (`old`, `old_reads`) to (`new`, `new_reads`), both sorted by bond:
/// `dropped` for each bond of the old alone, `set` for each of the new alone or read otherwise,
/// in bond order.
fn walk_change(
    (old, old_reads): (&[u32], &[Reads]),
    (new, new_reads): (&[u32], &[Reads]),
    mut dropped: impl FnMut(u32),
    mut set: impl FnMut(u32, Reads),
) {
    let (mut i, mut j) = (0, 0);
    while i < old.len() || j < new.len() {
        match (old.get(i), new.get(j)) {
            (Some(&a), Some(&b)) if a == b => {
                if old_reads[i] != new_reads[j] {
                    set(b, new_reads[j]);
                }
                i += 1;
                j += 1;
            }
            (Some(&a), Some(&b)) if a < b => {
                dropped(a);
                i += 1;
            }
            (Some(&a), None) => {
                dropped(a);
                i += 1;
            }
            (_, Some(&b)) => {
                set(b, new_reads[j]);
                j += 1;
            }
            (None, None) => unreachable!(),
        }
    }
}

/// The change from the list `old` to `new` (each its bonds and reads, sorted by bond) as
/// bytes: the count and bonds of those dropped, then the count and (bond, reads) of those
/// added or read otherwise (little-endian u32s, a byte of reads).
pub(crate) fn encode_change(old: (&[u32], &[Reads]), new: (&[u32], &[Reads]), out: &mut Vec<u8>) {
    out.clear();
    // Each part's count goes in front of it once the walk has counted it.
    let mut count = 0u32;
    out.extend_from_slice(&[0; 4]);
    walk_change(
        old,
        new,
        |b| {
            out.extend_from_slice(&b.to_le_bytes());
            count += 1;
        },
        |_, _| {},
    );
    out[..4].copy_from_slice(&count.to_le_bytes());
    let at = out.len();
    count = 0;
    out.extend_from_slice(&[0; 4]);
    walk_change(
        old,
        new,
        |_| {},
        |b, r| {
            out.extend_from_slice(&b.to_le_bytes());
            out.push(r);
            count += 1;
        },
    );
    out[at..at + 4].copy_from_slice(&count.to_le_bytes());
}

/// The list (`bonds`, `reads`, sorted by bond) changed by [`encode_change`]'s `bytes`, made in
/// `spare` (its vectors' capacity reused) and swapped in.
pub(crate) fn apply_change(
    bytes: &[u8],
    bonds: &mut Vec<u32>,
    reads: &mut Vec<Reads>,
    spare: (&mut Vec<u32>, &mut Vec<Reads>),
) {
    let u32_at =
        |k: usize| u32::from_le_bytes([bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]]);
    let dropped = u32_at(0) as usize;
    let gone = |g: usize| u32_at(4 + 4 * g);
    let at = 4 + 4 * dropped;
    let sets = u32_at(at) as usize;
    let set = |s: usize| (u32_at(at + 4 + 5 * s), bytes[at + 8 + 5 * s]);
    let (new, new_reads) = spare;
    new.clear();
    new_reads.clear();
    let (mut i, mut g, mut s) = (0, 0, 0);
    while i < bonds.len() || s < sets {
        match (bonds.get(i).copied(), (s < sets).then(|| set(s))) {
            (Some(b), next) if next.is_none_or(|(n, _)| b < n) => {
                if g < dropped && gone(g) == b {
                    g += 1;
                } else {
                    new.push(b);
                    new_reads.push(reads[i]);
                }
                i += 1;
            }
            // Read otherwise.
            (Some(b), Some((n, r))) if n == b => {
                new.push(b);
                new_reads.push(r);
                i += 1;
                s += 1;
            }
            // Added (the loop runs while a set bond is left or an old one).
            (_, next) => {
                let (n, r) = next.expect("a bond set");
                new.push(n);
                new_reads.push(r);
                s += 1;
            }
        }
    }
    std::mem::swap(bonds, new);
    std::mem::swap(reads, new_reads);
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
        if root {
            encode_change((&told.bonds, &told.reads), (asked, reads), &mut told.bytes);
            told.bonds.clone_from(asked);
            told.reads.clone_from(reads);
        } else {
            told.bytes.clear();
        }
        part.broadcast_counted(&mut told.bytes);
        if !root {
            apply_change(
                &told.bytes,
                asked,
                reads,
                (&mut told.bonds, &mut told.reads),
            );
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
        let mut spare = (Vec::new(), Vec::new());
        let (mut bonds, mut reads) = old.clone();
        apply_change(&bytes, &mut bonds, &mut reads, (&mut spare.0, &mut spare.1));
        assert_eq!((bonds, reads), new);
        // From nothing (a first telling) and to nothing (every event closed).
        encode_change((&[], &[]), (&new.0, &new.1), &mut bytes);
        let (mut bonds, mut reads) = (Vec::new(), Vec::new());
        apply_change(&bytes, &mut bonds, &mut reads, (&mut spare.0, &mut spare.1));
        assert_eq!((bonds.clone(), reads.clone()), new);
        encode_change((&new.0, &new.1), (&[], &[]), &mut bytes);
        apply_change(&bytes, &mut bonds, &mut reads, (&mut spare.0, &mut spare.1));
        assert!(bonds.is_empty() && reads.is_empty());
    }
}
