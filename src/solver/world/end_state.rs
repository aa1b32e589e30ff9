//! What the measures at the end of a run read of a world (issue 38): every sphere's position
//! now and every bond's status and plastic compaction, beside what never changes (the initial
//! positions, radii, masses and bond pairs every rank holds).
//!
//! In one process, or a world made whole, they are read from the arrays
//! ([`World::end_state`]). On a distributed world every rank sends rank 0 what it owns of them
//! — a sphere's position (3 values, into rank 0's sphere array, where the other ranks'
//! spheres are out of date and read by no step), a bond's δ_p/d0 (1), a broken bond's index
//! and mode (2) — in rank order, which is the single process's order (a rank owns a range of
//! the spheres and so of the sorted bond list): [`World::gather_end_state_on_root`]. Every
//! value is the one its owner computed with the single process's operands, so the measures
//! give the single process's bits, while rank 0 holds 9 B a bond more than it steps with
//! instead of the whole world (about 950 B a sphere).

use super::World;
use crate::model::BondStatus;
use glam::DVec3;

/// The changing part of a world's bonds that the end-of-run measures read, owned (see the
/// module; the spheres' positions now are the world's own array's).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EndState {
    /// Every bond's status, in the bond list's order.
    pub status: Vec<BondStatus>,
    /// Every bond's plastic compaction over its initial length, δ_p/d0 (Fig. 10, Eqs. 52–53)
    /// [-].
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
    /// δ_p/d0 of every bond [-].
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
        EndState {
            status: b.state.iter().map(|s| s.status).collect(),
            compaction: (0..b.len())
                .map(|k| compaction_ratio(b.state[k].plastic_compaction, b.geom(k).d0))
                .collect(),
        }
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
            compaction: &end.compaction,
        }
    }
}

/// A bond's δ_p/d0, as its owner computes it for the end state.
pub(super) fn compaction_ratio(plastic_compaction: f64, d0: f64) -> f64 {
    plastic_compaction / d0
}
