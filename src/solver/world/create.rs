//! A world's creation: the bonds of a packing at rest (Eq. 16) with their constants (Eqs. 17,
//! 21, 30) and the critical time step (Eqs. 12–14) — the whole world, or the part of it a rank
//! of a distributed run stores (its own bonds; rank 0 every bond's pair beside them: issue 38),
//! which never holds the other ranks' bond arrays, not even while it is made: every bond's pair
//! is held only while the time step and the rank's share are read from it, and its contacts
//! are searched for its own spheres alone.

use super::bond_storage::BondStorage;
use super::pair_list::PairList;
use super::{StageTimes, World};
use super::{fixed_spheres, resident};
use crate::model::{BondGeom, BondLaw, LawParams, reduced_mass};
use crate::solver::bonds::{Adjacency, Bonds};
use crate::solver::boundary::{Boundary, WallReactions};
use crate::solver::constants::BondConstants;
use crate::solver::contacts::Contacts;
use crate::solver::particles::Particles;
use crate::solver::settings::SolverSettings;
use rayon::prelude::*;
use std::f64::consts::PI;

impl World {
    /// Create the bonds (Eq. 16) and their constants (Eqs. 17, 21, 30) for a packing at rest.
    pub fn new(particles: Particles, law: LawParams, settings: SolverSettings) -> World {
        World::create(particles, law, settings, None)
    }

    /// The world rank `rank` of `ranks` steps, made with only the bonds it evaluates stored
    /// (its own and its extras, [`super::bond_storage`]; rank 0 every bond's pair beside
    /// them) and the contact candidates of its own spheres: the same world as
    /// [`World::new`]'s, distributed, without a rank ever holding every bond's arrays. It must
    /// be distributed over an exchange of that rank and count ([`World::distribute`]) before it
    /// steps or its bonds are read; until then it reads as [`World::new`]'s but for the bonds
    /// and contacts. The paper's bond law only (a registered law is given to a whole world:
    /// [`World::set_bond_law`]).
    pub fn new_for_rank(
        particles: Particles,
        law: LawParams,
        settings: SolverSettings,
        rank: usize,
        ranks: usize,
    ) -> World {
        assert!(rank < ranks, "rank {rank} of {ranks}");
        // A single rank stores every bond: a whole world.
        World::create(
            particles,
            law,
            settings,
            (ranks > 1).then_some((rank, ranks)),
        )
    }

    fn create(
        mut particles: Particles,
        law: LawParams,
        settings: SolverSettings,
        part: Option<(usize, usize)>,
    ) -> World {
        let n = particles.len();
        // A rank keeps its own spheres' fixed data alone (`fixed_spheres`; rank 0 every initial
        // position): the initial positions at once (nothing reads them as a world is made;
        // their space goes to the bond search), the inertias once the time step has read them.
        let kept = part.and_then(|(rank, ranks)| fixed_spheres::kept_for_rank(n, rank, ranks));
        if let Some(own) = &kept {
            fixed_spheres::keep_range(&mut particles.initial_pos, n, own);
        }
        if part.is_some_and(|(_, ranks)| ranks > 1) {
            // A rank's velocities are zeros: none of their pages need be resident until its
            // steps write them (the allocator may have zeroed them by hand; `resident`).
            resident::release_between(&mut particles.vel, []);
            resident::release_between(&mut particles.omega, []);
        }
        let pairs = crate::solver::grid::bonded_pairs(
            &particles.pos,
            &particles.radius,
            settings.interaction_range,
        );
        let model = settings.interface_model(&law);
        let constants_of = |[i, j]: [u32; 2]| {
            let (i, j) = (i as usize, j as usize);
            // A bond's length is its initial centre distance d0 (Eq. 17).
            let d0 = particles.pos[i].distance(particles.pos[j]);
            BondConstants::of(&model.interface(
                particles.radius[i],
                particles.radius[j],
                particles.mass[i],
                particles.mass[j],
                d0,
            ))
        };
        // A rank's world computes a bond's constants where it reads them (the time step from
        // every bond, the storage for its own bonds): every bond's constants at once were
        // 24 B a bond on every rank while it was made (issue 38).
        let constants: Vec<BondConstants> = match part {
            None => pairs.iter().map(|&(i, j)| constants_of([i, j])).collect(),
            Some(_) => Vec::new(),
        };
        // The collect reuses the search's buffer (the candidates within reach before the
        // bond-range filter): give back what the filter removed.
        let mut pairs: Vec<[u32; 2]> = pairs.into_iter().map(|(i, j)| [i, j]).collect();
        pairs.shrink_to_fit();
        let r_min = particles
            .radius
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let young = model.young_modulus;
        // The time step reads every bond, before a rank keeps its own.
        let dt = part.map(|_| {
            critical_step(&particles, &law, &settings, &pairs, |b| {
                constants_of(pairs[b]).geom(young)
            })
        });
        // Every rank's own inertias alone (rank 0's too: `fixed_spheres`).
        let own =
            part.and_then(|(rank, ranks)| fixed_spheres::constants_kept_for_rank(n, rank, ranks));
        if let Some(own) = &own {
            fixed_spheres::keep_range(&mut particles.inertia, n, own);
        }
        let (bonds, bond_adjacency, pending) = match part {
            None => {
                let adjacency = Adjacency::of_pairs(n, &pairs);
                (Bonds::new(pairs, constants, young), adjacency, None)
            }
            Some((rank, ranks)) => {
                let mut storage = BondStorage::for_rank(&pairs, n, rank, ranks);
                let stored_pairs: Vec<[u32; 2]> = storage.stored().map(|b| pairs[b]).collect();
                let stored_constants = storage.stored().map(|b| constants_of(pairs[b])).collect();
                // Rank 0 keeps every pair (the acoustic emission's neighbourhoods, the end of
                // the run) but not their adjacency, which it steps without (its stored bonds'
                // is the storage's) and makes again when made whole; the others never hold
                // more of the topology than this list, dropped here, before their bonds'
                // arrays are filled and their contacts searched (issue 38). A single rank
                // steps over every bond.
                let adjacency = if rank == 0 {
                    let adjacency = if ranks == 1 {
                        Adjacency::of_pairs(n, &pairs)
                    } else {
                        Adjacency::default()
                    };
                    let skip = storage.stored_prefix();
                    storage.all_pairs = PairList::compress_after(pairs, n, skip);
                    adjacency
                } else {
                    drop(pairs);
                    storage.without_topology = true;
                    Adjacency::default()
                };
                let bonds = Bonds::new(stored_pairs, stored_constants, young);
                (bonds, adjacency, Some(Box::new(storage)))
            }
        };
        let mut world = World {
            bonds,
            bond_adjacency,
            contacts: Contacts::default(),
            law,
            settings,
            boundary: Boundary::free(n),
            reactions: WallReactions::default(),
            dt: 0.0,
            time: 0.0,
            step_count: 0,
            partials: Vec::new(),
            platen_springs_next: Vec::new(),
            times: StageTimes::default(),
            bond_kernel: None,
            r_min: if r_min.is_finite() { r_min } else { 0.0 },
            partition: None,
            tapes: Vec::new(),
            probe_scratch: Default::default(),
            bond_law: BondLaw::Paper,
            pending_storage: pending,
            particles,
        };
        world.refresh_contacts();
        world.dt = dt.unwrap_or_else(|| world.critical_time_step()) * settings.time_step_safety;
        world
    }

