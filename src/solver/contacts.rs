//! Frictional contacts between spheres that were never bonded (§4.3, Eq. 45): a candidate list
//! refreshed within a Verlet skin, each contact evaluated once per step.

use super::bonds::Adjacency;
use super::grid::find_pairs_where;
use super::kinematics::{pair_motion, torque_unit};
use super::particles::Particles;
use crate::model::{BondForce, InterfaceModel, LawParams, contact_law, rotate_onto_plane};
use glam::DVec3;
use rayon::prelude::*;

/// Frictional contacts between pairs that were never bonded, refreshed within a Verlet skin.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Contacts {
    pub(crate) pairs: Vec<[u32; 2]>,
    kn: Vec<f64>,
    cn: Vec<f64>,
    /// Tangential spring of each candidate [m]; zero out of touch.
    pub(crate) shear: Vec<DVec3>,
    pub(crate) force: Vec<DVec3>,
    pub(crate) torque_unit: Vec<DVec3>,
    pub(crate) adjacency: Adjacency,
    /// Positions at the last refresh.
    pub(crate) ref_pos: Vec<DVec3>,
    refreshes: u64,
}

impl Contacts {
    /// Rebuild the candidates: unbonded pairs closer than r_i + r_j + `skin`. History (the
    /// shear spring) carries over for pairs that stay on the list.
    pub(crate) fn refresh(
        &mut self,
        p: &Particles,
        bond_pairs: &[[u32; 2]],
        bond_adjacency: &Adjacency,
        model: &InterfaceModel,
        skin: f64,
    ) {
        let r_max = p.radius.iter().cloned().fold(0.0, f64::max);
        let radius = &p.radius;
        // Bonded pairs are left out in the search itself: the search's buffer then holds
        // only the candidates (every bonded pair would add some 40 bytes per sphere).
        let new_pairs: Vec<[u32; 2]> = find_pairs_where(
            &p.pos,
            2.0 * r_max + skin,
            |i, j| radius[i] + radius[j] + skin,
            |i, j| !bond_adjacency.connects(bond_pairs, i, j),
        )
        .into_iter()
        .map(|(i, j)| [i, j])
        .collect();
        let old = std::mem::take(self);
        let mut shear = vec![DVec3::ZERO; new_pairs.len()];
        let mut k = 0;
        for (slot, pair) in shear.iter_mut().zip(&new_pairs) {
            while k < old.pairs.len() && old.pairs[k] < *pair {
                k += 1;
            }
            if k < old.pairs.len() && old.pairs[k] == *pair {
                *slot = old.shear[k];
            }
        }
        let (kn, cn): (Vec<f64>, Vec<f64>) = new_pairs
            .iter()
            .map(|&[i, j]| {
                let (i, j) = (i as usize, j as usize);
                let (ri, rj) = (p.radius[i], p.radius[j]);
                // Never bonded: the pair touches at d = r_i + r_j.
                let g = model.interface(ri, rj, p.mass[i], p.mass[j], ri + rj);
                (g.kn, g.cn)
            })
            .unzip();
        let adjacency = Adjacency::of_pairs(p.len(), &new_pairs);
        let m = new_pairs.len();
        *self = Contacts {
            pairs: new_pairs,
            kn,
            cn,
            shear,
            force: vec![DVec3::ZERO; m],
            torque_unit: vec![DVec3::ZERO; m],
            adjacency,
            ref_pos: p.pos.clone(),
            refreshes: old.refreshes + 1,
        };
    }

    /// Evaluate the candidates `range` and `extras` (all of them in one process; a rank's in
    /// a distributed world) once: those in touch get the contact law, the others a zero
    /// force and a reset spring.
    pub(crate) fn evaluate(
        &mut self,
        p: &Particles,
        law: &LawParams,
        dt: f64,
        range: std::ops::Range<usize>,
        extras: &[u32],
    ) {
        let (pairs, kn, cn) = (&self.pairs, &self.kn, &self.cn);
        let one = |k: usize, us: &mut DVec3, f: &mut DVec3, t: &mut DVec3| {
            let [i, j] = pairs[k];
            let (i, j) = (i as usize, j as usize);
            let m = pair_motion(p, i, j, dt);
            let overlap = p.radius[i] + p.radius[j] - m.d;
            if overlap <= 0.0 {
                *us = DVec3::ZERO;
                *f = DVec3::ZERO;
                *t = DVec3::ZERO;
                return;
            }
            let rotated = rotate_onto_plane(*us, m.n, m.twist);
            let (out, next): (BondForce, DVec3) = contact_law(
                law,
                kn[k],
                cn[k],
                overlap,
                m.normal_vel,
                rotated,
                m.shear_increment,
            );
            *us = next;
            let total = out.normal_total() * m.n + out.shear;
            *f = total;
            *t = torque_unit(&m, total);
        };
        let base = range.start;
        self.shear[range.clone()]
            .par_iter_mut()
            .zip(self.force[range.clone()].par_iter_mut())
            .zip(self.torque_unit[range].par_iter_mut())
            .enumerate()
            .for_each(|(k, ((us, f), t))| one(base + k, us, f, t));
        for &k in extras {
            let k = k as usize;
            one(
                k,
                &mut self.shear[k],
                &mut self.force[k],
                &mut self.torque_unit[k],
            );
        }
    }

    /// Contacts in touch at the last evaluation.
    pub fn in_touch(&self) -> usize {
        self.force.iter().filter(|f| **f != DVec3::ZERO).count()
    }

    /// Refreshes of the candidate list so far.
    pub fn refreshes(&self) -> u64 {
        self.refreshes
    }

    /// Candidates on the list.
    pub fn candidates(&self) -> usize {
        self.pairs.len()
    }

    /// Bytes held (capacity).
    pub(crate) fn memory_bytes(&self) -> usize {
        fn cap<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        cap(&self.pairs)
            + cap(&self.kn)
            + cap(&self.cn)
            + cap(&self.shear)
            + cap(&self.force)
            + cap(&self.torque_unit)
            + self.adjacency.memory_bytes()
            + cap(&self.ref_pos)
    }
}
