//! The bonds created at the start (Eq. 16): pairs, constants, history and the per-step force
//! buffers, each bond evaluated once per step by the law of [`crate::model::bond`].

use super::constants::BondConstants;
use super::kinematics::{pair_motion, torque_unit};
use super::particles::Particles;
use super::simd::BondKernel;
use crate::model::laws::{PairBodies, PairIncrement};
use crate::model::{
    BondGeom, BondKinematics, BondLaw, BondState, BondStatus, LawParams, bond_law_with_shear_ratio,
    rotate_onto_plane,
};
use glam::DVec3;
use rayon::prelude::*;

/// Bonds created at start: pairs, constants, history and the per-step force buffer.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Bonds {
    /// The two spheres of each bond, `i < j`, sorted.
    pub pairs: Vec<[u32; 2]>,
    pub(crate) constants: Vec<BondConstants>,
    /// E0 the stiffnesses were made with (K_n0 = Ā·E0/d0, Eq. 30) [Pa].
    young_modulus: f64,
    pub state: Vec<BondState>,
    /// Force on particle i of the pair in the last evaluation [N].
    pub force: Vec<DVec3>,
    /// `d/(r_i + r_j)·n × F`: the torque on i is r_i times this, on j r_j times this.
    pub(crate) torque_unit: Vec<DVec3>,
    /// A registered law's couple: the torque on i beyond r_i·`torque_unit` (j takes its
    /// opposite), for laws with bending and twisting springs; empty for the paper's law.
    pub(crate) couple: Vec<DVec3>,
    /// A registered law's history of each bond (its reference state,
    /// [`crate::model::laws::RegisteredLaw::history_at_creation`]); empty for the paper's law.
    pub(crate) history: Vec<[f64; 4]>,
    /// The bonds that broke in the last evaluation (scratch, not state).
    #[serde(skip)]
    pub(crate) breaks: BreakLog,
}

/// The bonds that broke in an evaluation, written by whichever thread breaks one (a rare
/// event: only the scalar law breaks bonds) into a fixed buffer, read sorted after the pass
/// ([`BreakLog::drain_sorted`]), so its order is the bonds' and not the threads'. When more
/// bonds break in one step than it holds, it says so and the reader scans the states.
#[derive(Default)]
pub(crate) struct BreakLog {
    slots: Vec<std::sync::atomic::AtomicU32>,
    len: std::sync::atomic::AtomicUsize,
}

impl BreakLog {
    /// A log of `capacity` breaks a step.
    fn with_capacity(capacity: usize) -> BreakLog {
        BreakLog {
            slots: (0..capacity)
                .map(|_| std::sync::atomic::AtomicU32::new(0))
                .collect(),
            len: std::sync::atomic::AtomicUsize::new(0),
        }
    }

    #[inline]
    fn push(&self, bond: usize) {
        use std::sync::atomic::Ordering::Relaxed;
        let k = self.len.fetch_add(1, Relaxed);
        if let Some(slot) = self.slots.get(k) {
            slot.store(bond as u32, Relaxed);
        }
    }

    /// The bonds logged since the last call, sorted, into `out` (cleared first); `false` if
    /// more broke than the log holds (then `out` is incomplete).
    pub(crate) fn drain_sorted(&mut self, out: &mut Vec<u32>) -> bool {
        let len = std::mem::take(self.len.get_mut());
        out.clear();
        out.extend(
            self.slots
                .iter()
                .take(len)
                .map(|s| s.load(std::sync::atomic::Ordering::Relaxed)),
        );
        out.sort_unstable();
        len <= self.slots.len()
    }

    /// Whether anything was logged since the last drain.
    pub(crate) fn is_empty(&self) -> bool {
        self.len.load(std::sync::atomic::Ordering::Relaxed) == 0
    }

    /// Forget what was logged (a step whose breaks nobody reads).
    pub(crate) fn clear(&mut self) {
        *self.len.get_mut() = 0;
    }
}

impl Clone for BreakLog {
    /// An empty log of the same capacity: a log is scratch, never state.
    fn clone(&self) -> BreakLog {
        BreakLog::with_capacity(self.slots.len())
    }
}

impl std::fmt::Debug for BreakLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "BreakLog({} slots)", self.slots.len())
    }
}

/// Breaks a step the log holds: a few thousand, or a fiftieth of the bonds (a snap through a
/// whole section breaks some thousands within a few steps).
fn break_log_capacity(bonds: usize) -> usize {
    (bonds / 50).max(4096)
}