    /// Critical time step from each particle's own eigenproblem (Eqs. 12–14).
    ///
    /// For particle i the translational stiffness is Σ K_n over its bonds plus one wall, and
    /// the rotational one Σ K_s·a² (a: the arm to the contact point). Neighbours can move in
    /// opposition, which doubles the stiffness seen by i (the Gershgorin bound of the assembled
    /// system), so ω_i² = 2·max(k_t/m_i, k_r/I_i). With damping, Eq. 13 applies with the largest
    /// damping ratio ξ_ij = C_n/(2√(m_ij K_n)) among i's bonds.
    pub fn critical_time_step(&self) -> f64 {
        if !self.bond_law.is_paper() {
            return self.registered_law_time_step();
        }
        // It reads every sphere's bonds.
        self.check_whole("bonds");
        assert!(
            self.stores_every_bond(),
            "the critical time step of a world that stores a rank's bonds only"
        );
        critical_step(
            &self.particles,
            &self.law,
            &self.settings,
            &self.bonds.pairs,
            |b| self.bonds.geom(b),
        )
    }
}

/// [`World::critical_time_step`] of the spheres `p` with bonds `pairs` (sorted) whose
/// constants `geom` gives. Each sphere's sums are taken over the pairs in the list's order,
/// which is its partner order (the pairs it closes, by their first sphere, then those it opens,
/// by their second): the additions a walk over its adjacency makes, in the same order, with no
/// adjacency held (a rank of a distributed world holds no other rank's: issue 38).
fn critical_step(
    p: &Particles,
    law: &LawParams,
    settings: &SolverSettings,
    pairs: &[[u32; 2]],
    geom: impl Fn(usize) -> BondGeom,
) -> f64 {
    let ks_ratio = law.shear_ratio();
    // A sphere against a rigid wall: the bond of Eq. 30 with the wall as the other, rigid half
    // (length r, area π r²).
    let mut kt: Vec<f64> = p
        .radius
        .iter()
        .map(|r| law.young_modulus * PI * r)
        .collect();
    let mut kr = vec![0.0; p.len()];
    let mut zeta = vec![0.0f64; p.len()];
    for (b, &[a, c]) in pairs.iter().enumerate() {
        let g = geom(b);
        let (a, c) = (a as usize, c as usize);
        let (ra, rc) = (p.radius[a], p.radius[c]);
        let m_ij = reduced_mass(p.mass[a], p.mass[c]);
        let damping_ratio = g.cn / (2.0 * (m_ij * g.kn).sqrt());
        for i in [a, c] {
            let arm = g.d0 * p.radius[i] / (ra + rc);
            kt[i] += g.kn;
            kr[i] += g.kn * ks_ratio * arm * arm;
            zeta[i] = zeta[i].max(damping_ratio);
        }
    }
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let zeta = zeta[i].max(settings.local_damping);
            let omega2 = 2.0 * (kt[i] / p.mass[i]).max(kr[i] / p.inertia[i]);
            2.0 / omega2.sqrt() * ((1.0 + zeta * zeta).sqrt() - zeta)
        })
        .reduce(|| f64::INFINITY, f64::min)
}
