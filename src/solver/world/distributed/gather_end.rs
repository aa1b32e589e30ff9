//! The end state of a distributed world gathered to rank 0 alone (issue 38;
//! [`crate::solver::world::EndState`]): the summary of a run that writes no picture or frame
//! reads it instead of a world made whole on rank 0.

use super::super::end_state::{EndState, compaction_ratio};
use crate::model::BondStatus;
use crate::solver::World;
use glam::DVec3;

impl World {
    /// The end state on rank 0 of a distributed world, gathered from every rank's own spheres
    /// and bonds ([`super::super::end_state`]): their positions into rank 0's sphere array
    /// (block by block, so call it at the end of a run), their δ_p/d0 and their broken bonds
    /// (index, mode), in rank order; `None` on the other ranks. A collective: every rank calls
    /// it at the same step. In one process (and on a world of one rank, a study's group of
    /// one, which may be stale between steps too) [`World::end_state`].
    pub fn gather_end_state_on_root(&mut self) -> Option<EndState> {
        let own_bonds = self.own_bonds_stored();
        // The whole list's index of the first own bond (a rank's own bonds are a range of it).
        let first_own = self.bond_storage().map_or(0, |s| s.own.start);
        let Some(part) = self.partition.as_deref_mut() else {
            return Some(self.end_state());
        };
        let root = part.rank == 0;
        // The positions where rank 0 holds the other ranks' spheres out of date (no step
        // reads them there; the run ends), a block of spheres a gather: no second array.
        let n = self.particles.len();
        let (mut mine, mut all) = (Vec::new(), Vec::new());
        for lo in (0..n).step_by(part.sync_block) {
            let block = lo..(lo + part.sync_block).min(n);
            mine.clear();
            for i in super::within(&part.owned(), &block) {
                let x = self.particles.pos[i];
                mine.extend([x.x, x.y, x.z]);
            }
            part.gather_into_root(&mine, &mut all);
            if root {
                for (i, v) in block.zip(all.chunks_exact(3)) {
                    self.particles.pos[i] = DVec3::new(v[0], v[1], v[2]);
                }
            }
        }

        let b = &self.bonds;
        mine.clear();
        mine.extend(
            own_bonds
                .clone()
                .map(|k| compaction_ratio(b.state[k].plastic_compaction, b.geom(k).d0)),
        );
        let mut compaction = Vec::new();
        part.gather_into_root(&mine, &mut compaction);

        mine.clear();
        for k in own_bonds.clone() {
            let s = b.state[k].status;
            if s.is_broken() {
                mine.extend([(first_own + k - own_bonds.start) as f64, f64::from(s as u8)]);
            }
        }
        part.gather_into_root(&mine, &mut all);
        if !root {
            return None;
        }
        let mut status = vec![BondStatus::Intact; compaction.len()];
        for v in all.chunks_exact(2) {
            status[v[0] as usize] = if v[1] == f64::from(BondStatus::BrokenShear as u8) {
                BondStatus::BrokenShear
            } else {
                BondStatus::BrokenTension
            };
        }
        Some(EndState { status, compaction })
    }
}