impl Bonds {
    /// Fresh bonds (no history, no force) with these pairs and constants, made with E0
    /// `young_modulus` (each constant's K_n0 must be Ā·E0/d0 by [`normal_stiffness`]).
    pub fn new(pairs: Vec<[u32; 2]>, constants: Vec<BondConstants>, young_modulus: f64) -> Bonds {
        let nb = pairs.len();
        Bonds {
            pairs,
            constants,
            young_modulus,
            state: vec![BondState::default(); nb],
            force: vec![DVec3::ZERO; nb],
            torque_unit: vec![DVec3::ZERO; nb],
            couple: Vec::new(),
            history: Vec::new(),
            breaks: BreakLog::with_capacity(break_log_capacity(nb)),
        }
    }

    /// Give the bonds to `law`: a registered law's history from the spheres as they are now
    /// (the bonds' creation) and its couples; none for the paper's law.
    pub(crate) fn take_law(&mut self, law: &BondLaw, p: &Particles) {
        if law.is_paper() {
            self.history = Vec::new();
            self.couple = Vec::new();
            return;
        }
        self.history = self
            .pairs
            .iter()
            .map(|&[i, j]| law.history_at_creation(&bodies(p, i as usize, j as usize)))
            .collect();
        self.couple = vec![DVec3::ZERO; self.len()];
    }

    /// Evaluate the bonds `range` by a registered law, bond by bond in parallel (each bond's
    /// result its own: the same bits on any thread count).
    pub(crate) fn evaluate_registered(
        &mut self,
        p: &Particles,
        contact: &LawParams,
        law: &BondLaw,
        dt: f64,
        step: u64,
        range: std::ops::Range<usize>,
    ) {
        let step = u32::try_from(step).unwrap_or(u32::MAX);
        let Bonds {
            pairs,
            constants,
            young_modulus,
            state,
            force,
            torque_unit,
            couple,
            history,
            breaks,
        } = self;
        let (young, breaks, base) = (*young_modulus, &*breaks, range.start);
        state[range.clone()]
            .par_iter_mut()
            .zip(force[range.clone()].par_iter_mut())
            .zip(torque_unit[range.clone()].par_iter_mut())
            .zip(couple[range].par_iter_mut())
            .enumerate()
            .for_each(|(k, (((s, f), t), c))| {
                let b = base + k;
                let [i, j] = pairs[b];
                let (i, j) = (i as usize, j as usize);
                let m = pair_motion(p, i, j, dt);
                let increment = PairIncrement {
                    n: m.n,
                    d: m.d,
                    normal_vel: m.normal_vel,
                    shear_increment: m.shear_increment,
                    twist: m.twist,
                };
                let g = constants[b].geom(young);
                let was = s.status;
                let loads = law.evaluate(
                    contact,
                    &g,
                    &bodies(p, i, j),
                    &increment,
                    &history[b],
                    s,
                    dt,
                );
                if s.status != was {
                    s.broken_step = step;
                    breaks.push(b);
                }
                // The two torques as the gather takes them: a moment arm's share by radius
                // and the couple the rest.
                let unit = (loads.torque_on_i + loads.torque_on_j) * m.inv_radius_sum;
                *f = loads.force_on_i;
                *t = unit;
                *c = loads.torque_on_i - p.radius[i] * unit;
            });
    }

    /// A log for bonds read back from a checkpoint, which saves none (scratch).
    pub(crate) fn ensure_break_log(&mut self) {
        if self.breaks.slots.is_empty() {
            self.breaks = BreakLog::with_capacity(break_log_capacity(self.len()));
        }
    }

    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// E0 the stiffnesses were made with [Pa].
    pub fn young_modulus(&self) -> f64 {
        self.young_modulus
    }

