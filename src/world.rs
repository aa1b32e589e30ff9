//! The time loop: bonds, contacts, walls and central-difference integration (paper §3–§6).
//!
//! [`World::step`] reads as the paper: (1) the frictional-contact list, refreshed whenever a
//! particle has moved more than half the Verlet skin (§4.3); (2) evaluate every bond once with the local
//! constitutive law (§5–§8) into a per-bond force buffer; (3) the same for frictional contacts;
//! (4) per particle, gather its interactions in a fixed order, add walls, confinement and the
//! global damping (§6), and integrate (Eqs. 5–10); (5) move the platens.
//!
//! No step allocates (buffers are kept; only the rare contact refresh does) and no step
//! depends on the thread count: each interaction is computed once and gathered per particle
//! without atomics, and reductions (wall reactions, maxima) go through fixed-size chunks.

use crate::contact::find_pairs;
use crate::law::{
    BondForce, BondGeom, BondKinematics, BondState, BondStatus, LawParams,
    bond_law_with_shear_ratio, contact_law, coulomb_cap, rotate_onto_plane,
};
use crate::particles::Particles;
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Particles per chunk in the particle loop: fixes the order of every reduction.
const CHUNK: usize = 1024;

/// How C_n of Eq. 30 is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DampingReading {
    /// Eq. 27's words: c is "a fraction ξ of the critical damping" of the two-body system, so
    /// C_n = 2ξ·√(m_ij·K_n) and the pair's damping ratio is exactly ξ. demlab's default: with
    /// ξ = 0.9 the pair is just under-damped, as ξ ≤ 1 in Eq. 27 intends, and Eq. 13 uses the
    /// same ξ.
    #[default]
    FractionOfCritical,
    /// Eq. 30 taken literally: C_n = (2π·r_c·α·ξ/d_ij)·√(m_ij·K_n), a damping ratio of
    /// π·r_c·α·ξ/d_ij ≈ 1.4 for ξ = 0.9 and d ≈ 2r_c (over-damped; Δt shrinks about threefold).
    LiteralEq30,
}

/// Numerical settings of the solver. Every field is SI or dimensionless.
#[derive(Clone, Copy, Debug)]
pub struct SolverSettings {
    /// β, the interaction range of Eq. 16 (0 ≤ β ≤ 0.5; the paper uses 0.10).
    pub interaction_range: f64,
    /// α of Eq. 21, the effective-area factor (Eq. 22 or the specimen's value).
    pub alpha: f64,
    /// ξ of Eq. 27 (0 ≤ ξ ≤ 1; the paper uses 0.9).
    pub local_damping: f64,
    pub damping_reading: DampingReading,
    /// α^t of Eq. 39 (the paper uses 0.1).
    pub global_damping_translation: f64,
    /// α^r of Eq. 40 (the paper uses 0.1).
    pub global_damping_rotation: f64,
    /// Δt = safety · Δt_cr (Eqs. 12–14); 0 < safety ≤ 1.
    pub time_step_safety: f64,
    /// Verlet skin for new contacts, as a fraction of the smallest radius.
    pub contact_skin: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            interaction_range: 0.10,
            alpha: 1.0,
            local_damping: 0.9,
            damping_reading: DampingReading::FractionOfCritical,
            global_damping_translation: 0.1,
            global_damping_rotation: 0.1,
            time_step_safety: 0.8,
            contact_skin: 0.3,
        }
    }
}

/// A rigid plane (a platen) with prescribed velocity. `normal` points into the specimen.
#[derive(Clone, Copy, Debug)]
pub struct PlaneWall {
    pub point: DVec3,
    pub normal: DVec3,
    pub velocity: DVec3,
    /// Coulomb friction between sphere and platen [-].
    pub friction: f64,
}

/// A fixed, smooth cylindrical wall around the z axis through `center` (the USC cell).
#[derive(Clone, Copy, Debug)]
pub struct CylinderWall {
    pub center: DVec3,
    pub radius: f64,
}

/// Reactions the particles exert on the walls in the last step.
#[derive(Clone, Copy, Debug, Default)]
pub struct WallReactions {
    /// Force the particles push each plane with [N].
    pub plane_force: [DVec3; 2],
    /// Sum of the radial forces the particles push the cylinder with [N].
    pub cylinder_radial: f64,
}

