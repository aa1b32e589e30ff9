//! What a measurement between steps may read of single bonds without the whole world: the
//! bonds that broke in the last step (every rank receives them) and the force, contact point
//! and state of chosen bonds (rank 0 alone receives them). Each rank reports the bonds of its
//! range, in order; no exchange when nothing broke and nothing is asked for. Acoustic emission
//! reads these every step.

use super::World;
use crate::model::BondStatus;
use glam::DVec3;

/// One bond after a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondProbe {
    pub bond: u32,
    /// The bond's force on its pair's first sphere [N].
    pub force: DVec3,
    /// The contact point: on the centre line, splitting it in the ratio of the radii (Fig. 5)
    /// [m].
    pub contact: DVec3,
    /// Unit normal from the first sphere to the second.
    pub normal: DVec3,
    pub status: BondStatus,
    /// The bond's normal stiffness K_n (Eq. 30) [N/m]: a rank reads the constants of the
    /// bonds it stores only, so the probe carries it.
    pub normal_stiffness: f64,
}

/// f64s a probe travels as between ranks: its bond, force, contact point, normal, status and
/// stiffness.
const PROBE_VALUES: usize = 12;

/// A bond a measurement watches, after a step: what an acoustic-emission event reads of the
/// bonds around its source each step (Hazzard & Young 2002's moment tensor from the forces'
/// changes, YADE's energy from the strain energies' change).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WatchedBond {
    /// The bond's force on its pair's first sphere [N].
    pub force: DVec3,
    /// The contact point: on the centre line, splitting it in the ratio of the radii (Fig. 5)
    /// [m].
    pub contact: DVec3,
    /// The strain energy it holds ([`crate::model::strain_energy`] with K_n, Eq. 30, and
    /// K_s = K_n times the law's shear ratio) [J].
    pub strain_energy: f64,
}

/// What a measurement reads of a watched bond ([`World::probe_step`]'s `reads`, a bond's
/// bits): [`READS_FORCE`], [`READS_ENERGY`] or both.
pub type Reads = u8;
/// Its force and contact point (an acoustic-emission event's boundary bond: the moment tensor).
pub const READS_FORCE: Reads = 1;
/// Its strain energy (an event's region bond: the energy).
pub const READS_ENERGY: Reads = 2;

impl WatchedBond {
    /// What `reads` asks of it onto `out`, for rank 0 (its bond is known there: the bonds asked
    /// for, in order): force and contact point (6 values), strain energy (1) — 7 at most of a
    /// probe's 12.
    fn push(&self, reads: Reads, out: &mut Vec<f64>) {
        if reads & READS_FORCE != 0 {
            out.extend_from_slice(&self.force.to_array());
            out.extend_from_slice(&self.contact.to_array());
        }
        if reads & READS_ENERGY != 0 {
            out.push(self.strain_energy);
        }
    }

    /// The bond [`WatchedBond::push`] wrote for `reads` from `v` at `at` (NaN what it left out);
    /// returns where it ends.
    fn read(reads: Reads, v: &[f64], mut at: usize) -> (WatchedBond, usize) {
        let mut w = WatchedBond {
            force: DVec3::NAN,
            contact: DVec3::NAN,
            strain_energy: f64::NAN,
        };
        if reads & READS_FORCE != 0 {
            w.force = DVec3::new(v[at], v[at + 1], v[at + 2]);
            w.contact = DVec3::new(v[at + 3], v[at + 4], v[at + 5]);
            at += 6;
        }
        if reads & READS_ENERGY != 0 {
            w.strain_energy = v[at];
            at += 1;
        }
        (w, at)
    }
}

impl BondProbe {
    fn push(&self, out: &mut Vec<f64>) {
        out.push(f64::from(self.bond));
        out.extend_from_slice(&self.force.to_array());
        out.extend_from_slice(&self.contact.to_array());
        out.extend_from_slice(&self.normal.to_array());
        out.push(f64::from(self.status as u8));
        out.push(self.normal_stiffness);
    }

    fn read(v: &[f64]) -> BondProbe {
        let vec3 = |w: &[f64]| DVec3::new(w[0], w[1], w[2]);
        BondProbe {
            bond: v[0] as u32,
            force: vec3(&v[1..4]),
            contact: vec3(&v[4..7]),
            normal: vec3(&v[7..10]),
            status: match v[10] as u8 {
                1 => BondStatus::BrokenTension,
                2 => BondStatus::BrokenShear,
                _ => BondStatus::Intact,
            },
            normal_stiffness: v[11],
        }
    }
}

/// Reusable buffers of the probes' exchange (scratch).
#[derive(Clone, Debug, Default)]
pub(crate) struct ProbeScratch {
    mine: Vec<f64>,
    all: Vec<f64>,
    breaks: Vec<u32>,
    /// The watched list rank 0 told the others last ([`World::broadcast_watched`]).
    pub(super) told: super::tell::Told,
}

