//! What a measurement between steps may read of single bonds without the whole world: the
//! bonds that broke in the last step and the force, contact point and state of chosen bonds,
//! the same on every rank of a distributed run (each rank reports the bonds of its range, in
//! order, and every rank receives them all, in one exchange a step, none when nothing broke
//! and nothing is asked for). Acoustic emission reads these every step.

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

/// f64s a probe travels as between ranks: its bond, force, contact point, normal, status,
/// stiffness and whether it is a break (1) or a bond asked for (0).
const PROBE_VALUES: usize = 13;

impl BondProbe {
    fn push(&self, broke: bool, out: &mut Vec<f64>) {
        out.push(f64::from(self.bond));
        out.extend_from_slice(&self.force.to_array());
        out.extend_from_slice(&self.contact.to_array());
        out.extend_from_slice(&self.normal.to_array());
        out.push(f64::from(self.status as u8));
        out.push(self.normal_stiffness);
        out.push(f64::from(u8::from(broke)));
    }

    /// A probe and whether it is a break.
    fn read(v: &[f64]) -> (BondProbe, bool) {
        let vec3 = |w: &[f64]| DVec3::new(w[0], w[1], w[2]);
        let probe = BondProbe {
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
        };
        (probe, v[12] != 0.0)
    }
}

/// Reusable buffers of the probes' exchange (scratch).
#[derive(Clone, Debug, Default)]
pub(crate) struct ProbeScratch {
    mine: Vec<f64>,
    all: Vec<f64>,
    breaks: Vec<u32>,
}

impl World {
    /// After a step: the bonds that broke in it into `breaks` and the bonds `asked` (sorted,
    /// each once) into `probes`, both in bond order (`probes[k]` is `asked[k]`'s) and the same
    /// on every rank.
    pub fn probe_step(
        &mut self,
        asked: &[u32],
        breaks: &mut Vec<BondProbe>,
        probes: &mut Vec<BondProbe>,
    ) {
        debug_assert!(asked.windows(2).all(|w| w[0] < w[1]), "sorted, each once");
        breaks.clear();
        probes.clear();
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
                .map(|&b| self.probe(b))
                .collect_into_vec(probes);
            self.probe_scratch = scratch;
            return;
        }
        for &b in scratch.breaks.iter().filter(owned) {
            self.probe(b).push(true, &mut scratch.mine);
        }
        for &b in asked.iter().filter(owned) {
            self.probe(b).push(false, &mut scratch.mine);
        }
        self.gather_values(&scratch.mine, &mut scratch.all);
        // Rank by rank, each its breaks then its bonds asked for: each list in bond order.
        for v in scratch.all.chunks_exact(PROBE_VALUES) {
            match BondProbe::read(v) {
                (p, true) => breaks.push(p),
                (p, false) => probes.push(p),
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
}