/// The run stopped because it went numerically unstable.
#[derive(Clone, Debug, thiserror::Error)]
#[error("numerical instability at step {step} (t = {time:.3e} s): {reason}")]
pub struct Instability {
    pub step: u64,
    pub time: f64,
    pub reason: String,
}

/// Bonds created at start: pairs, constants, history and the per-step force buffer.
#[derive(Clone, Debug, Default)]
pub struct Bonds {
    pub pairs: Vec<[u32; 2]>,
    pub geom: Vec<BondGeom>,
    pub state: Vec<BondState>,
    /// Force on particle i of the pair in the last evaluation [N].
    pub force: Vec<DVec3>,
    /// `d/(r_i + r_j)·n × F`: the torque on i is r_i times this, on j r_j times this.
    torque_unit: Vec<DVec3>,
}

impl Bonds {
    pub fn len(&self) -> usize {
        self.pairs.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }
    /// (broken in tension, broken in shear).
    pub fn broken_counts(&self) -> (usize, usize) {
        let mut t = 0;
        let mut s = 0;
        for st in &self.state {
            match st.status {
                BondStatus::BrokenTension => t += 1,
                BondStatus::BrokenShear => s += 1,
                BondStatus::Intact => {}
            }
        }
        (t, s)
    }
}

/// Frictional contacts between pairs that were never bonded, refreshed within a Verlet skin.
#[derive(Clone, Debug, Default)]
struct Contacts {
    pairs: Vec<[u32; 2]>,
    kn: Vec<f64>,
    cn: Vec<f64>,
    shear: Vec<DVec3>,
    force: Vec<DVec3>,
    torque_unit: Vec<DVec3>,
    adj_start: Vec<u32>,
    adj: Vec<u32>,
    /// Positions at the last refresh.
    ref_pos: Vec<DVec3>,
    refreshes: u64,
}

/// Per-chunk partial results of the particle loop, reduced in chunk order.
#[derive(Clone, Copy, Debug, Default)]
struct Partial {
    plane_force: [DVec3; 2],
    cylinder_radial: f64,
    max_move2: f64,
    max_speed: f64,
    non_finite: bool,
}

/// The state of a simulation and the loop that advances it.
#[derive(Clone, Debug)]
pub struct World {
    pub particles: Particles,
    pub bonds: Bonds,
    contacts: Contacts,
    pub law: LawParams,
    pub settings: SolverSettings,
    /// Bond adjacency (CSR): `bond_adj[bond_adj_start[p]..bond_adj_start[p+1]]` are the bonds
    /// of p, sorted by partner.
    bond_adj_start: Vec<u32>,
    bond_adj: Vec<u32>,
    pub planes: Vec<PlaneWall>,
    plane_shear: Vec<[DVec3; 2]>,
    pub cylinder: Option<CylinderWall>,
    /// Area each particle carries the confining pressure on (0 off the skin) [m²].
    pub confinement_area: Vec<f64>,
    /// Axis of the confinement (the cylinder axis, parallel to z) through this point.
    pub confinement_center: DVec3,
    /// Current confining pressure p_c [Pa].
    pub confining_pressure: f64,
    pub reactions: WallReactions,
    pub dt: f64,
    pub time: f64,
    pub step_count: u64,
    partials: Vec<Partial>,
    r_min: f64,
}

/// What a pair needs from its two particles this step.
#[derive(Clone, Copy)]
struct PairMotion {
    n: DVec3,
    d: f64,
    /// 1/(r_i + r_j), shared by the contact-point split and the torque arm.
    inv_radius_sum: f64,
    normal_vel: f64,
    shear_increment: DVec3,
    twist: f64,
}

