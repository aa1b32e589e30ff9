//! The pages of the spheres' state that a rank neither owns nor reads, handed back (issue 38).
//!
//! A rank steps its own spheres and reads the state (x, u̇, ω) of its ghosts alone — the other
//! ranks' spheres across its bonds and contact candidates, which the exchange writes every step
//! — yet its arrays are indexed by the whole packing's sphere numbers, as every bond, contact,
//! rig and gauge is. The entries of the other spheres are never read while it steps, so a rank
//! but rank 0 hands their whole pages back to the system (`madvise(MADV_DONTNEED)`: the pages
//! are dropped, and read again they are zeros — an entry across a page's edge in part — which
//! no step reads): 72 B a sphere of the
//! others' (54 MB at 10⁶ spheres on 4 ranks), with no renumbering. The velocities start so
//! (zeros, handed back whole as the world is made: glibc may have zeroed them by hand, though
//! they are allocated zeroed); the positions, which
//! the world's making reads whole, are handed back once it is distributed; all three after a
//! synchronisation to every rank (which writes every sphere's) at the next step, and after a
//! contact refresh (whose halo writes the spheres near the rank's). Rank 0 hands back the
//! same: no measure reads another rank's sphere there (the band's sums over the spheres are
//! folded rank to rank, a direct tension's broken bonds' ends are gathered with the end
//! state: `end_state`), and its checkpoint manifest writes zeros for the other ranks' spheres,
//! whose pieces put theirs back on reading (until issue 38's last step rank 0 kept every
//! position for the end state, 18 MB at 10⁶ spheres on 4 ranks).

use super::World;
use glam::DVec3;
use std::ops::Range;

impl World {
    /// [`World::release_unread_spheres`] where a synchronisation (or the world's making) has
    /// written every sphere's state since it last ran: at a distributed rank's first step after
    /// one (nothing otherwise, and nothing in one process).
    pub(super) fn release_unread_spheres_once(&mut self) {
        if self
            .partition
            .as_deref()
            .is_some_and(|p| !p.unread_released)
        {
            self.release_unread_spheres();
        }
    }

    /// Hand back the pages of x, u̇ and ω that hold no sphere of this rank's nor a ghost: a
    /// rank of a distributed run, as it steps (nothing in one process).
    pub(super) fn release_unread_spheres(&mut self) {
        let Some(part) = self.partition.as_deref_mut() else {
            return;
        };
        part.unread_released = true;
        if part.ranks() == 1 {
            return;
        }
        let own = part.owned();
        // The ghosts by owner in rank order, each list ascending: ascending over all, the own
        // range between the lower ranks' and the higher ranks'.
        let ghosts = part.ghost_lists();
        let kept = || {
            let one = |&g: &u32| g as usize..g as usize + 1;
            let below = ghosts
                .iter()
                .flatten()
                .take_while(|&&g| (g as usize) < own.start);
            let above = ghosts
                .iter()
                .flatten()
                .skip_while(|&&g| (g as usize) < own.end);
            below
                .map(one)
                .chain(std::iter::once(own.clone()))
                .chain(above.map(one))
        };
        let p = &mut self.particles;
        release_between(&mut p.pos, kept());
        release_between(&mut p.vel, kept());
        release_between(&mut p.omega, kept());
    }
}

/// Hand back the whole pages of `v` that hold none of the entries in the ranges `kept`
/// (ascending).
pub(super) fn release_between(v: &mut [DVec3], kept: impl IntoIterator<Item = Range<usize>>) {
    let bytes = |i: usize| i * std::mem::size_of::<DVec3>();
    let mut from = 0;
    for k in kept.into_iter().chain(std::iter::once(v.len()..v.len())) {
        if k.start > from {
            release_bytes(v, bytes(from), bytes(k.start));
        }
        from = k.end;
    }
}

/// Drop the whole pages inside bytes `lo..hi` of `v`'s buffer.
fn release_bytes(v: &mut [DVec3], lo: usize, hi: usize) {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: sysconf reads a constant of the system.
        let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as usize;
        let base = v.as_mut_ptr() as usize;
        let start = (base + lo).next_multiple_of(page);
        let end = (base + hi) / page * page;
        if end > start {
            // SAFETY: the pages lie inside `v`'s buffer, which `v` borrows mutably; dropped, they
            // read as zeros, valid DVec3s (an anonymous private mapping refills them so), and
            // the allocator keeps nothing inside a block it has handed out.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_DONTNEED);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (v, lo, hi);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_whole_pages_between_kept_entries_are_handed_back() {
        // 100,000 vectors (2.4 MB, its own pages): the kept entries and whatever shares a page
        // with them stay; a page between two of them far apart reads zeros.
        let n = 100_000;
        let mut v: Vec<DVec3> = (0..n).map(|i| DVec3::splat(1.0 + i as f64)).collect();
        let kept = [0, 1, 170, 171, 50_000, 50_001, 99_999];
        release_between(&mut v, kept.iter().map(|&k| k..k + 1));
        for &k in &kept {
            assert_eq!(v[k], DVec3::splat(1.0 + k as f64), "kept entry {k}");
        }
        if cfg!(target_os = "linux") {
            for far in [1_000, 20_000, 49_000, 51_000, 90_000] {
                assert_eq!(v[far], DVec3::ZERO, "entry {far} between kept ones");
            }
        }
        // Every value is as it was or zero (an entry across a page's edge may be in part).
        for (i, x) in v.iter().enumerate() {
            for c in x.to_array() {
                assert!(c == 0.0 || c == 1.0 + i as f64, "entry {i}");
            }
        }
    }
}