    /// Bond `b`'s constants as the law takes them (Eqs. 17, 21, 27–30).
    #[inline]
    pub fn geom(&self, b: usize) -> BondGeom {
        self.constants[b].geom(self.young_modulus)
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

    /// Shift each bond's compressive envelope by the compaction it has now (d0 − d, if
    /// positive): Fig. 10 measured from the present state (`HydrostaticStage::ShiftedEnvelope`).
    pub(crate) fn shift_envelopes(&mut self, p: &Particles) {
        for (b, s) in self.state.iter_mut().enumerate() {
            let [i, j] = self.pairs[b];
            let d = p.pos[i as usize].distance(p.pos[j as usize]);
            s.envelope_shift = (self.constants[b].d0 - d).max(0.0);
        }
    }

    /// Evaluate every bond once (§5–§8) into the per-bond buffers; `step` is the number of
    /// the step being taken (the breaking step of the bonds that break in it). Four or eight
    /// bonds at a time in vector lanes with `kernel` ([`super::simd`]), the same bits as the
    /// scalar law; `kernel` must be one the CPU has ([`BondKernel::available`]).
    #[cfg(test)]
    pub(crate) fn evaluate(
        &mut self,
        p: &Particles,
        law: &LawParams,
        dt: f64,
        step: u64,
        kernel: BondKernel,
    ) {
        let all = 0..self.len();
        self.evaluate_part(p, law, dt, step, kernel, all, &[]);
    }

    /// [`Bonds::evaluate`] for the bonds `range` and `extras` only (a rank's of a distributed
    /// world): each bond's result does not depend on which others are evaluated beside it.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn evaluate_part(
        &mut self,
        p: &Particles,
        law: &LawParams,
        dt: f64,
        step: u64,
        kernel: BondKernel,
        range: std::ops::Range<usize>,
        extras: &[u32],
    ) {
        let step = u32::try_from(step).unwrap_or(u32::MAX);
        let shear_ratio = law.shear_ratio();
        let Bonds {
            pairs,
            constants,
            young_modulus,
            state,
            force,
            torque_unit: tq,
            breaks,
            ..
        } = self;
        let young = *young_modulus;
        let breaks = &*breaks;
        let scalar = |b: usize, s: &mut BondState, f: &mut DVec3, t: &mut DVec3| {
            let g = constants[b].geom(young);
            if scalar_bond(p, law, shear_ratio, dt, step, pairs[b], &g, s, f, t) {
                breaks.push(b);
            }
        };
        debug_assert!(kernel.available());
        #[cfg(target_arch = "x86_64")]
        match kernel {
            BondKernel::Avx2 => {
                use super::simd::avx2;
                // SAFETY (here and in the lanes): the caller asks only for a kernel the CPU
                // has.
                let lanes = unsafe { avx2::LawLanes::new(law, shear_ratio, young) };
                let four = |b: usize, s: &mut [_], f: &mut [_], t: &mut [_]| unsafe {
                    avx2::bonds(p, &pairs[b..], &constants[b..], s, f, t, &lanes, dt)
                };
                lanes_pass::<4>(p, pairs, range, state, force, tq, four, &scalar);
                extra_pass(extras, state, force, tq, scalar);
                return;
            }
            BondKernel::Avx512 => {
                use super::simd::avx512;
                // SAFETY: as for AVX2.
                let lanes = unsafe { avx512::LawLanes::new(law, shear_ratio, young) };
                let eight = |b: usize, s: &mut [_], f: &mut [_], t: &mut [_]| unsafe {
                    avx512::bonds(p, &pairs[b..], &constants[b..], s, f, t, &lanes, dt)
                };
                lanes_pass::<8>(p, pairs, range, state, force, tq, eight, &scalar);
                extra_pass(extras, state, force, tq, scalar);
                return;
            }
            BondKernel::Scalar => {}
        }
        let base = range.start;
        state[range.clone()]
            .par_iter_mut()
            .zip(force[range.clone()].par_iter_mut())
            .zip(tq[range].par_iter_mut())
            .enumerate()
            .for_each(|(k, ((s, f), t))| scalar(base + k, s, f, t));
        extra_pass(extras, state, force, tq, scalar);
    }
}

/// What a registered law reads of the spheres `i` and `j`.
#[inline]
fn bodies(p: &Particles, i: usize, j: usize) -> PairBodies {
    PairBodies {
        pos: [p.pos[i], p.pos[j]],
        vel: [p.vel[i], p.vel[j]],
        omega: [p.omega[i], p.omega[j]],
        orientation: [p.orientation_of(i), p.orientation_of(j)],
        radius: [p.radius[i], p.radius[j]],
        mass: [p.mass[i], p.mass[j]],
    }
}

/// The bonds `extras` by the scalar law (a rank's bonds to lower ranks' spheres: few).
fn extra_pass(
    extras: &[u32],
    state: &mut [BondState],
    force: &mut [DVec3],
    tq: &mut [DVec3],
    scalar: impl Fn(usize, &mut BondState, &mut DVec3, &mut DVec3),
) {
    for &b in extras {
        let b = b as usize;
        scalar(b, &mut state[b], &mut force[b], &mut tq[b]);
    }
}