#[inline(always)]
fn pair_motion(p: &Particles, i: usize, j: usize, dt: f64) -> PairMotion {
    let dx = p.pos[j] - p.pos[i];
    let d = dx.length();
    // One division and three multiplications instead of three divisions (`DVec3 / f64`).
    let n = dx * d.recip();
    let (ri, rj) = (p.radius[i], p.radius[j]);
    let inv_radius_sum = (ri + rj).recip();
    let (vi, vj) = (p.vel[i], p.vel[j]);
    let (wi, wj) = (p.omega[i], p.omega[j]);
    let dv = vj - vi;
    // Eq. 34b at the mid-step configuration: with the branch vector halfway between x^{n−1}
    // and x^n, the rotational terms ω × r_c·Δt cancel the chord Δ(x_j − x_i) of a rigid
    // rotation to third order in the step's rotation (with the current normal the error is
    // second order and accumulates into a spurious shear force).
    let mid = dx - 0.5 * dv * dt;
    // The contact point splits the centre distance in the ratio of the radii (Fig. 5), so
    // the arms are fractions of the branch vector itself: no length or unit vector needed.
    let arm_i = mid * (ri * inv_radius_sum);
    let arm_j = mid - arm_i;
    let rel = dv - wj.cross(arm_j) - wi.cross(arm_i);
    let inc = (rel - rel.dot(mid) / mid.length_squared() * mid) * dt;
    PairMotion {
        n,
        d,
        inv_radius_sum,
        normal_vel: dv.dot(n),
        shear_increment: inc - inc.dot(n) * n,
        twist: 0.5 * (wi + wj).dot(n) * dt,
    }
}

/// `d/(r_i + r_j)·n × F`: the torque arm of i is r_i·d/(r_i + r_j) along n (Fig. 5).
#[inline]
fn torque_unit(m: &PairMotion, force: DVec3) -> DVec3 {
    m.n.cross(force) * (m.d * m.inv_radius_sum)
}

fn reduced_mass(mi: f64, mj: f64) -> f64 {
    mi * mj / (mi + mj)
}

/// C_n for a pair (Eqs. 27, 30) under the chosen reading.
fn damping_coefficient(s: &SolverSettings, kn: f64, m_ij: f64, r_c: f64, d: f64) -> f64 {
    let critical = 2.0 * (m_ij * kn).sqrt();
    match s.damping_reading {
        DampingReading::FractionOfCritical => s.local_damping * critical,
        DampingReading::LiteralEq30 => PI * r_c * s.alpha * s.local_damping / d * critical,
    }
}

impl World {
    /// Create the bonds (Eq. 16) and their constants (Eqs. 17, 21, 30) for a packing at rest.
    pub fn new(particles: Particles, law: LawParams, settings: SolverSettings) -> World {
        let n = particles.len();
        let pairs = crate::contact::bonded_pairs(
            &particles.pos,
            &particles.radius,
            settings.interaction_range,
        );
        let geom: Vec<BondGeom> = pairs
            .iter()
            .map(|&(i, j)| {
                let (i, j) = (i as usize, j as usize);
                let d0 = particles.pos[i].distance(particles.pos[j]);
                let r_c = particles.radius[i].min(particles.radius[j]);
                let area = settings.alpha * PI * r_c * r_c;
                let kn = area * law.young_modulus / d0;
                let m_ij = reduced_mass(particles.mass[i], particles.mass[j]);
                BondGeom {
                    d0,
                    area,
                    kn,
                    cn: damping_coefficient(&settings, kn, m_ij, r_c, d0),
                }
            })
            .collect();
        let nb = pairs.len();
        let pairs: Vec<[u32; 2]> = pairs.into_iter().map(|(i, j)| [i, j]).collect();
        let (bond_adj_start, bond_adj) = adjacency(n, &pairs);
        let r_min = particles
            .radius
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let mut world = World {
            bonds: Bonds {
                pairs,
                geom,
                state: vec![BondState::default(); nb],
                force: vec![DVec3::ZERO; nb],
                torque_unit: vec![DVec3::ZERO; nb],
            },
            contacts: Contacts::default(),
            law,
            settings,
            bond_adj_start,
            bond_adj,
            planes: Vec::new(),
            plane_shear: vec![[DVec3::ZERO; 2]; n],
            cylinder: None,
            confinement_area: vec![0.0; n],
            confinement_center: DVec3::ZERO,
            confining_pressure: 0.0,
            reactions: WallReactions::default(),
            dt: 0.0,
            time: 0.0,
            step_count: 0,
            partials: Vec::new(),
            r_min: if r_min.is_finite() { r_min } else { 0.0 },
            particles,
        };
        world.refresh_contacts();
        world.dt = world.critical_time_step() * settings.time_step_safety;
        world
    }

