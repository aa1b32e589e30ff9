//! The end state of a distributed world gathered to rank 0 alone (issue 38;
//! [`crate::solver::world::EndState`]): the summary of a run that writes no picture or frame
//! reads it instead of a world made whole on rank 0.

use super::super::end_state::{EndState, compaction_ratio};
use crate::model::BondStatus;
use crate::solver::World;
use glam::DVec3;

impl World {
    /// The end state on rank 0 of a distributed world, gathered from every rank's own spheres
    /// and bonds ([`super::super::end_state`]) a block of spheres at a time (so no rank holds a
    /// second array of them; call it at the end of a run): their positions into rank 0's
    /// sphere array, the compacted bonds' (index, δ_p/d0) of the bonds whose first sphere lies
    /// in the block, then the broken bonds' (index, mode), in rank order; `None` on the other
    /// ranks. A collective: every rank calls it at the same step. In one process (and on a
    /// world of one rank, a study's group of one, which may be stale between steps too)
    /// [`World::end_state`].
    pub fn gather_end_state_on_root(&mut self) -> Option<EndState> {
        let own_bonds = self.own_bonds_stored();
        // The whole list's index of the first own bond (a rank's own bonds are a range of it).
        let first_own = self.bond_storage().map_or(0, |s| s.own.start);
        // Every bond's status on rank 0, which holds every pair.
        let bond_count = self.holds_topology().then(|| self.bond_pairs().len());
        let Some(part) = self.partition.as_deref_mut() else {
            return Some(self.end_state());
        };
        let root = part.rank == 0;
        let whole = |k: usize| (first_own + k - own_bonds.start) as f64;
        let b = &self.bonds;
        let mut end = EndState::default();
        // The positions where rank 0 holds the other ranks' spheres out of date (no step
        // reads them there; the run ends).
        let n = self.particles.len();
        let (mut mine, mut all) = (Vec::new(), Vec::new());
        // The own bonds (sorted by first sphere) not yet sent.
        let mut next_bond = own_bonds.start;
        for lo in (0..n).step_by(part.sync_block) {
            let block = lo..(lo + part.sync_block).min(n);
            mine.clear();
            for i in super::within(&part.owned(), &block) {
                let x = self.particles.pos[i];
                mine.extend([x.x, x.y, x.z]);
            }
            part.gather_into_root(&mine, &mut all);
            if root {
                for (i, v) in block.clone().zip(all.chunks_exact(3)) {
                    self.particles.pos[i] = DVec3::new(v[0], v[1], v[2]);
                }
            }
            mine.clear();
            while next_bond < own_bonds.end && (b.pairs[next_bond][0] as usize) < block.end {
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

        mine.clear();
        for k in own_bonds.clone() {
            let s = b.state[k].status;
            if s.is_broken() {
                mine.extend([whole(k), f64::from(s as u8)]);
            }
        }
        part.gather_into_root(&mine, &mut all);
        if !root {
            return None;
        }
        end.status = vec![BondStatus::Intact; bond_count.unwrap_or(0)];
        for v in all.chunks_exact(2) {
            end.status[v[0] as usize] = if v[1] == f64::from(BondStatus::BrokenShear as u8) {
                BondStatus::BrokenShear
            } else {
                BondStatus::BrokenTension
            };
        }
        Some(end)
    }
}
