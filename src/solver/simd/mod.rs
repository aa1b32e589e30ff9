//! The bond pass several bonds at a time in vector lanes: four in AVX2 (256-bit) lanes on
//! x86-64 where the CPU has them (chosen at run time), eight in AVX-512 (512-bit) lanes on
//! request, a scalar pass everywhere else and on request ([`BondKernel`]).
//!
//! The lanes take the common case of a step: an intact, undamaged bond below its strengths
//! (elastic in compression under LCS1, elastic in tension under σ_t, shear under Eq. 42's
//! strength) whose stored shear spring turns by the series of `rotate_onto_plane`. A lane
//! that is anything else (damaged, broken, yielding, breaking, a large turn, the coupled
//! criterion in tension, the persistent reading on a yielded bond) is done again by the scalar
//! law, so every bond gets exactly the scalar pass's arithmetic: the lanes evaluate the same
//! IEEE operations (add, subtract, multiply, divide, square root; nothing fused) in the same
//! order, which gives the same bits. Both widths run one text of the law ([`lane_law!`]) over
//! their own primitives. `tests/solver.rs` runs a breaking specimen with every kernel the CPU
//! has and compares positions bit for bit.

use std::sync::atomic::{AtomicU8, Ordering};

/// How the bond pass evaluates the law. Every kernel gives the scalar law's bits; they differ
/// in speed only.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum BondKernel {
    /// One bond at a time, on any CPU.
    Scalar,
    /// Four bonds in 256-bit lanes (x86-64 with AVX2).
    Avx2,
    /// Eight bonds in 512-bit lanes (x86-64 with AVX-512 F).
    Avx512,
}

impl BondKernel {
    /// Every kernel, narrowest first (in discriminant order, which `set_bond_kernel` stores).
    pub const ALL: [BondKernel; 3] = [BondKernel::Scalar, BondKernel::Avx2, BondKernel::Avx512];

    /// The name `DEMLAB_BOND_KERNEL` and reports use.
    pub fn key(self) -> &'static str {
        match self {
            BondKernel::Scalar => "scalar",
            BondKernel::Avx2 => "avx2",
            BondKernel::Avx512 => "avx512",
        }
    }

    pub fn parse(s: &str) -> Result<BondKernel, String> {
        BondKernel::ALL
            .into_iter()
            .find(|k| k.key() == s)
            .ok_or_else(|| format!("`{s}` is not a bond kernel (scalar, avx2 or avx512)"))
    }

    /// Bonds per instruction.
    pub fn lanes(self) -> usize {
        match self {
            BondKernel::Scalar => 1,
            BondKernel::Avx2 => 4,
            BondKernel::Avx512 => 8,
        }
    }

    /// Whether this CPU (and its operating system) can run the kernel.
    pub fn available(self) -> bool {
        match self {
            BondKernel::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            BondKernel::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            BondKernel::Avx512 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("avx512f")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The kernel a world uses unless told otherwise: AVX2 where the CPU has it, else the
    /// scalar pass. Not AVX-512 even where it exists: on the Xeon guest docs/speed.md's
    /// table was measured on, eight lanes were within 3 % of four (the pass is not bound by
    /// its arithmetic: docs/speed.md), and older Xeons lower their clock for 512-bit
    /// instructions. `DEMLAB_BOND_KERNEL=avx512` chooses it where it helps.
    pub fn preferred() -> BondKernel {
        if BondKernel::Avx2.available() {
            BondKernel::Avx2
        } else {
            BondKernel::Scalar
        }
    }

    /// The kernels this CPU has, narrowest first.
    pub fn available_ones() -> Vec<BondKernel> {
        BondKernel::ALL
            .into_iter()
            .filter(|k| k.available())
            .collect()
    }
}

impl std::fmt::Display for BondKernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.key())
    }
}

/// 0: not decided (the preferred kernel), else 1 + the kernel's discriminant, which is its
/// index in [`BondKernel::ALL`].
static KERNEL: AtomicU8 = AtomicU8::new(0);

/// The bond pass of every world that did not choose one
/// ([`crate::solver::World::set_bond_kernel`]): [`BondKernel::preferred`], unless
/// [`set_bond_kernel`] chose another.
pub fn bond_kernel() -> BondKernel {
    match KERNEL.load(Ordering::Relaxed) {
        0 => BondKernel::preferred(),
        k => BondKernel::ALL[(k - 1) as usize],
    }
}

/// Choose the bond pass of every world from now on (`DEMLAB_BOND_KERNEL` on the command
/// line); an error names the kernels this CPU has if it lacks `kernel`.
pub fn set_bond_kernel(kernel: BondKernel) -> Result<(), String> {
    if !kernel.available() {
        return Err(unavailable(kernel));
    }
    KERNEL.store(kernel as u8 + 1, Ordering::Relaxed);
    Ok(())
}