    /// Bonds per sphere, 2·bonds/N: the N_c of Eq. 22.
    pub fn coordination(&self) -> f64 {
        if self.particles.is_empty() {
            0.0
        } else {
            2.0 * self.bonds.len() as f64 / self.particles.len() as f64
        }
    }

    /// Frictional contacts (pairs never bonded) in touch at the last force evaluation.
    pub fn touching_contacts(&self) -> usize {
        self.contacts
            .force
            .iter()
            .filter(|f| **f != DVec3::ZERO)
            .count()
    }

    /// Number of frictional-contact list refreshes so far.
    pub fn contact_refreshes(&self) -> u64 {
        self.contacts.refreshes
    }

    /// Normal stiffness of a sphere against a rigid wall: the bond of Eq. 30 with the wall as
    /// the other, rigid half, i.e. length r and area π r² [N/m].
    fn wall_stiffness(&self, r: f64) -> f64 {
        self.law.young_modulus * PI * r
    }

    /// Critical time step from each particle's own eigenproblem (Eqs. 12–14).
    ///
    /// For particle i the translational stiffness is Σ K_n over its bonds plus one wall, and
    /// the rotational one Σ K_s·a² (a: the arm to the contact point). Neighbours can move in
    /// opposition, which doubles the stiffness seen by i (the Gershgorin bound of the assembled
    /// system), so ω_i² = 2·max(k_t/m_i, k_r/I_i). With damping, Eq. 13 applies with the largest
    /// damping ratio ξ_ij = C_n/(2√(m_ij K_n)) among i's bonds.
    pub fn critical_time_step(&self) -> f64 {
        let p = &self.particles;
        let ks_ratio = self.law.shear_ratio();
        (0..p.len())
            .into_par_iter()
            .map(|i| {
                let mut kt = self.wall_stiffness(p.radius[i]);
                let mut kr = 0.0;
                let mut zeta: f64 = 0.0;
                for b in self.bonds_of(i) {
                    let g = &self.bonds.geom[b];
                    let [a, c] = self.bonds.pairs[b];
                    let (ra, rc) = (p.radius[a as usize], p.radius[c as usize]);
                    let arm = g.d0 * p.radius[i] / (ra + rc);
                    kt += g.kn;
                    kr += g.kn * ks_ratio * arm * arm;
                    let m_ij = reduced_mass(p.mass[a as usize], p.mass[c as usize]);
                    zeta = zeta.max(g.cn / (2.0 * (m_ij * g.kn).sqrt()));
                }
                zeta = zeta.max(self.settings.local_damping);
                let omega2 = 2.0 * (kt / p.mass[i]).max(kr / p.inertia[i]);
                2.0 / omega2.sqrt() * ((1.0 + zeta * zeta).sqrt() - zeta)
            })
            .reduce(|| f64::INFINITY, f64::min)
    }