/// The vector pass over chunks of [`BOND_CHUNK`] bonds: `N` bonds at a time through `lanes`
/// (given the first bond's index and the chunk's slices from it; it returns a bit per lane the
/// scalar law must redo), the rest of a chunk by `scalar`. Chunks are fixed, so the result
/// does not depend on the thread count.
#[cfg(target_arch = "x86_64")]
#[allow(clippy::too_many_arguments)]
fn lanes_pass<const N: usize>(
    p: &Particles,
    pairs: &[[u32; 2]],
    range: std::ops::Range<usize>,
    state: &mut [BondState],
    force: &mut [DVec3],
    tq: &mut [DVec3],
    lanes: impl Fn(usize, &mut [BondState], &mut [DVec3], &mut [DVec3]) -> u32 + Sync,
    scalar: &(impl Fn(usize, &mut BondState, &mut DVec3, &mut DVec3) + Sync),
) {
    const { assert!(BOND_CHUNK.is_multiple_of(N)) };
    let first = range.start;
    state[range.clone()]
        .par_chunks_mut(BOND_CHUNK)
        .zip(force[range.clone()].par_chunks_mut(BOND_CHUNK))
        .zip(tq[range].par_chunks_mut(BOND_CHUNK))
        .enumerate()
        .for_each(|(c, ((s, f), t))| {
            let base = first + c * BOND_CHUNK;
            let mut k = 0;
            while k + N <= s.len() {
                let b = base + k;
                if b + PREFETCH_BONDS + N <= pairs.len() {
                    for q in &pairs[b + PREFETCH_BONDS..b + PREFETCH_BONDS + N] {
                        super::simd::prefetch_partner(p, q[1] as usize);
                    }
                }
                let rare = lanes(b, &mut s[k..k + N], &mut f[k..k + N], &mut t[k..k + N]);
                for l in 0..N {
                    if rare & (1 << l) != 0 {
                        scalar(b + l, &mut s[k + l], &mut f[k + l], &mut t[k + l]);
                    }
                }
                k += N;
            }
            for l in k..s.len() {
                scalar(base + l, &mut s[l], &mut f[l], &mut t[l]);
            }
        });
}

/// Bonds per chunk of the vector pass (a multiple of every kernel's lanes).
const BOND_CHUNK: usize = 512;

/// How many bonds ahead the vector pass asks for a pair's second sphere.
/// A hint only: the partners' rows are read at random in a Morton-ordered array, and a
/// million-sphere packing does not fit the cache (measured in docs/speed.md).
const PREFETCH_BONDS: usize = 32;

/// One bond's step by the scalar law: its pair's motion, the stored spring turned onto the
/// new contact plane, the law, the force and torque unit. Returns whether the bond broke.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn scalar_bond(
    p: &Particles,
    law: &LawParams,
    shear_ratio: f64,
    dt: f64,
    step: u32,
    pair: [u32; 2],
    g: &BondGeom,
    s: &mut BondState,
    f: &mut DVec3,
    t: &mut DVec3,
) -> bool {
    let [i, j] = pair;
    let m = pair_motion(p, i as usize, j as usize, dt);
    let mut st = *s;
    st.shear_disp = rotate_onto_plane(st.shear_disp, m.n, m.twist);
    let kin = BondKinematics {
        normal_disp: m.d - g.d0,
        normal_vel: m.normal_vel,
        shear_increment: m.shear_increment,
    };
    let (out, mut next) = bond_law_with_shear_ratio(law, shear_ratio, g, &st, &kin);
    let broke = next.status != st.status;
    if broke {
        next.broken_step = step;
    }
    *s = next;
    let total = out.normal_total() * m.n + out.shear;
    *f = total;
    *t = torque_unit(&m, total);
    broke
}

/// CSR adjacency of a sorted pair list: for each particle its pair indices in pair order (which
/// is also partner order), each as `index << 1 | side` (side 1: the particle is the pair's
/// second), so a gather knows the force's sign without reading the pair.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Adjacency {
    start: Vec<u32>,
    entries: Vec<u32>,
}

