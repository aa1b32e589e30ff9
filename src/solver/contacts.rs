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
    /// Positions at the last refresh of the spheres whose candidates it kept, from sphere
    /// `ref_first` on (every sphere in one process; a rank's own in a distributed world, issue
    /// 38: 24 B a sphere of the others' no step reads; [`Contacts::reference`]).
    pub(crate) ref_pos: Vec<DVec3>,
    /// The first sphere `ref_pos` holds: 0 but on a rank of a distributed world past its first.
    /// Not written: a world is written whole (rank 0's manifest holds its own spheres', from
    /// sphere 0, and the pieces every rank's).
    #[serde(skip)]
    ref_first: usize,
    refreshes: u64,
}

impl Contacts {
    /// Rebuild the candidates: unbonded pairs closer than r_i + r_j + `skin`. History (the
    /// shear spring) carries over for pairs that stay on the list.
    ///
    /// Only the pairs with a sphere in `own` are kept (a rank's own spheres: the single
    /// process's candidates that touch them, in its order, as the distance test reads the same
    /// positions; every sphere in one process), and the positions of `own`'s spheres as the
    /// reference the next refresh's test measures their moves from. `among` (a rank of a distributed world):
    /// search only the spheres listed (ascending: the rank's own and its halo,
    /// [`super::World`]'s refresh); else every sphere. `bonded`: the bonds whose pairs are left
    /// out, as their pairs and adjacency.
    pub(crate) fn refresh(
        &mut self,
        p: &Particles,
        among: Option<&[u32]>,
        own: std::ops::Range<usize>,
        (bond_pairs, bond_adjacency): (&[[u32; 2]], &Adjacency),
        model: &InterfaceModel,
        skin: f64,
    ) {
        let r_max = p.radius.iter().cloned().fold(0.0, f64::max);
        let radius = &p.radius;
        // Bonded pairs are left out in the search itself: the search's buffer then holds
        // only the candidates (every bonded pair would add some 40 bytes per sphere).
        let new_pairs: Vec<[u32; 2]> = match among {
            None => find_pairs_where(
                &p.pos,
                2.0 * r_max + skin,
                |i, j| radius[i] + radius[j] + skin,
                |i, j| {
                    (own.contains(&i) || own.contains(&j))
                        && !bond_adjacency.connects(bond_pairs, i, j)
                },
            )
            .into_iter()
            .map(|(i, j)| [i, j])
            .collect(),
            Some(spheres) => {
                // Local indices ascend with the global ones, so the local pairs' order is the
                // single process's.
                let local: Vec<DVec3> = spheres.iter().map(|&i| p.pos[i as usize]).collect();
                let g = |a: usize| spheres[a] as usize;
                find_pairs_where(
                    &local,
                    2.0 * r_max + skin,
                    |a, b| radius[g(a)] + radius[g(b)] + skin,
                    |a, b| {
                        (own.contains(&g(a)) || own.contains(&g(b)))
                            && !bond_adjacency.connects(bond_pairs, g(a), g(b))
                    },
                )
                .into_iter()
                .map(|(a, b)| [spheres[a as usize], spheres[b as usize]])
                .collect()
            }
        };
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
            ref_pos: p.pos[own.clone()].to_vec(),
            ref_first: own.start,
            refreshes: old.refreshes + 1,
        };
    }

    /// Sphere `i`'s position at the last refresh (one of the spheres whose candidates it kept).
    #[inline]
    pub(crate) fn reference(&self, i: usize) -> DVec3 {
        self.ref_pos[i - self.ref_first]
    }

    /// Every sphere's reference position held, at its index, the spheres' not held yet left
    /// at the origin for the caller to fill (a synchronisation, a checkpoint's pieces).
    pub(crate) fn references_of_every_sphere(&mut self, n: usize) -> &mut [DVec3] {
        if self.ref_first != 0 || self.ref_pos.len() != n {
            let mut every = vec![DVec3::ZERO; n];
            let held = self.ref_first..self.ref_first + self.ref_pos.len();
            every[held].copy_from_slice(&self.ref_pos);
            self.ref_pos = every;
            self.ref_first = 0;
        }
        &mut self.ref_pos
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

    /// Candidate `k` as the values a synchronisation or a checkpoint's piece carries: its pair,
    /// k_n, c_n, spring, force and torque unit ([`CONTACT_VALUES`]; f64s as they are, the
    /// indices exact below 2⁵³).
    pub(crate) fn emit(&self, k: usize, emit: &mut impl FnMut(&[f64])) {
        let [i, j] = self.pairs[k];
        emit(&[f64::from(i), f64::from(j), self.kn[k], self.cn[k]]);
        for v in [self.shear[k], self.force[k], self.torque_unit[k]] {
            emit(&v.to_array());
        }
    }

    /// The candidates `r` replaced by `incoming` (their first spheres those of the
    /// candidates replaced, so the list stays sorted), the adjacency over `n` spheres anew.
    pub(crate) fn splice(&mut self, r: std::ops::Range<usize>, incoming: ContactRecords, n: usize) {
        self.pairs.splice(r.clone(), incoming.pairs);
        self.kn.splice(r.clone(), incoming.kn);
        self.cn.splice(r.clone(), incoming.cn);
        self.shear.splice(r.clone(), incoming.shear);
        self.force.splice(r.clone(), incoming.force);
        self.torque_unit.splice(r, incoming.torque_unit);
        self.adjacency = Adjacency::of_pairs(n, &self.pairs);
    }

    /// Only the candidates with a sphere in `own` kept (a rank's, [`super::World::distribute`]),
    /// the adjacency over `n` spheres anew.
    pub(crate) fn keep_touching(&mut self, own: std::ops::Range<usize>, n: usize) {
        let touches =
            |&[i, j]: &[u32; 2]| own.contains(&(i as usize)) || own.contains(&(j as usize));
        let keep: Vec<bool> = self.pairs.iter().map(touches).collect();
        fn retain<T>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = keep.iter();
            v.retain(|_| *k.next().unwrap_or(&false));
        }
        retain(&mut self.pairs, &keep);
        retain(&mut self.kn, &keep);
        retain(&mut self.cn, &keep);
        retain(&mut self.shear, &keep);
        retain(&mut self.force, &keep);
        retain(&mut self.torque_unit, &keep);
        self.adjacency = Adjacency::of_pairs(n, &self.pairs);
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

/// Values a candidate travels as ([`Contacts::emit`]).
pub(crate) const CONTACT_VALUES: usize = 13;

/// Candidates read from values ([`Contacts::emit`]'s), to put into a list
/// ([`Contacts::splice`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct ContactRecords {
    pairs: Vec<[u32; 2]>,
    kn: Vec<f64>,
    cn: Vec<f64>,
    shear: Vec<DVec3>,
    force: Vec<DVec3>,
    torque_unit: Vec<DVec3>,
}

impl ContactRecords {
    /// One candidate from its [`CONTACT_VALUES`] values.
    pub(crate) fn push(&mut self, v: &[f64]) {
        let vec3 = |v: &[f64]| DVec3::new(v[0], v[1], v[2]);
        self.pairs.push([v[0] as u32, v[1] as u32]);
        self.kn.push(v[2]);
        self.cn.push(v[3]);
        self.shear.push(vec3(&v[4..7]));
        self.force.push(vec3(&v[7..10]));
        self.torque_unit.push(vec3(&v[10..13]));
    }
}