    /// The bonds of particle `p` (indices into `bonds`), sorted by partner.
    pub fn bonds_of(&self, p: usize) -> impl ExactSizeIterator<Item = usize> + '_ {
        self.bond_entries(p).iter().map(|&e| (e >> 1) as usize)
    }

    /// `p`'s adjacency entries, `bond << 1 | side`.
    fn bond_entries(&self, p: usize) -> &[u32] {
        &self.bond_adj[self.bond_adj_start[p] as usize..self.bond_adj_start[p + 1] as usize]
    }

    fn is_bonded(&self, i: usize, j: usize) -> bool {
        self.bond_entries(i)
            .binary_search_by(|&e| {
                let [a, c] = self.bonds.pairs[(e >> 1) as usize];
                let partner = if a as usize == i { c } else { a };
                partner.cmp(&(j as u32))
            })
            .is_ok()
    }

    /// Rebuild the frictional-contact candidates: unbonded pairs closer than r_i + r_j + skin.
    /// History (the shear spring) carries over for pairs that stay on the list.
    fn refresh_contacts(&mut self) {
        let p = &self.particles;
        let skin = self.settings.contact_skin * self.r_min;
        let r_max = p.radius.iter().cloned().fold(0.0, f64::max);
        let radius = &p.radius;
        let candidates = find_pairs(&p.pos, 2.0 * r_max + skin, |i, j| {
            radius[i] + radius[j] + skin
        });
        let new_pairs: Vec<[u32; 2]> = candidates
            .into_iter()
            .filter(|&(i, j)| !self.is_bonded(i as usize, j as usize))
            .map(|(i, j)| [i, j])
            .collect();
        let old = std::mem::take(&mut self.contacts);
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
                let r_c = p.radius[i].min(p.radius[j]);
                let d = p.radius[i] + p.radius[j];
                let kn = self.settings.alpha * PI * r_c * r_c * self.law.young_modulus / d;
                let m_ij = reduced_mass(p.mass[i], p.mass[j]);
                (kn, damping_coefficient(&self.settings, kn, m_ij, r_c, d))
            })
            .unzip();
        let (adj_start, adj) = adjacency(p.len(), &new_pairs);
        let m = new_pairs.len();
        self.contacts = Contacts {
            pairs: new_pairs,
            kn,
            cn,
            shear,
            force: vec![DVec3::ZERO; m],
            torque_unit: vec![DVec3::ZERO; m],
            adj_start,
            adj,
            ref_pos: p.pos.clone(),
            refreshes: old.refreshes + 1,
        };
    }

    /// Evaluate every bond once (§5–§8) into the per-bond buffers.
    pub fn evaluate_bonds(&mut self) {
        let dt = self.dt;
        let law = &self.law;
        let shear_ratio = law.shear_ratio();
        let p = &self.particles;
        let Bonds {
            pairs,
            geom,
            state,
            force,
            torque_unit: tq,
        } = &mut self.bonds;
        state
            .par_iter_mut()
            .zip(force.par_iter_mut())
            .zip(tq.par_iter_mut())
            .enumerate()
            .for_each(|(b, ((s, f), t))| {
                let [i, j] = pairs[b];
                let (i, j) = (i as usize, j as usize);
                let g = &geom[b];
                let m = pair_motion(p, i, j, dt);
                let mut st = *s;
                st.shear_disp = rotate_onto_plane(st.shear_disp, m.n, m.twist);
                let kin = BondKinematics {
                    normal_disp: m.d - g.d0,
                    normal_vel: m.normal_vel,
                    shear_increment: m.shear_increment,
                };
                let (out, next) = bond_law_with_shear_ratio(law, shear_ratio, g, &st, &kin);
                *s = next;
                let total = out.normal_total() * m.n + out.shear;
                *f = total;
                *t = torque_unit(&m, total);
            });
    }

    fn evaluate_contacts(&mut self) {
        let dt = self.dt;
        let law = &self.law;
        let p = &self.particles;
        let c = &mut self.contacts;
        let (pairs, kn, cn) = (&c.pairs, &c.kn, &c.cn);
        c.shear
            .par_iter_mut()
            .zip(c.force.par_iter_mut())
            .zip(c.torque_unit.par_iter_mut())
            .enumerate()
            .for_each(|(k, ((us, f), t))| {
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
            });
    }

    /// Net force and torque of bonds and contacts on particle `p` from the last evaluation.
    pub fn interaction_force(&self, p: usize) -> (DVec3, DVec3) {
        gather(
            p,
            self.particles.radius[p],
            &self.bonds.force,
            &self.bonds.torque_unit,
            &self.bond_adj_start,
            &self.bond_adj,
            &self.contacts,
        )
    }

    /// Advance one time step. On a non-finite state or a particle moving more than half the
    /// smallest radius in one step, returns [`Instability`] and leaves the state as it was
    /// computed (the caller keeps what it has written).
    pub fn step(&mut self) -> Result<(), Instability> {
        // (1) §4.3: the contact list is refreshed at the end of the previous step when
        // someone used half the skin (below), so it is current here.
        // (2)–(3) §5–§8: each interaction once.
        self.evaluate_bonds();
        self.evaluate_contacts();
        // (4) §3.2, §6: gather, walls, confinement, damping, integration.
        self.integrate_particles();
        // (5) platens move after the forces at time n were taken.
        for w in &mut self.planes {
            w.point += w.velocity * self.dt;
        }
        self.time += self.dt;
        self.step_count += 1;

        let mut acc = Partial::default();
        for part in &self.partials {
            acc.plane_force[0] += part.plane_force[0];
            acc.plane_force[1] += part.plane_force[1];
            acc.cylinder_radial += part.cylinder_radial;
            acc.max_move2 = acc.max_move2.max(part.max_move2);
            acc.max_speed = acc.max_speed.max(part.max_speed);
            acc.non_finite |= part.non_finite;
        }
        self.reactions = WallReactions {
            plane_force: acc.plane_force,
            cylinder_radial: acc.cylinder_radial,
        };
        if acc.non_finite {
            return Err(self.instability("a position or velocity became NaN or infinite"));
        }
        if acc.max_speed * self.dt > 0.5 * self.r_min {
            return Err(self.instability(&format!(
                "a particle moved {:.2e} m in one step, more than half the smallest radius \
                 ({:.2e} m): the time step is too large for these stiffnesses",
                acc.max_speed * self.dt,
                self.r_min
            )));
        }
        let skin = self.settings.contact_skin * self.r_min;
        if 4.0 * acc.max_move2 > skin * skin {
            self.refresh_contacts();
        }
        Ok(())
    }

    fn instability(&self, reason: &str) -> Instability {
        Instability {
            step: self.step_count,
            time: self.time,
            reason: reason.to_string(),
        }
    }

    fn integrate_particles(&mut self) {
        let dt = self.dt;
        let alpha_t = self.settings.global_damping_translation;
        let alpha_r = self.settings.global_damping_rotation;
        let xi = self.settings.local_damping;
        let poisson_ratio = self.law.shear_ratio();
        let young = self.law.young_modulus;
        let World {
            particles,
            bonds,
            contacts,
            bond_adj_start,
            bond_adj,
            planes,
            plane_shear,
            cylinder,
            confinement_area,
            confinement_center,
            confining_pressure,
            partials,
            ..
        } = self;
        let Particles {
            pos,
            vel,
            omega,
            radius,
            mass,
            inertia,
            ..
        } = particles;
        let (radius, mass, inertia) = (&*radius, &*mass, &*inertia);
        let planes = &*planes;
        let cylinder = *cylinder;
        let pressure = *confining_pressure;
        let center = *confinement_center;
        let (confinement_area, bonds, contacts) = (&*confinement_area, &*bonds, &*contacts);
        let (bond_adj_start, bond_adj) = (&*bond_adj_start, &*bond_adj);
        pos.par_chunks_mut(CHUNK)
            .zip(vel.par_chunks_mut(CHUNK))
            .zip(omega.par_chunks_mut(CHUNK))
            .zip(plane_shear.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, (((pos, vel), omega), pshear))| {
                let mut part = Partial::default();
                for k in 0..pos.len() {
                    let i = c * CHUNK + k;
                    let r = radius[i];
                    let (mut f, mut t) = gather(
                        i,
                        r,
                        &bonds.force,
                        &bonds.torque_unit,
                        bond_adj_start,
                        bond_adj,
                        contacts,
                    );
                    let x = pos[k];
                    let v = vel[k];
                    let w = omega[k];
                    // Rigid walls.
                    let kw = young * PI * r;
                    // Only the few spheres touching a wall need the wall's damping (a root).
                    let wall_damping = || 2.0 * xi * (mass[i] * kw).sqrt();
                    for (wi, wall) in planes.iter().enumerate() {
                        let overlap = r - (x - wall.point).dot(wall.normal);
                        if overlap <= 0.0 {
                            pshear[k][wi] = DVec3::ZERO;
                            continue;
                        }
                        let cw = wall_damping();
                        let v_rel = v - wall.velocity;
                        let vn = v_rel.dot(wall.normal);
                        let fn_ = (kw * overlap - cw * vn).max(0.0);
                        let vc = v_rel + w.cross(-r * wall.normal);
                        let vt = vc - vc.dot(wall.normal) * wall.normal;
                        let us = pshear[k][wi] + vt * dt;
                        let us = us - us.dot(wall.normal) * wall.normal;
                        let us = coulomb_cap(us, kw * poisson_ratio, wall.friction, fn_);
                        pshear[k][wi] = us;
                        let ft = -kw * poisson_ratio * us;
                        let fw = fn_ * wall.normal + ft;
                        f += fw;
                        t += (-r * wall.normal).cross(ft);
                        part.plane_force[wi] -= fw;
                    }
                    if let Some(cyl) = cylinder {
                        let radial = DVec3::new(x.x - cyl.center.x, x.y - cyl.center.y, 0.0);
                        let rho = radial.length();
                        let overlap = rho + r - cyl.radius;
                        if overlap > 0.0 && rho > 0.0 {
                            let e = radial / rho;
                            let fn_ = (kw * overlap + wall_damping() * v.dot(e)).max(0.0);
                            f -= fn_ * e;
                            part.cylinder_radial += fn_;
                        }
                    }
                    // Confining pressure on the skin: radially inward, p·A_i.
                    let area = confinement_area[i];
                    if area > 0.0 && pressure != 0.0 {
                        let radial = DVec3::new(x.x - center.x, x.y - center.y, 0.0);
                        let rho = radial.length();
                        if rho > 0.0 {
                            f -= (pressure * area / rho) * radial;
                        }
                    }
                    // §6, Eqs. 39–40: non-viscous global damping against the velocity.
                    // |F|/|v| as one root of a quotient of squares.
                    let v2 = v.length_squared();
                    if v2 > 0.0 && alpha_t > 0.0 {
                        f -= (alpha_t * (f.length_squared() / v2).sqrt()) * v;
                    }
                    let w2 = w.length_squared();
                    if w2 > 0.0 && alpha_r > 0.0 {
                        t -= (alpha_r * (t.length_squared() / w2).sqrt()) * w;
                    }
                    // §3.2, Eqs. 5–10: central differences.
                    let v_new = v + f * (dt / mass[i]);
                    let w_new = w + t * (dt / inertia[i]);
                    let x_new = x + v_new * dt;
                    vel[k] = v_new;
                    omega[k] = w_new;
                    pos[k] = x_new;
                    // Squared speed here, one root per chunk below.
                    let speed2 = v_new.length_squared();
                    if !(speed2.is_finite() && x_new.is_finite() && w_new.is_finite()) {
                        part.non_finite = true;
                    }
                    part.max_speed = part.max_speed.max(speed2);
                    part.max_move2 = part
                        .max_move2
                        .max(x_new.distance_squared(contacts.ref_pos[i]));
                }
                part.max_speed = part.max_speed.sqrt();
                part
            })
            .collect_into_vec(partials);
    }

    /// Kinetic energy, translational plus rotational, at the half step [J].
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .map(|i| {
                0.5 * p.mass[i] * p.vel[i].length_squared()
                    + 0.5 * p.inertia[i] * p.omega[i].length_squared()
            })
            .sum()
    }

    /// Elastic energy stored in the bonds, ½K_n·u_n² + ½K_s·|u_s|², valid while every bond is
    /// undamaged and below LCS1 (the elastic regime of the energy test) [J].
    pub fn elastic_energy(&self) -> f64 {
        let ks = self.law.shear_ratio();
        (0..self.bonds.len())
            .map(|b| {
                let [i, j] = self.bonds.pairs[b];
                let g = &self.bonds.geom[b];
                let d = self.particles.pos[i as usize].distance(self.particles.pos[j as usize]);
                let un = d - g.d0;
                let us = self.bonds.state[b].shear_disp;
                0.5 * g.kn * un * un + 0.5 * g.kn * ks * us.length_squared()
            })
            .sum()
    }

    /// Mean damage per particle: the mean over its bonds of max(d_n, d_s), broken bonds 1.
    pub fn particle_damage(&self) -> Vec<f64> {
        (0..self.particles.len())
            .into_par_iter()
            .map(|i| {
                let bonds = self.bonds_of(i);
                let count = bonds.len();
                if count == 0 {
                    return 0.0;
                }
                let sum: f64 = bonds
                    .map(|b| {
                        let s = &self.bonds.state[b];
                        if s.status.is_broken() {
                            1.0
                        } else {
                            s.damage_normal.max(s.damage_shear)
                        }
                    })
                    .sum();
                sum / count as f64
            })
            .collect()
    }

    /// Compressive axial stress per particle [Pa], the Love–Weber average of its bond forces:
    /// σ_i = −(1/V_i) Σ_b l_z f_z with l the branch vector from the centre to the contact
    /// point and f the bond force on the particle; V_i = (4/3)π r_i³ / solid_fraction, so the
    /// cells fill the specimen. Bonds only (broken ones still carry compression); frictional
    /// contacts of never-bonded pairs are left out, they carry little before the peak.
    pub fn particle_axial_stress(&self, solid_fraction: f64) -> Vec<f64> {
        let p = &self.particles;
        let sf = solid_fraction.clamp(0.05, 1.0);
        (0..p.len())
            .into_par_iter()
            .map(|i| {
                let r = p.radius[i];
                let volume = 4.0 / 3.0 * std::f64::consts::PI * r * r * r / sf;
                let sum: f64 = self
                    .bonds_of(i)
                    .map(|b| {
                        let [a, c] = self.bonds.pairs[b];
                        let (a, c) = (a as usize, c as usize);
                        let (other, sign) = if a == i { (c, 1.0) } else { (a, -1.0) };
                        let ro = p.radius[other];
                        let branch = (p.pos[other] - p.pos[i]) * (r / (r + ro));
                        branch.z * sign * self.bonds.force[b].z
                    })
                    .sum();
                -sum / volume
            })
            .collect()
    }

    /// Bytes held by the particle, bond, contact and wall arrays (capacity, not length).
    pub fn memory_bytes(&self) -> usize {
        fn cap<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        let p = &self.particles;
        let b = &self.bonds;
        let c = &self.contacts;
        cap(&p.pos)
            + cap(&p.initial_pos)
            + cap(&p.vel)
            + cap(&p.omega)
            + cap(&p.radius)
            + cap(&p.mass)
            + cap(&p.inertia)
            + cap(&p.skin)
            + cap(&b.pairs)
            + cap(&b.geom)
            + cap(&b.state)
            + cap(&b.force)
            + cap(&b.torque_unit)
            + cap(&c.pairs)
            + cap(&c.kn)
            + cap(&c.cn)
            + cap(&c.shear)
            + cap(&c.force)
            + cap(&c.torque_unit)
            + cap(&c.adj_start)
            + cap(&c.adj)
            + cap(&c.ref_pos)
            + cap(&self.bond_adj_start)
            + cap(&self.bond_adj)
            + cap(&self.plane_shear)
            + cap(&self.confinement_area)
    }

    /// Number of frictional contacts currently in touch.
    pub fn active_contacts(&self) -> usize {
        self.contacts
            .force
            .iter()
            .filter(|f| **f != DVec3::ZERO)
            .count()
    }
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn gather(
    p: usize,
    r: f64,
    force: &[DVec3],
    tq: &[DVec3],
    adj_start: &[u32],
    adj: &[u32],
    contacts: &Contacts,
) -> (DVec3, DVec3) {
    let mut f = DVec3::ZERO;
    let mut t = DVec3::ZERO;
    for &e in &adj[adj_start[p] as usize..adj_start[p + 1] as usize] {
        let b = (e >> 1) as usize;
        if e & 1 == 0 {
            f += force[b];
        } else {
            f -= force[b];
        }
        t += r * tq[b];
    }
    let c = contacts;
    if !c.adj_start.is_empty() {
        for &e in &c.adj[c.adj_start[p] as usize..c.adj_start[p + 1] as usize] {
            let k = (e >> 1) as usize;
            if e & 1 == 0 {
                f += c.force[k];
            } else {
                f -= c.force[k];
            }
            t += r * c.torque_unit[k];
        }
    }
    (f, t)
}

/// CSR adjacency of `pairs` (sorted by (i, j)): for each particle, its pair indices in pair
/// order, which is also partner order, each as `index << 1 | side` (side 1: the particle is
/// the pair's second), so the gather knows the force's sign without reading the pair.
fn adjacency(n: usize, pairs: &[[u32; 2]]) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for &[i, j] in pairs {
        start[i as usize + 1] += 1;
        start[j as usize + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut adj = vec![0u32; 2 * pairs.len()];
    for (b, &[i, j]) in pairs.iter().enumerate() {
        adj[fill[i as usize] as usize] = (b as u32) << 1;
        fill[i as usize] += 1;
        adj[fill[j as usize] as usize] = ((b as u32) << 1) | 1;
        fill[j as usize] += 1;
    }
    (start, adj)
}