impl Adjacency {
    /// The adjacency of `pairs` (sorted by (i, j)) over `n` particles.
    pub fn of_pairs(n: usize, pairs: &[[u32; 2]]) -> Adjacency {
        let mut start = vec![0u32; n + 1];
        for &[i, j] in pairs {
            start[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
        }
        for k in 0..n {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut entries = vec![0u32; 2 * pairs.len()];
        for (b, &[i, j]) in pairs.iter().enumerate() {
            entries[fill[i as usize] as usize] = (b as u32) << 1;
            fill[i as usize] += 1;
            entries[fill[j as usize] as usize] = ((b as u32) << 1) | 1;
            fill[j as usize] += 1;
        }
        Adjacency { start, entries }
    }

    /// Whether it was made (a default one, which a rank drops to, holds no particle).
    pub fn is_built(&self) -> bool {
        !self.start.is_empty()
    }

    /// How many entries it holds: two a pair.
    pub fn entry_count(&self) -> usize {
        self.entries.len()
    }

    /// `p`'s entries, `pair << 1 | side`.
    #[inline]
    pub fn entries(&self, p: usize) -> &[u32] {
        &self.entries[self.start[p] as usize..self.start[p + 1] as usize]
    }

    /// The pairs of `p` (indices into the pair list), in partner order.
    pub fn pairs_of(&self, p: usize) -> impl ExactSizeIterator<Item = usize> + '_ {
        self.entries(p).iter().map(|&e| (e >> 1) as usize)
    }

    /// Whether `i` and `j` form one of the pairs.
    pub fn connects(&self, pairs: &[[u32; 2]], i: usize, j: usize) -> bool {
        self.entries(i)
            .binary_search_by(|&e| {
                let [a, c] = pairs[(e >> 1) as usize];
                let partner = if a as usize == i { c } else { a };
                partner.cmp(&(j as u32))
            })
            .is_ok()
    }

    /// Add the forces and torques of `p`'s pairs on `p` (radius `r`) to `f` and `t`, in
    /// partner order: the sum is the same on any thread.
    #[inline(always)]
    pub(crate) fn gather(
        &self,
        p: usize,
        r: f64,
        force: &[DVec3],
        tq: &[DVec3],
        f: &mut DVec3,
        t: &mut DVec3,
    ) {
        if self.start.is_empty() {
            return;
        }
        for &e in self.entries(p) {
            let b = (e >> 1) as usize;
            // The second particle of a pair takes −F: the sign bit flipped, no branch (the
            // sides alternate per particle and mispredict). f + (−F) is f − F, bit for bit.
            let flip = u64::from(e & 1) << 63;
            let fb = force[b];
            *f += DVec3::new(
                f64::from_bits(fb.x.to_bits() ^ flip),
                f64::from_bits(fb.y.to_bits() ^ flip),
                f64::from_bits(fb.z.to_bits() ^ flip),
            );
            *t += r * tq[b];
        }
    }

    /// Add the couples of `p`'s pairs on `p` to `t` (+ on a pair's first sphere, − on its
    /// second), in partner order; nothing when `couple` is empty.
    #[inline(always)]
    pub(crate) fn gather_couples(&self, p: usize, couple: &[DVec3], t: &mut DVec3) {
        if couple.is_empty() || self.start.is_empty() {
            return;
        }
        for &e in self.entries(p) {
            let c = couple[(e >> 1) as usize];
            if e & 1 == 0 {
                *t += c;
            } else {
                *t -= c;
            }
        }
    }

    /// Bytes held (capacity).
    pub(crate) fn memory_bytes(&self) -> usize {
        (self.start.capacity() + self.entries.capacity()) * std::mem::size_of::<u32>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// `n` bonds between random spheres, each a little off its rest length (both ways, inside
    /// the elastic lines), with a small shear spring in its contact plane and small motions:
    /// the common case the lanes are for.
    fn elastic_bonds(n: usize, seed: u64) -> (Particles, Bonds, LawParams) {
        let law = *crate::input::default_specimen().law();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let r = 1e-3;
        let mut pos = Vec::new();
        let mut pairs = Vec::new();
        let mut constants = Vec::new();
        let mut shear = Vec::new();
        for b in 0..n {
            let a = DVec3::new(rng.random(), rng.random(), rng.random()) * 0.1;
            let dir = DVec3::new(rng.random(), rng.random(), rng.random())
                .map(|c| c - 0.5)
                .normalize();
            let d = 2.0 * r;
            pos.push(a);
            pos.push(a + dir * d);
            pairs.push([2 * b as u32, 2 * b as u32 + 1]);
            // |u_n| ≤ 2·10⁻⁵ d0: under σ_t·d0/E0 (1.2·10⁻⁴, cement) and LCS1·d0/E0.
            let d0 = d * (1.0 + 2e-5 * (2.0 * rng.random::<f64>() - 1.0));
            constants.push(BondConstants {
                d0,
                area: std::f64::consts::PI * r * r,
                cn: 1e-3,
            });
            let side = dir.any_orthonormal_vector();
            shear.push(side * (1e-9 * rng.random::<f64>()));
        }
        let m = pos.len();
        let mut p = Particles::new(pos, vec![r; m], vec![false; m], 2000.0);
        for i in 0..m {
            p.vel[i] = DVec3::new(rng.random(), rng.random(), rng.random()) * 1e-3;
            p.omega[i] = DVec3::new(rng.random(), rng.random(), rng.random());
        }
        let mut bonds = Bonds::new(pairs, constants, law.young_modulus);
        for (s, u) in bonds.state.iter_mut().zip(shear) {
            s.shear_disp = u;
        }
        (p, bonds, law)
    }

    #[test]
    fn every_kernel_gives_the_scalar_bits_on_elastic_bonds() {
        // 1,003 bonds: two chunks and a tail that is not a multiple of any kernel's lanes.
        let (p, fresh, law) = elastic_bonds(1003, 7);
        let dt = 1e-7;
        let mut scalar = fresh.clone();
        scalar.evaluate(&p, &law, dt, 1, BondKernel::Scalar);
        assert!(scalar.state.iter().all(|s| s.status == BondStatus::Intact));
        for kernel in BondKernel::available_ones() {
            let mut b = fresh.clone();
            b.evaluate(&p, &law, dt, 1, kernel);
            let bits = |v: &DVec3| v.to_array().map(f64::to_bits);
            for k in 0..b.len() {
                assert_eq!(
                    bits(&b.force[k]),
                    bits(&scalar.force[k]),
                    "{kernel} bond {k}"
                );
                assert_eq!(
                    bits(&b.torque_unit[k]),
                    bits(&scalar.torque_unit[k]),
                    "{kernel} bond {k}"
                );
                assert_eq!(
                    bits(&b.state[k].shear_disp),
                    bits(&scalar.state[k].shear_disp),
                    "{kernel} bond {k}"
                );
                assert_eq!(b.state[k], scalar.state[k], "{kernel} bond {k}");
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_lanes_take_every_elastic_bond() {
        // If the lanes sent these bonds back to the scalar law, the bit comparison above
        // would hold trivially: count the lanes that take the common path.
        let (p, fresh, law) = elastic_bonds(256, 11);
        let dt = 1e-7;
        let shear_ratio = law.shear_ratio();
        let young = law.young_modulus;
        for kernel in BondKernel::available_ones() {
            let mut b = fresh.clone();
            let n = kernel.lanes();
            let mut rare = 0;
            for k in (0..256).step_by(n) {
                let Bonds {
                    pairs,
                    constants,
                    state,
                    force,
                    torque_unit,
                    ..
                } = &mut b;
                let (s, f, t) = (
                    &mut state[k..k + n],
                    &mut force[k..k + n],
                    &mut torque_unit[k..k + n],
                );
                // SAFETY: the kernel is one this CPU has; the slices hold `n` bonds.
                let bits = unsafe {
                    match kernel {
                        BondKernel::Scalar => 0,
                        BondKernel::Avx2 => {
                            let l =
                                super::super::simd::avx2::LawLanes::new(&law, shear_ratio, young);
                            super::super::simd::avx2::bonds(
                                &p,
                                &pairs[k..],
                                &constants[k..],
                                s,
                                f,
                                t,
                                &l,
                                dt,
                            )
                        }
                        BondKernel::Avx512 => {
                            let l =
                                super::super::simd::avx512::LawLanes::new(&law, shear_ratio, young);
                            super::super::simd::avx512::bonds(
                                &p,
                                &pairs[k..],
                                &constants[k..],
                                s,
                                f,
                                t,
                                &l,
                                dt,
                            )
                        }
                    }
                };
                rare += bits.count_ones();
            }
            assert_eq!(
                rare, 0,
                "{kernel}: {rare} of 256 elastic bonds left to the scalar law"
            );
        }
    }

    #[test]
    fn a_bond_to_a_sphere_that_does_not_exist_panics_in_every_kernel() {
        // The lanes read the spheres' rows unchecked after one check a group: a broken pair
        // list must still stop the pass, as indexing would, never read outside the arrays.
        let (p, mut bonds, law) = elastic_bonds(16, 5);
        bonds.pairs[3][1] = 10_000;
        for kernel in BondKernel::available_ones() {
            let mut b = bonds.clone();
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                b.evaluate(&p, &law, 1e-7, 1, kernel)
            }));
            assert!(r.is_err(), "{kernel} went on with sphere 10,000 of 32");
        }
    }
}
