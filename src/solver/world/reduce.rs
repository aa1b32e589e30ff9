//! What a sample reads of the world, by ordered reductions (issue 38): a rig's gauges, the
//! broken bonds and the contacts in touch, without bringing the whole world to every rank.
//!
//! In one process each is the plain loop over the arrays. In a distributed world each rank
//! reads only what it owns (its spheres, its range of the bonds and of the contacts, all
//! current after a step): counts are summed across the ranks (integers, exact in any order);
//! a sum of floats is gathered as its terms, in the order one process adds them (the spheres'
//! ranges follow the ranks), and added in that order on every rank, so the bits are the single
//! process's. A gauge's terms are a few hundred values (the skin's N^(2/3)), against the nine
//! values a sphere and fifteen a bond that [`World::synchronise`] sends for the whole world.

use super::World;
use crate::model::BondStatus;
use glam::DVec3;

/// A running sum (or extremum) over the spheres in the packing's order, which can travel as
/// values: what [`World::ordered_fold_spheres`] carries from rank to rank.
pub trait SphereFold {
    /// Add sphere `i` (called for i = 0, 1, … in order): its radius, initial and present
    /// positions [m].
    fn add(&mut self, radius: f64, x0: DVec3, x: DVec3);
    /// The fold so far as values, onto `out`.
    fn write(&self, out: &mut Vec<f64>);
    /// The fold so far from the values [`SphereFold::write`] gave (the same count).
    fn read(&mut self, values: &[f64]);
}

impl World {
    /// How many spheres the world has (readable on a distributed world at any time).
    pub fn sphere_count(&self) -> usize {
        self.particles.len()
    }

    /// The spheres this rank owns (all of them in one process): a range of the packing's order.
    pub fn owned_spheres(&self) -> std::ops::Range<usize> {
        self.partition
            .as_deref()
            .map_or(0..self.particles.len(), |p| p.owned())
    }

    /// The bonds this rank owns, those whose first sphere is its own (all in one process).
    pub fn owned_bonds(&self) -> std::ops::Range<usize> {
        self.own_bonds()
    }

    /// `Σ_k term(k, x_{sphere(k)})` over `k` in `0..count`, added in the order of `k` as one
    /// process adds them; `sphere(k)` must ascend with `k` (a gauge's spheres, in the
    /// packing's order). Every rank of a distributed world gets the same bits, each having
    /// computed the terms of its own spheres.
    pub fn ordered_sum(
        &self,
        count: usize,
        sphere: impl Fn(usize) -> usize,
        term: impl Fn(usize, DVec3) -> f64,
    ) -> f64 {
        let pos = &self.particles.pos;
        let Some(part) = self.partition.as_deref() else {
            return (0..count).map(|k| term(k, pos[sphere(k)])).sum();
        };
        let own = part.owned();
        debug_assert!((1..count).all(|k| sphere(k - 1) < sphere(k)), "ascending");
        // The terms of this rank's spheres: a contiguous run of k, as the spheres ascend.
        let first = first_at_or_above(count, &sphere, own.start);
        let end = first_at_or_above(count, &sphere, own.end);
        let mine: Vec<f64> = (first..end).map(|k| term(k, pos[sphere(k)])).collect();
        let mut counts = vec![0; part.ranks()];
        part.exchange().all_gather_count(mine.len(), &mut counts);
        let mut all = vec![0.0; counts.iter().sum()];
        part.exchange().all_gather_values(&mine, &counts, &mut all);
        all.into_iter().sum()
    }

    /// `fold` over every sphere in the packing's order, as one process folds them, on every
    /// rank (a collective on a distributed world). Each rank adds its own spheres (their
    /// initial and present positions, current after a step: it reads no other sphere's) once
    /// it has the lower ranks' fold, which each rank in turn hands on to all (one all-gather of
    /// the fold's few values a rank: R collectives, for a run's end), so the operands and their
    /// order are the single process's and every rank ends with its bits — the band's sums by
    /// tenth of a specimen no rank holds whole (issue 38).
    pub fn ordered_fold_spheres(&self, fold: &mut impl SphereFold) {
        let p = &self.particles;
        let n = p.len();
        let Some(part) = self.partition.as_deref() else {
            for i in 0..n {
                fold.add(p.radius[i], p.initial_pos[i], p.pos[i]);
            }
            return;
        };
        let own = part.owned();
        let first = super::fixed_spheres::fixed_first(p.initial_pos.len(), n, own.start);
        // The fold's size, the same on every rank.
        let mut mine = Vec::new();
        fold.write(&mut mine);
        let mut all = vec![0.0; mine.len()];
        let mut counts = vec![0; part.ranks()];
        for r in 0..part.ranks() {
            mine.clear();
            if r == part.rank() {
                for i in own.clone() {
                    fold.add(p.radius[i], p.initial_pos[i - first], p.pos[i]);
                }
                fold.write(&mut mine);
            }
            counts.fill(0);
            counts[r] = all.len();
            part.exchange().all_gather_values(&mine, &counts, &mut all);
            fold.read(&all);
        }
    }

    /// The bonds broken in tension and in shear (Fig. 7), counted by their owners.
    pub fn broken_counts(&self) -> (usize, usize) {
        if !self.is_distributed() {
            return self.bonds.broken_counts();
        }
        let (mut t, mut s) = (0, 0);
        for st in &self.bonds.state[self.own_bonds_stored()] {
            match st.status {
                BondStatus::BrokenTension => t += 1,
                BondStatus::BrokenShear => s += 1,
                BondStatus::Intact => {}
            }
        }
        (self.sum_over_ranks(t), self.sum_over_ranks(s))
    }

    /// Contacts in touch (a non-zero force) between spheres never bonded, counted by their
    /// owners.
    pub fn contacts_in_touch(&self) -> usize {
        let Some(part) = self.partition.as_deref() else {
            return self.contacts.in_touch();
        };
        let (own, _) = part.contacts();
        let mine = self.contacts.force[own]
            .iter()
            .filter(|f| **f != DVec3::ZERO)
            .count();
        self.sum_over_ranks(mine)
    }

    /// The spheres rank `r` owns (in one process, rank 0 all of them).
    pub fn spheres_of_rank(&self, r: usize) -> std::ops::Range<usize> {
        self.partition
            .as_deref()
            .map_or(0..self.particles.len(), |p| p.owned_by(r))
    }

    /// The largest of every rank's `mine` (in one process, `mine`): also what tells every rank
    /// that one of them failed, or what rank 0 holds (the others giving 0).
    pub fn max_over_ranks(&self, mine: u64) -> u64 {
        self.partition
            .as_deref()
            .map_or(mine, |p| p.exchange().max(mine))
    }

    /// The sum of every rank's `mine` (in one process, `mine`).
    fn sum_over_ranks(&self, mine: usize) -> usize {
        let Some(part) = self.partition.as_deref() else {
            return mine;
        };
        let mut counts = vec![0; part.ranks()];
        part.exchange().all_gather_count(mine, &mut counts);
        counts.iter().sum()
    }
}

/// The first `k` in `0..count` whose `sphere(k)` is `bound` or more (`sphere` ascending).
fn first_at_or_above(count: usize, sphere: &impl Fn(usize) -> usize, bound: usize) -> usize {
    let (mut lo, mut hi) = (0, count);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if sphere(mid) < bound {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}
