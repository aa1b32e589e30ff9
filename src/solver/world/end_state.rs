//! What the measures at the end of a run read of a world (issue 38): every sphere's position
//! now, every bond's status and the plastic compaction of those that compacted, beside what
//! never changes (the initial positions, radii, masses and bond pairs rank 0 holds).
//!
//! In one process, or a world made whole, they are read from the arrays
//! ([`World::end_state`]). On a distributed world every rank sends rank 0 what it owns of them
//! — a compacted bond's index and δ_p/d0 (2 values), a broken bond's index and mode (2), and
//! where the rig's summary reads them ([`crate::lab::Rig::summary_reads_broken_ends`]: the
//! direct tension's crack) the broken bond's spheres' positions now (6, both current on the
//! bond's owner, which holds its partner as a ghost) — in rank order, which is the single
//! process's order (a rank owns a range of the spheres and so of the sorted bond list):
//! [`World::gather_end_state_on_root`]. The spheres' positions are not gathered: the one
//! measure that reads every sphere's, the band's sums by tenth, is an ordered fold of the
//! spheres' terms carried rank to rank ([`World::ordered_fold_spheres`]), so rank 0 holds no
//! other rank's position (18 MB at 10⁶ spheres on 4 ranks) at any time. Every value is the
//! one its owner computed with the single process's operands, so the measures give the
//! single process's bits, while rank 0 holds 1 B a bond more than it steps with (and 12 B a
//! bond that compacted) instead of the whole world (about 950 B a sphere).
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
    /// The broken bonds, ascending, and how each broke (Fig. 7); every other bond is intact.
    /// A list of the broken (5 B each) where every bond's status took 1 B a bond: 5 MB at 10⁶
    /// spheres on rank 0 at the end of a run, where a test ends with a tenth of them broken
    /// or fewer.
    pub broken: Vec<u32>,
    pub broken_modes: Vec<BondStatus>,
    /// The bonds whose plastic compaction is not zero, ascending, and their plastic compaction
    /// over their initial length, δ_p/d0 (Fig. 10, Eqs. 52–53) [-] (see the module).
    pub compacted: Vec<u32>,
    pub compaction: Vec<f64>,
    /// Whether the spheres' positions now are the world's own array's: one process, a world
    /// made whole, a world of one rank; not in one gathered from the ranks (see the module).
    pub positions_in_world: bool,
    /// Where the positions are not in the world and the rig's summary reads them: the two
    /// spheres' positions now of each broken bond, in the bond list's order [m].
    pub broken_ends: Vec<[DVec3; 2]>,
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
    pub pairs: super::BondPairs<'a>,
    /// The spheres' positions now [m], where this rank holds them (see [`EndState`]).
    pub pos: Option<&'a [DVec3]>,
    /// The broken bonds (ascending) and their modes ([`EndState::broken`]).
    pub broken: &'a [u32],
    pub broken_modes: &'a [BondStatus],
    /// The bonds that compacted (ascending) and their δ_p/d0 [-]; the others' is zero.
    pub compacted: &'a [u32],
    pub compaction: &'a [f64],
    /// The broken bonds' spheres' positions now, where `pos` is not held and they were
    /// gathered ([`EndState::broken_ends`]).
    pub broken_ends: &'a [[DVec3; 2]],
}

impl EndView<'_> {
    /// (broken in tension, broken in shear).
    pub fn broken_counts(&self) -> (usize, usize) {
        let count = |s| self.broken_modes.iter().filter(|&&x| x == s).count();
        (
            count(BondStatus::BrokenTension),
            count(BondStatus::BrokenShear),
        )
    }

    /// The broken bonds' pairs, in the bond list's order.
    pub fn broken_pairs(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        self.broken.iter().map(|&k| self.pairs.get(k as usize))
    }

    /// Every bond's pair and whether it is broken, in the bond list's order.
    pub fn pairs_broken(&self) -> impl Iterator<Item = ([u32; 2], bool)> + '_ {
        let mut next = self.broken.iter().peekable();
        self.pairs.iter().enumerate().map(move |(k, pair)| {
            let broken = next.next_if(|&&b| b as usize == k).is_some();
            (pair, broken)
        })
    }

    /// The intact bonds' pairs, in the bond list's order.
    pub fn intact_pairs(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        self.pairs_broken()
            .filter(|&(_, broken)| !broken)
            .map(|(pair, _)| pair)
    }

    /// `fold` over every sphere in order, from these arrays (the positions must be held: a
    /// distributed world's fold is [`World::ordered_fold_spheres`]).
    pub fn fold_spheres(&self, fold: &mut impl super::SphereFold) {
        let pos = self
            .pos
            .expect("the spheres of an end state gathered without their positions were folded");
        for ((&r, &x0), &x) in self.radius.iter().zip(self.initial_pos).zip(pos) {
            fold.add(r, x0, x);
        }
    }

    /// The two spheres' positions now of each broken bond, in the bond list's order: from the
    /// positions, or as gathered for a rig whose summary reads them (a programming error
    /// otherwise: it panics).
    pub fn broken_ends(&self) -> Vec<[DVec3; 2]> {
        match self.pos {
            Some(pos) => self
                .broken_pairs()
                .map(|[i, j]| [pos[i as usize], pos[j as usize]])
                .collect(),
            None => {
                assert_eq!(
                    self.broken_ends.len(),
                    self.broken.len(),
                    "the broken bonds' ends were read of an end state gathered without them \
                     (Rig::summary_reads_broken_ends)"
                );
                self.broken_ends.to_vec()
            }
        }
    }
}

impl World {
    /// The end state of a whole world: one process's, or a distributed world's after
    /// [`World::synchronise`] (a stale one panics, as reading its spheres does).
    pub fn end_state(&self) -> EndState {
        let b = self.bonds();
        let mut end = EndState {
            positions_in_world: true,
            ..EndState::default()
        };
        for k in 0..b.len() {
            let s = &b.state[k];
            end.add_compaction(k, s.plastic_compaction, b.geom(k).d0);
            if s.status.is_broken() {
                end.broken.push(k as u32);
                end.broken_modes.push(s.status);
            }
        }
        end
    }

    /// `world`'s fixed parts (and its positions, where `end` says they are current here) beside
    /// `end`: its [`World::end_state`], which reads a whole world, or the one gathered to rank 0.
    pub fn end_view<'a>(&'a self, end: &'a EndState) -> EndView<'a> {
        EndView {
            initial_pos: self.initial_positions(),
            radius: self.radii(),
            mass: self.masses(),
            pairs: self.bond_pairs(),
            pos: end.positions_in_world.then_some(&self.particles.pos[..]),
            broken: &end.broken,
            broken_modes: &end.broken_modes,
            compacted: &end.compacted,
            compaction: &end.compaction,
            broken_ends: &end.broken_ends,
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