/// "this CPU cannot run the `avx512` bond kernel (it has scalar, avx2)".
pub(crate) fn unavailable(kernel: BondKernel) -> String {
    let have: Vec<&str> = BondKernel::available_ones()
        .iter()
        .map(|k| k.key())
        .collect();
    format!(
        "this CPU cannot run the `{kernel}` bond kernel (it has {})",
        have.join(", ")
    )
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

/// The law in lanes, one text for both widths. Expanded in a module that defines `LANES`, a
/// vector `V` of `LANES` f64, a mask `M`, the primitives `splat add sub mul div sqrt neg le lt
/// ge gt eq and or select abs lanes mask_bits` over them (each one IEEE instruction), and
/// `operands` (the lanes' inputs gathered from the bonds' and spheres' rows).
#[cfg(target_arch = "x86_64")]
macro_rules! lane_law {
    ($feature:literal) => {
        use crate::model::{BondState, BondStatus, FailureCriterion, LawParams, PlasticShear};
        use crate::solver::constants::BondConstants;
        use crate::solver::particles::Particles;
        use glam::DVec3;

        /// Every lane's bit.
        const ALL_LANES: u32 = (1 << LANES) - 1;

        /// Three vectors of lanes: x, y, z.
        #[derive(Clone, Copy)]
        pub(super) struct V3 {
            pub(super) x: V,
            pub(super) y: V,
            pub(super) z: V,
        }

        #[inline]
        #[target_feature(enable = $feature)]
        fn vsub(a: V3, b: V3) -> V3 {
            V3 {
                x: sub(a.x, b.x),
                y: sub(a.y, b.y),
                z: sub(a.z, b.z),
            }
        }
        #[inline]
        #[target_feature(enable = $feature)]
        fn vadd(a: V3, b: V3) -> V3 {
            V3 {
                x: add(a.x, b.x),
                y: add(a.y, b.y),
                z: add(a.z, b.z),
            }
        }
        /// `v * s` (glam: each component times the scalar).
        #[inline]
        #[target_feature(enable = $feature)]
        fn scale(v: V3, s: V) -> V3 {
            V3 {
                x: mul(v.x, s),
                y: mul(v.y, s),
                z: mul(v.z, s),
            }
        }
        /// glam's dot: (x·x') + (y·y') + (z·z'), left to right.
        #[inline]
        #[target_feature(enable = $feature)]
        fn dot(a: V3, b: V3) -> V {
            add(add(mul(a.x, b.x), mul(a.y, b.y)), mul(a.z, b.z))
        }
        /// glam's cross: (y·z' − y'·z, z·x' − z'·x, x·y' − x'·y).
        #[inline]
        #[target_feature(enable = $feature)]
        fn cross(a: V3, b: V3) -> V3 {
            V3 {
                x: sub(mul(a.y, b.z), mul(b.y, a.z)),
                y: sub(mul(a.z, b.x), mul(b.z, a.x)),
                z: sub(mul(a.x, b.y), mul(b.x, a.y)),
            }
        }
        #[inline]
        #[target_feature(enable = $feature)]
        fn vselect(m: M, a: V3, b: V3) -> V3 {
            V3 {
                x: select(m, a.x, b.x),
                y: select(m, a.y, b.y),
                z: select(m, a.z, b.z),
            }
        }
        #[inline]
        #[target_feature(enable = $feature)]
        fn out3(v: V3) -> [DVec3; LANES] {
            let (x, y, z) = (lanes(v.x), lanes(v.y), lanes(v.z));
            std::array::from_fn(|k| DVec3::new(x[k], y[k], z[k]))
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
            /// # Safety
            /// The CPU must have this module's kernel ([`super::BondKernel::available`]).
            pub(crate) unsafe fn new(
                law: &LawParams,
                shear_ratio: f64,
                young_modulus: f64,
            ) -> LawLanes {
                // SAFETY: the caller found the features.
                unsafe { LawLanes::new_in_lanes(law, shear_ratio, young_modulus) }
            }

            #[target_feature(enable = $feature)]
            fn new_in_lanes(law: &LawParams, shear_ratio: f64, young_modulus: f64) -> LawLanes {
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

        /// The lanes' inputs: each bond's constants and history, each end's sphere.
        pub(super) struct Operands {
            pub(super) d0: V,
            pub(super) area: V,
            pub(super) cn: V,
            /// The stored shear spring u_s and the plastic compaction δ_p.
            pub(super) u: V3,
            pub(super) plastic: V,
            pub(super) shift: V,
            pub(super) pi: V3,
            pub(super) pj: V3,
            pub(super) vi: V3,
            pub(super) vj: V3,
            pub(super) wi: V3,
            pub(super) wj: V3,
            pub(super) ri: V,
            pub(super) rj: V,
        }

        /// The lanes that may take the common path: intact, undamaged, and not a yielded bond
        /// under the persistent reading.
        #[inline(always)]
        fn eligible(state: &[BondState; LANES], law: &LawLanes) -> u32 {
            let mut bits = 0;
            for (k, s) in state.iter().enumerate() {
                let ok = s.status == BondStatus::Intact
                    && s.damage_normal == 0.0
                    && s.damage_shear == 0.0
                    && !(law.persistent && s.plastic_compaction > 0.0);
                if ok {
                    bits |= 1 << k;
                }
            }
            bits
        }

        /// The group's sphere indices, checked once for all the rows read with them: the
        /// four arrays have one length and every index is below it (8 compares a group
        /// instead of 32 bounds checks). Panics, as indexing would, if a caller broke it.
        #[inline(always)]
        fn sphere_indices(
            p: &Particles,
            pairs: &[[u32; 2]; LANES],
        ) -> ([usize; LANES], [usize; LANES]) {
            let n = p.pos.len();
            assert!(
                p.vel.len() == n && p.omega.len() == n && p.radius.len() == n,
                "the particle arrays differ in length"
            );
            let ii: [usize; LANES] = std::array::from_fn(|k| pairs[k][0] as usize);
            let jj: [usize; LANES] = std::array::from_fn(|k| pairs[k][1] as usize);
            let top = ii.iter().chain(&jj).fold(0, |a, &b| a.max(b));
            assert!(top < n, "bond sphere {top} is outside the {n} particles");
            (ii, jj)
        }

        /// The group's operands: each bond's constants and history as rows (`row`, `xyz`:
        /// 32 and 24 bytes), each sphere's vectors as (x, y, z, 0) rows, turned into lanes by
        /// the module's `columns`.
        #[inline]
        #[target_feature(enable = $feature)]
        fn operands(
            p: &Particles,
            pairs: &[[u32; 2]; LANES],
            constants: &[BondConstants; LANES],
            state: &[BondState; LANES],
        ) -> Operands {
            use super::avx2::{row, xyz};
            let (ii, jj) = sphere_indices(p, pairs);
            let geo = columns(|k| xyz(&constants[k]));
            let hist = columns(|k| row(&state[k]));
            // SAFETY (every `get_unchecked`): `sphere_indices` checked the indices against
            // the arrays' common length.
            let vec3 = |v: &[DVec3], idx: [usize; LANES]| {
                let t = columns(|k| xyz(unsafe { v.get_unchecked(idx[k]) }));
                V3 {
                    x: t[0],
                    y: t[1],
                    z: t[2],
                }
            };
            let radii =
                |idx: [usize; LANES]| load(&idx.map(|i| unsafe { *p.radius.get_unchecked(i) }));
            Operands {
                d0: geo[0],
                area: geo[1],
                cn: geo[2],
                u: V3 {
                    x: hist[0],
                    y: hist[1],
                    z: hist[2],
                },
                plastic: hist[3],
                shift: load(&std::array::from_fn(|k| state[k].envelope_shift)),
                pi: vec3(&p.pos, ii),
                pj: vec3(&p.pos, jj),
                vi: vec3(&p.vel, ii),
                vj: vec3(&p.vel, jj),
                wi: vec3(&p.omega, ii),
                wj: vec3(&p.omega, jj),
                ri: radii(ii),
                rj: radii(jj),
            }
        }

        /// `LANES` bonds starting at `pairs[0]` of a chunk: the lanes that take the common path
        /// are written (state's shear spring, force, torque unit); returns a bit per lane that
        /// must be done by the scalar law instead.
        ///
        /// # Safety
        /// The CPU must have this module's kernel ([`super::BondKernel::available`]). (Every
        /// slice must hold at least `LANES` bonds; it panics if not.)
        #[allow(clippy::too_many_arguments)]
        #[target_feature(enable = $feature)]
        pub(crate) unsafe fn bonds(
            p: &Particles,
            pairs: &[[u32; 2]],
            constants: &[BondConstants],
            state: &mut [BondState],
            force: &mut [DVec3],
            tq: &mut [DVec3],
            law: &LawLanes,
            dt: f64,
        ) -> u32 {
            // Fixed-size views: one bounds check each here, none in the lanes' loads and
            // stores below.
            let pairs: &[[u32; 2]; LANES] = pairs[..LANES].try_into().expect("LANES bonds");
            let constants: &[BondConstants; LANES] =
                constants[..LANES].try_into().expect("LANES bonds");
            let state: &mut [BondState; LANES] =
                (&mut state[..LANES]).try_into().expect("LANES bonds");
            let force: &mut [DVec3; LANES] = (&mut force[..LANES]).try_into().expect("LANES bonds");
            let tq: &mut [DVec3; LANES] = (&mut tq[..LANES]).try_into().expect("LANES bonds");
            let eligible = eligible(state, law);
            if eligible == 0 {
                return ALL_LANES;
            }
            let o = operands(p, pairs, constants, state);
            let dtv = splat(dt);
            let (zero, one, half) = (splat(0.0), splat(1.0), splat(0.5));

            // pair_motion (Eqs. 26, 34b at mid-step).
            let dx = vsub(o.pj, o.pi);
            let d = sqrt(dot(dx, dx));
            let n = scale(dx, div(one, d));
            let inv_rs = div(one, add(o.ri, o.rj));
            let dv = vsub(o.vj, o.vi);
            let mid = vsub(dx, scale(scale(dv, half), dtv));
            let arm_i = scale(mid, mul(o.ri, inv_rs));
            let arm_j = vsub(mid, arm_i);
            let rel = vsub(vsub(dv, cross(o.wj, arm_j)), cross(o.wi, arm_i));
            let q = div(dot(rel, mid), dot(mid, mid));
            let inc = scale(vsub(rel, scale(mid, q)), dtv);
            let shear_increment = vsub(inc, scale(n, dot(inc, n)));
            let normal_vel = dot(dv, n);
            let twist = mul(mul(half, dot(vadd(o.wi, o.wj), n)), dtv);

            // rotate_onto_plane, the series branches.
            let u = o.u;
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

            // The normal law's elastic lines (§7, §8). K_n0 = Ā·E0/d0 as
            // `normal_stiffness` computes it (the same bits).
            let kn = div(mul(o.area, law.young), o.d0);
            let delta = neg(sub(d, o.d0));
            let delta_e = sub(delta, o.plastic);
            let compressed = ge(delta_e, zero);
            let trial = mul(kn, delta_e);
            let limit = add(mul(law.lcs1, o.area), mul(kn, o.shift));
            let opening = neg(delta_e);
            let comp_ok = le(trial, limit);
            let tens_ok = le(mul(kn, opening), mul(law.tensile, o.area));
            let normal_ok = select_mask(compressed, comp_ok, tens_ok);
            let fnorm = select(compressed, neg(trial), mul(kn, opening));

            // Shear (Eqs. 35–36, 42): the spring with the step's increment, below its strength.
            let ks = mul(kn, law.shear_ratio);
            let sd = vadd(rotated, shear_increment);
            let cohesion = mul(law.tau, o.area);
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
            let viscous = mul(o.cn, normal_vel);
            let total = vadd(scale(n, add(fnorm, viscous)), shear);
            let torque = scale(cross(n, total), mul(d, inv_rs));

            let fast = eligible & mask_bits(and(and(rot_ok, normal_ok), shear_ok));
            if fast == ALL_LANES {
                store_all(sd, o.plastic, total, torque, state, force, tq);
            } else {
                store_some(fast, sd, total, torque, state, force, tq);
            }
            !fast & ALL_LANES
        }

        /// The lanes of `fast` written one by one: the state's shear spring, force, torque unit.
        #[inline]
        #[target_feature(enable = $feature)]
        fn store_some(
            fast: u32,
            sd: V3,
            total: V3,
            torque: V3,
            state: &mut [BondState; LANES],
            force: &mut [DVec3; LANES],
            tq: &mut [DVec3; LANES],
        ) {
            let (sd, total, torque) = (out3(sd), out3(total), out3(torque));
            for k in 0..LANES {
                if fast & (1 << k) != 0 {
                    state[k].shear_disp = sd[k];
                    force[k] = total[k];
                    tq[k] = torque[k];
                }
            }
        }
    };
}

/// Four bonds in 256-bit lanes (`avx2.rs`).
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;

/// Eight bonds in 512-bit lanes (`avx512.rs`).
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512;

#[cfg(test)]
mod tests {
    use super::BondKernel;

    #[test]
    fn every_kernel_sits_at_its_discriminant_and_parses_from_its_key() {
        for (i, k) in BondKernel::ALL.into_iter().enumerate() {
            assert_eq!(k as usize, i, "{k}");
            assert_eq!(BondKernel::parse(k.key()), Ok(k));
        }
        assert!(BondKernel::parse("avx9").is_err());
        assert!(BondKernel::Scalar.available());
    }
}
