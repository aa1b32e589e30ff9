//! The bond pass four bonds at a time in AVX2 lanes (x86-64 with AVX2, chosen at run time; a
//! scalar pass everywhere else and on request).
//!
//! The lanes take the common case of a step: an intact, undamaged bond below its strengths
//! (elastic in compression under LCS1, elastic in tension under σ_t, shear under Eq. 42's
//! strength) whose stored shear spring turns by the series of `rotate_onto_plane`. A lane
//! that is anything else (damaged, broken, yielding, breaking, a large turn, the coupled
//! criterion in tension, the persistent reading on a yielded bond) is done again by the scalar
//! law, so every bond gets exactly the scalar pass's arithmetic: the lanes evaluate the same
//! IEEE operations (add, subtract, multiply, divide, square root; nothing fused) in the same
//! order, which gives the same bits. `tests/solver.rs` runs a breaking specimen both ways and
//! compares positions bit for bit.

use std::sync::atomic::{AtomicU8, Ordering};

/// 0: not decided yet, 1: vector lanes, 2: scalar.
static KERNEL: AtomicU8 = AtomicU8::new(0);

/// Whether the bond pass uses the vector lanes: the CPU has AVX2 and neither
/// [`use_vector_kernels`]`(false)` nor `DEMLAB_SCALAR=1` asked for the scalar pass.
pub fn vector_kernels() -> bool {
    match KERNEL.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => {
            let on = detected() && std::env::var_os("DEMLAB_SCALAR").is_none_or(|v| v != "1");
            KERNEL.store(if on { 1 } else { 2 }, Ordering::Relaxed);
            on
        }
    }
}

/// Choose the vector lanes (where the CPU has them) or the scalar pass for every bond pass
/// from now on; returns whether the lanes are in use.
pub fn use_vector_kernels(on: bool) -> bool {
    let on = on && detected();
    KERNEL.store(if on { 1 } else { 2 }, Ordering::Relaxed);
    on
}

