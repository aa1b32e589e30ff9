//! What the measures at the end of a run read of a world (issue 38): every sphere's position
//! now, every bond's status and the plastic compaction of those that compacted, beside what
//! never changes (the initial positions, radii, masses and bond pairs rank 0 holds).
//!
//! In one process, or a world made whole, they are read from the arrays
//! ([`World::end_state`]). On a distributed world every rank sends rank 0 what it owns of them
//! — a sphere's position (3 values, into rank 0's sphere array, where the other ranks'
//! spheres are out of date and read by no step), a compacted bond's index and δ_p/d0 (2), a
//! broken bond's index and mode (2) — in rank order, which is the single process's order (a
//! rank owns a range of the spheres and so of the sorted bond list): [`World::gather_end_state_on_root`].
//! Every value is the one its owner computed with the single process's operands, so the
//! measures give the single process's bits, while rank 0 holds 1 B a bond more than it steps
//! with (and 12 B a bond that compacted) instead of the whole world (about 950 B a
//! sphere).
//!
//! The compaction is kept for the bonds whose δ_p is not zero alone: the one measure that reads
//! it sums it by tenth of the height ([`crate::lab::band_profile`]) in the bond list's order,
//! and a zero term adds nothing to such a sum (one from +0 is never −0, and x + (±0) = x for
//! any x but −0), so skipping them gives the dense sum's bits; a run's end carried 8 B a bond of
//! it before (40 MB at 10⁶ spheres), of which a cement UCS at its end has yielded 36 %.

use super::World;
use crate::model::BondStatus;
use glam::DVec3;

/// The changing part of a world's bonds that the end-of-run measures read, owned (see the
/// module; the spheres' positions now are the world's own array's).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EndState {
    /// Every bond's status, in the bond list's order.
    pub status: Vec<BondStatus>,
    /// The bonds whose plastic compaction is not zero, ascending, and their plastic compaction
    /// over their initial length, δ_p/d0 (Fig. 10, Eqs. 52–53) [-] (see the module).
    pub compacted: Vec<u32>,
    pub compaction: Vec<f64>,
}

/// An [`EndState`] beside the world's fixed parts: the specimen as the summary's measures
/// read it (localisation, band, fragments, a rig's crack).
#[derive(Clone, Copy, Debug)]
pub struct EndView<'a> {
    /// The spheres' positions as made [m].
    pub initial_pos: &'a [DVec3],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    /// Every bond's pair, in the bond list's order.
    pub pairs: &'a [[u32; 2]],
    /// The spheres' positions now [m].
    pub pos: &'a [DVec3],
    pub status: &'a [BondStatus],
    /// The bonds that compacted (ascending) and their δ_p/d0 [-]; the others' is zero.
    pub compacted: &'a [u32],
    pub compaction: &'a [f64],
}

impl EndView<'_> {
    /// (broken in tension, broken in shear).
    pub fn broken_counts(&self) -> (usize, usize) {
        let count = |s| self.status.iter().filter(|&&x| x == s).count();
        (
            count(BondStatus::BrokenTension),
            count(BondStatus::BrokenShear),
        )
    }

    /// The broken bonds' pairs, in the bond list's order.
    pub fn broken_pairs(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        self.pairs
            .iter()
            .zip(self.status)
            .filter(|(_, s)| s.is_broken())
            .map(|(&pair, _)| pair)
    }
}

impl World {
    /// The end state of a whole world: one process's, or a distributed world's after
    /// [`World::synchronise`] (a stale one panics, as reading its spheres does).
    pub fn end_state(&self) -> EndState {
        let b = self.bonds();
        let mut end = EndState {
            status: b.state.iter().map(|s| s.status).collect(),
            ..EndState::default()
        };
        for k in 0..b.len() {
            end.add_compaction(k, b.state[k].plastic_compaction, b.geom(k).d0);
        }
        end
    }

    /// `world`'s fixed parts and positions beside `end` (its [`World::end_state`], which reads a
    /// whole world, or the one gathered to rank 0, which brought every sphere's position into
    /// its array).
    pub fn end_view<'a>(&'a self, end: &'a EndState) -> EndView<'a> {
        EndView {
            initial_pos: self.initial_positions(),
            radius: self.radii(),
            mass: self.masses(),
            pairs: self.bond_pairs(),
            pos: &self.particles.pos,
            status: &end.status,
            compacted: &end.compacted,
            compaction: &end.compaction,
        }
    }
}

impl EndState {
    /// Bond `k`'s δ_p/d0 (a bond after every one added before), kept if it is not zero.
    pub(super) fn add_compaction(&mut self, k: usize, plastic_compaction: f64, d0: f64) {
        if let Some(c) = compaction_ratio(plastic_compaction, d0) {
            self.compacted.push(k as u32);
            self.compaction.push(c);
        }
    }
}

/// A bond's δ_p/d0, as its owner computes it for the end state; `None` where it is zero (±0).
pub(super) fn compaction_ratio(plastic_compaction: f64, d0: f64) -> Option<f64> {
    let c = plastic_compaction / d0;
    (c != 0.0).then_some(c)
}
