//! The end state of a distributed world gathered to rank 0 alone (issue 38;
//! [`crate::solver::world::EndState`]): the summary of a run that writes no picture or frame
//! reads it instead of a world made whole on rank 0.

use super::super::end_state::{EndState, compaction_ratio};
use crate::model::BondStatus;
use crate::solver::World;
use glam::DVec3;

impl World {
    /// The end state on rank 0 of a distributed world, gathered from every rank's own bonds
    /// ([`super::super::end_state`]) a block of spheres at a time (so no rank holds a second
    /// array of them; call it at the end of a run): the compacted bonds' (index, δ_p/d0) of
    /// the bonds whose first sphere lies in the block, then the broken bonds' (index, mode,
    /// and with `broken_ends` their spheres' positions now), in rank order; `None` on the other
    /// ranks. No sphere's position is gathered (the band's sums are an ordered fold,
    /// [`World::ordered_fold_spheres`]). A collective: every rank calls it at the same step. In
    /// one process (and on a world of one rank, a study's group of one, which may be stale
    /// between steps too) [`World::end_state`].
    pub fn gather_end_state_on_root(&mut self, broken_ends: bool) -> Option<EndState> {
        let own_bonds = self.own_bonds_stored();
        // The whole list's index of the first own bond (a rank's own bonds are a range of it).
        let first_own = self.bond_storage().map_or(0, |s| s.own.start);
        let Some(part) = self.partition.as_deref_mut() else {
            return Some(self.end_state());
        };
        let root = part.rank == 0;
        // A world of one rank holds its spheres' positions now.
        let positions_in_world = part.ranks() == 1;
        let broken_ends = broken_ends && !positions_in_world;
        let whole = |k: usize| (first_own + k - own_bonds.start) as f64;
        let b = &self.bonds;
        let mut end = EndState {
            positions_in_world,
            ..EndState::default()
        };
        let n = self.particles.len();
        let (mut mine, mut all) = (Vec::new(), Vec::new());
        // The own bonds (sorted by first sphere) not yet sent.
        let mut next_bond = own_bonds.start;
        for lo in (0..n).step_by(part.sync_block) {
            let block_end = (lo + part.sync_block).min(n);
            mine.clear();
            while next_bond < own_bonds.end && (b.pairs[next_bond][0] as usize) < block_end {
                let k = next_bond;
                let s = &b.state[k];
                if let Some(c) = compaction_ratio(s.plastic_compaction, b.geom(k).d0) {
                    mine.extend([whole(k), c]);
                }
                next_bond += 1;
            }
            part.gather_into_root(&mine, &mut all);
            if root {
                for v in all.chunks_exact(2) {
                    end.compacted.push(v[0] as u32);
                    end.compaction.push(v[1]);
                }
            }
        }

        // (index, mode) a broken bond, and its spheres' positions where asked.
        let per_bond = if broken_ends { 8 } else { 2 };
        let pos = &self.particles.pos;
        mine.clear();
        for k in own_bonds.clone() {
            let s = b.state[k].status;
            if s.is_broken() {
                mine.extend([whole(k), f64::from(s as u8)]);
                if broken_ends {
                    let [i, j] = b.pairs[k];
                    for x in [pos[i as usize], pos[j as usize]] {
                        mine.extend(x.to_array());
                    }
                }
            }
        }
        part.gather_into_root(&mine, &mut all);
        if !root {
            return None;
        }
        for v in all.chunks_exact(per_bond) {
            end.broken.push(v[0] as u32);
            end.broken_modes
                .push(if v[1] == f64::from(BondStatus::BrokenShear as u8) {
                    BondStatus::BrokenShear
                } else {
                    BondStatus::BrokenTension
                });
            if broken_ends {
                let x = |o: usize| DVec3::new(v[o], v[o + 1], v[o + 2]);
                end.broken_ends.push([x(2), x(5)]);
            }
        }
        Some(end)
    }
}