impl World {
    /// After a step: the bonds that broke in it into `breaks` and the bonds `asked` (sorted,
    /// each once) into `watched`, both in bond order (`watched[k]` is `asked[k]`'s). `breaks`
    /// are the same on every rank; `watched` reach only the rank that measures them
    /// ([`World::receives_probes`]: rank 0, or the only process) and are empty on the others.
    /// Every rank calls it with the same `asked` and `reads` (`reads[k]`: what the measurement
    /// reads of `asked[k]`; a distributed run sends only that, the rest NaN; one process gives
    /// every field).
    pub fn probe_step(
        &mut self,
        asked: &[u32],
        reads: &[Reads],
        breaks: &mut Vec<BondProbe>,
        watched: &mut Vec<WatchedBond>,
    ) {
        debug_assert!(asked.windows(2).all(|w| w[0] < w[1]), "sorted, each once");
        debug_assert_eq!(asked.len(), reads.len());
        breaks.clear();
        watched.clear();
        let broke = self.broke_anywhere();
        if !broke && asked.is_empty() {
            // Every rank knows this alike (the step's maxima carry the breaks): no exchange.
            self.bonds.breaks.clear();
            return;
        }
        let mut scratch = std::mem::take(&mut self.probe_scratch);
        let own = self.own_bonds();
        if !self.bonds.breaks.drain_sorted(&mut scratch.breaks) {
            // More broke than the log holds: the states say which.
            let step = u32::try_from(self.step_count).unwrap_or(u32::MAX);
            scratch.breaks.clear();
            scratch.breaks.extend(
                self.own_bonds_stored()
                    .filter(|&b| {
                        let s = &self.bonds.state[b];
                        s.status.is_broken() && s.broken_step == step
                    })
                    .map(|b| b as u32),
            );
        }
        // The log and the states speak of stored bonds: their places in the whole list (in
        // the same order, as the stored list keeps the whole's).
        for b in &mut scratch.breaks {
            *b = self.whole_bond(*b as usize);
        }
        scratch.mine.clear();
        let owned = |b: &&u32| own.contains(&(**b as usize));
        if !self.is_distributed() {
            // One process: the probes as they are, none through the f64 buffer.
            breaks.extend(scratch.breaks.iter().map(|&b| self.probe(b)));
            use rayon::prelude::*;
            asked
                .par_iter()
                .map(|&b| self.watched(b))
                .collect_into_vec(watched);
            self.probe_scratch = scratch;
            return;
        }
        // The breaks to every rank: each rank's measurement follows the events they start
        // (which bonds it watches depends on the breaks, the topology and time only).
        if broke {
            for &b in scratch.breaks.iter().filter(owned) {
                self.probe(b).push(&mut scratch.mine);
            }
            let mine = scratch.mine.len();
            self.gather_values(&scratch.mine, &mut scratch.all);
            self.count_probes(mine, scratch.all.len());
            breaks.extend(scratch.all.chunks_exact(PROBE_VALUES).map(BondProbe::read));
        }
        // The bonds asked for to rank 0 alone, which measures them, each as the values it
        // reads of it (issue 38: as whole probes to every rank they were most of a cracking
        // run's traffic, 9.7 GB over the 8,000-sphere UCS on 2 ranks; 4.8 GB as 7 values each).
        if !asked.is_empty() {
            scratch.mine.clear();
            for (&b, &r) in asked.iter().zip(reads) {
                if own.contains(&(b as usize)) {
                    self.watched(b).push(r, &mut scratch.mine);
                }
            }
            let mine = scratch.mine.len();
            self.gather_values_to_root(&scratch.mine, &mut scratch.all);
            self.count_probes(mine, scratch.all.len());
            if self.receives_probes() {
                // Every rank's in rank order, which is the bonds' order: `asked`'s.
                let mut at = 0;
                for &r in reads {
                    let (w, next) = WatchedBond::read(r, &scratch.all, at);
                    watched.push(w);
                    at = next;
                }
            }
        }
        self.probe_scratch = scratch;
    }

    /// Bond `b` now (one of this rank's, whose spheres it has).
    fn probe(&self, b: u32) -> BondProbe {
        let p = &self.particles;
        let k = self
            .stored_bond(b as usize)
            .expect("a rank probes the bonds it stores");
        let [i, j] = self.bonds.pairs[k];
        let (xi, xj) = (p.pos[i as usize], p.pos[j as usize]);
        let (ri, rj) = (p.radius[i as usize], p.radius[j as usize]);
        BondProbe {
            bond: b,
            force: self.bonds.force[k],
            contact: xi + (xj - xi) * (ri / (ri + rj)),
            normal: (xj - xi).normalize_or_zero(),
            status: self.bonds.state[k].status,
            normal_stiffness: self.bonds.geom(k).kn,
        }
    }

    /// Bond `b` as a measurement watches it (one of this rank's).
    fn watched(&self, b: u32) -> WatchedBond {
        let p = self.probe(b);
        let kn = p.normal_stiffness;
        WatchedBond {
            force: p.force,
            contact: p.contact,
            strain_energy: crate::model::strain_energy(
                p.force,
                p.normal,
                kn,
                kn * self.law.shear_ratio(),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_watched_bond_travels_as_what_is_read_of_it() {
        let w = WatchedBond {
            force: DVec3::new(1.0, -2.0, 3.0),
            contact: DVec3::new(0.5, 0.25, -0.125),
            strain_energy: 7.5e-9,
        };
        let mut out = Vec::new();
        for reads in [READS_FORCE, READS_ENERGY, READS_FORCE | READS_ENERGY] {
            w.push(reads, &mut out);
        }
        assert_eq!(
            out.len(),
            6 + 1 + 7,
            "6 values for the force, 1 for the energy"
        );
        let (force, at) = WatchedBond::read(READS_FORCE, &out, 0);
        let (energy, at) = WatchedBond::read(READS_ENERGY, &out, at);
        let (both, at) = WatchedBond::read(READS_FORCE | READS_ENERGY, &out, at);
        assert_eq!(at, out.len());
        assert_eq!((force.force, force.contact), (w.force, w.contact));
        assert!(force.strain_energy.is_nan());
        assert_eq!(energy.strain_energy, w.strain_energy);
        assert!(energy.force.is_nan() && energy.contact.is_nan());
        assert_eq!(both, w);
    }
}