fn detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Ask for sphere `j`'s rows (position, velocity, spin, radius) to be brought to the cache
/// before the vector pass reads them: a hint, no effect on any value (the bits stay the
/// scalar pass's).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn prefetch_partner(p: &crate::solver::particles::Particles, j: usize) {
    use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
    let rows = [
        p.pos.as_ptr().wrapping_add(j).cast::<i8>(),
        p.vel.as_ptr().wrapping_add(j).cast::<i8>(),
        p.omega.as_ptr().wrapping_add(j).cast::<i8>(),
        p.radius.as_ptr().wrapping_add(j).cast::<i8>(),
    ];
    for row in rows {
        // SAFETY: a prefetch reads nothing the program sees and never faults, whatever the
        // address; SSE is part of every x86-64.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(row) };
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    use crate::model::{BondState, BondStatus, FailureCriterion, LawParams, PlasticShear};
    use crate::solver::bonds::BondConstants;
    use crate::solver::particles::Particles;
    use glam::DVec3;
    use std::arch::x86_64::*;

    type V = __m256d;

    /// Three vectors of four lanes: x, y, z.
    #[derive(Clone, Copy)]
    struct V3 {
        x: V,
        y: V,
        z: V,
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn splat(v: f64) -> V {
        _mm256_set1_pd(v)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn add(a: V, b: V) -> V {
        _mm256_add_pd(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn sub(a: V, b: V) -> V {
        _mm256_sub_pd(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn mul(a: V, b: V) -> V {
        _mm256_mul_pd(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn div(a: V, b: V) -> V {
        _mm256_div_pd(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn sqrt(a: V) -> V {
        _mm256_sqrt_pd(a)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn neg(a: V) -> V {
        _mm256_xor_pd(a, _mm256_set1_pd(-0.0))
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn le(a: V, b: V) -> V {
        _mm256_cmp_pd::<_CMP_LE_OQ>(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn lt(a: V, b: V) -> V {
        _mm256_cmp_pd::<_CMP_LT_OQ>(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn ge(a: V, b: V) -> V {
        _mm256_cmp_pd::<_CMP_GE_OQ>(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn gt(a: V, b: V) -> V {
        _mm256_cmp_pd::<_CMP_GT_OQ>(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn eq(a: V, b: V) -> V {
        _mm256_cmp_pd::<_CMP_EQ_OQ>(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn and(a: V, b: V) -> V {
        _mm256_and_pd(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn or(a: V, b: V) -> V {
        _mm256_or_pd(a, b)
    }
    /// `mask ? a : b` lane by lane.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn select(mask: V, a: V, b: V) -> V {
        _mm256_blendv_pd(b, a, mask)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn abs(a: V) -> V {
        _mm256_andnot_pd(_mm256_set1_pd(-0.0), a)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn lanes(a: V) -> [f64; 4] {
        let mut out = [0.0; 4];
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), a) };
        out
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn mask_bits(m: V) -> i32 {
        _mm256_movemask_pd(m)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn load(a: &[f64; 4]) -> V {
        unsafe { _mm256_loadu_pd(a.as_ptr()) }
    }

    /// The first 32 bytes of a `repr(C)` struct of f64s as a row.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn row<T>(x: &T) -> V {
        const { assert!(std::mem::size_of::<T>() >= 32) };
        // SAFETY: T is at least 32 bytes; the bytes read are its first four f64 fields.
        unsafe { _mm256_loadu_pd(x as *const T as *const f64) }
    }

    /// Three f64 and a zero lane from a 24-byte `repr(C)` record (a `DVec3`, a bond's
    /// constants), reading exactly its 24 bytes.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn xyz<T: Three>(v: &T) -> V {
        const { assert!(std::mem::size_of::<T>() == 24) };
        let p = v as *const T as *const f64;
        // SAFETY: T is three f64 in `repr(C)` order; the mask leaves the fourth lane unread.
        unsafe { _mm256_maskload_pd(p, _mm256_set_epi64x(0, -1, -1, -1)) }
    }

    /// Records that are three f64 laid out in order.
    trait Three {}
    impl Three for DVec3 {}
    impl Three for BondConstants {}

    /// Four rows into four columns.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn transpose(r0: V, r1: V, r2: V, r3: V) -> [V; 4] {
        let t0 = _mm256_unpacklo_pd(r0, r1);
        let t1 = _mm256_unpackhi_pd(r0, r1);
        let t2 = _mm256_unpacklo_pd(r2, r3);
        let t3 = _mm256_unpackhi_pd(r2, r3);
        [
            _mm256_permute2f128_pd::<0x20>(t0, t2),
            _mm256_permute2f128_pd::<0x20>(t1, t3),
            _mm256_permute2f128_pd::<0x31>(t0, t2),
            _mm256_permute2f128_pd::<0x31>(t1, t3),
        ]
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn vsub(a: V3, b: V3) -> V3 {
        V3 {
            x: sub(a.x, b.x),
            y: sub(a.y, b.y),
            z: sub(a.z, b.z),
        }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn vadd(a: V3, b: V3) -> V3 {
        V3 {
            x: add(a.x, b.x),
            y: add(a.y, b.y),
            z: add(a.z, b.z),
        }
    }
    /// `v * s` (glam: each component times the scalar).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn scale(v: V3, s: V) -> V3 {
        V3 {
            x: mul(v.x, s),
            y: mul(v.y, s),
            z: mul(v.z, s),
        }
    }
    /// glam's dot: (x·x') + (y·y') + (z·z'), left to right.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn dot(a: V3, b: V3) -> V {
        add(add(mul(a.x, b.x), mul(a.y, b.y)), mul(a.z, b.z))
    }
    /// glam's cross: (y·z' − y'·z, z·x' − z'·x, x·y' − x'·y).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn cross(a: V3, b: V3) -> V3 {
        V3 {
            x: sub(mul(a.y, b.z), mul(b.y, a.z)),
            y: sub(mul(a.z, b.x), mul(b.z, a.x)),
            z: sub(mul(a.x, b.y), mul(b.x, a.y)),
        }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn vselect(m: V, a: V3, b: V3) -> V3 {
        V3 {
            x: select(m, a.x, b.x),
            y: select(m, a.y, b.y),
            z: select(m, a.z, b.z),
        }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn out3(v: V3) -> [DVec3; 4] {
        let (x, y, z) = (lanes(v.x), lanes(v.y), lanes(v.z));
        [0, 1, 2, 3].map(|k| DVec3::new(x[k], y[k], z[k]))
    }

    /// What the lanes need of the law, hoisted out of the pass.
    pub(crate) struct LawLanes {
        shear_ratio: V,
        /// E0 of the bonds' stiffnesses (K_n0 = Ā·E0/d0 is derived in the lanes).
        young: V,
        lcs1: V,
        tensile: V,
        tau: V,
        mu1: V,
        coupled: bool,
        persistent: bool,
    }

    impl LawLanes {
        pub(crate) fn new(law: &LawParams, shear_ratio: f64, young_modulus: f64) -> LawLanes {
            // SAFETY: only built where `vector_kernels()` found AVX2.
            unsafe { LawLanes::new_avx2(law, shear_ratio, young_modulus) }
        }

        #[target_feature(enable = "avx2")]
        fn new_avx2(law: &LawParams, shear_ratio: f64, young_modulus: f64) -> LawLanes {
            LawLanes {
                shear_ratio: splat(shear_ratio),
                young: splat(young_modulus),
                lcs1: splat(law.limit_compressive_stress[0]),
                tensile: splat(law.tensile_strength),
                tau: splat(law.shear_strength),
                mu1: splat(law.static_friction),
                coupled: law.failure_criterion == FailureCriterion::Coupled,
                persistent: law.plastic_shear == PlasticShear::Persistent,
            }
        }
    }

    /// Four bonds `base..base + 4` of a chunk: the lanes that take the common path are
    /// written (state's shear spring, force, torque unit); returns a bit per lane that must be
    /// done by the scalar law instead.
    ///
    /// # Safety
    /// The CPU must have AVX2 (`vector_kernels()`).
    #[allow(clippy::too_many_arguments)]
    #[target_feature(enable = "avx2")]
    pub(crate) unsafe fn four_bonds(
        p: &Particles,
        pairs: &[[u32; 2]; 4],
        constants: &[BondConstants],
        state: &mut [BondState],
        force: &mut [DVec3],
        tq: &mut [DVec3],
        law: &LawLanes,
        dt: f64,
    ) -> i32 {
        let mut eligible = 0i32;
        let mut gather = |k: usize| {
            let s = &state[k];
            let ok = s.status == BondStatus::Intact
                && s.damage_normal == 0.0
                && s.damage_shear == 0.0
                && !(law.persistent && s.plastic_compaction > 0.0);
            if ok {
                eligible |= 1 << k;
            }
        };
        for k in 0..4 {
            gather(k);
        }
        if eligible == 0 {
            return 0b1111;
        }
        // Gather the lanes' operands: each bond's constants and history as 32-byte rows, each
        // particle's vectors as (x, y, z, 0) rows, transposed four by four into lanes.
        let (ii, jj) = (pairs.map(|q| q[0] as usize), pairs.map(|q| q[1] as usize));
        let geo = transpose(
            xyz(&constants[0]),
            xyz(&constants[1]),
            xyz(&constants[2]),
            xyz(&constants[3]),
        );
        let (d0, area, cn) = (geo[0], geo[1], geo[2]);
        // K_n0 = Ā·E0/d0 as `normal_stiffness` computes it (the same bits).
        let kn = div(mul(area, law.young), d0);
        let hist = transpose(
            row(&state[0]),
            row(&state[1]),
            row(&state[2]),
            row(&state[3]),
        );
        let u = V3 {
            x: hist[0],
            y: hist[1],
            z: hist[2],
        };
        let plastic = hist[3];
        let shift = load(&[0, 1, 2, 3].map(|k| state[k].envelope_shift));
        let vec3 = |v: &[DVec3], idx: [usize; 4]| {
            let t = transpose(
                xyz(&v[idx[0]]),
                xyz(&v[idx[1]]),
                xyz(&v[idx[2]]),
                xyz(&v[idx[3]]),
            );
            V3 {
                x: t[0],
                y: t[1],
                z: t[2],
            }
        };
        let (pi, pj) = (vec3(&p.pos, ii), vec3(&p.pos, jj));
        let (vi, vj) = (vec3(&p.vel, ii), vec3(&p.vel, jj));
        let (wi, wj) = (vec3(&p.omega, ii), vec3(&p.omega, jj));
        let ri = load(&ii.map(|i| p.radius[i]));
        let rj = load(&jj.map(|j| p.radius[j]));
        let dtv = splat(dt);
        let (zero, one, half) = (splat(0.0), splat(1.0), splat(0.5));

        // pair_motion (Eqs. 26, 34b at mid-step).
        let dx = vsub(pj, pi);
        let d = sqrt(dot(dx, dx));
        let n = scale(dx, div(one, d));
        let inv_rs = div(one, add(ri, rj));
        let dv = vsub(vj, vi);
        let mid = vsub(dx, scale(scale(dv, half), dtv));
        let arm_i = scale(mid, mul(ri, inv_rs));
        let arm_j = vsub(mid, arm_i);
        let rel = vsub(vsub(dv, cross(wj, arm_j)), cross(wi, arm_i));
        let q = div(dot(rel, mid), dot(mid, mid));
        let inc = scale(vsub(rel, scale(mid, q)), dtv);
        let shear_increment = vsub(inc, scale(n, dot(inc, n)));
        let normal_vel = dot(dv, n);
        let twist = mul(mul(half, dot(vadd(wi, wj), n)), dtv);

        // rotate_onto_plane, the series branches.
        let len2 = dot(u, u);
        let along = dot(u, n);
        let projected = vsub(u, scale(n, along));
        let plen2 = dot(projected, projected);
        let x = div(mul(along, along), plen2);
        let series = add(one, mul(mul(half, x), sub(one, mul(splat(0.25), x))));
        let v = scale(projected, series);
        let t2 = mul(twist, twist);
        let s = mul(
            twist,
            sub(
                one,
                mul(div(t2, splat(6.0)), sub(one, div(t2, splat(20.0)))),
            ),
        );
        let c = sub(one, mul(mul(half, t2), sub(one, div(t2, splat(12.0)))));
        let ncv = cross(n, v);
        let turned = vadd(scale(v, c), scale(ncv, s));
        let untwisted = eq(twist, zero);
        let rotated = vselect(eq(len2, zero), u, vselect(untwisted, v, turned));
        let rot_ok = or(
            eq(len2, zero),
            and(
                and(gt(plen2, zero), lt(x, splat(1e-5))),
                or(untwisted, lt(abs(twist), splat(1e-3))),
            ),
        );

        // The normal law's elastic lines (§7, §8).
        let delta = neg(sub(d, d0));
        let delta_e = sub(delta, plastic);
        let compressed = ge(delta_e, zero);
        let trial = mul(kn, delta_e);
        let limit = add(mul(law.lcs1, area), mul(kn, shift));
        let opening = neg(delta_e);
        let comp_ok = le(trial, limit);
        let tens_ok = le(mul(kn, opening), mul(law.tensile, area));
        let normal_ok = select(compressed, comp_ok, tens_ok);
        let fnorm = select(compressed, neg(trial), mul(kn, opening));

        // Shear (Eqs. 35–36, 42): the spring with the step's increment, below its strength.
        let ks = mul(kn, law.shear_ratio);
        let sd = vadd(rotated, shear_increment);
        let cohesion = mul(law.tau, area);
        let in_compression = le(fnorm, zero);
        let strength = select(
            in_compression,
            add(cohesion, mul(law.mu1, neg(fnorm))),
            cohesion,
        );
        let trial2 = mul(mul(ks, ks), dot(sd, sd));
        let mut shear_ok = and(gt(strength, zero), le(trial2, mul(strength, strength)));
        if law.coupled {
            shear_ok = and(shear_ok, in_compression);
        }
        let shear = scale(sd, ks);
        let viscous = mul(cn, normal_vel);
        let total = vadd(scale(n, add(fnorm, viscous)), shear);
        let torque = scale(cross(n, total), mul(d, inv_rs));

        let fast = eligible & mask_bits(and(and(rot_ok, normal_ok), shear_ok));
        let (sd, total, torque) = (out3(sd), out3(total), out3(torque));
        for k in 0..4 {
            if fast & (1 << k) != 0 {
                state[k].shear_disp = sd[k];
                force[k] = total[k];
                tq[k] = torque[k];
            }
        }
        !fast & 0b1111
    }
}
