//! Four bonds in 256-bit lanes; masks are lanes of all ones or all zeros.

use std::arch::x86_64::*;

const LANES: usize = 4;
type V = __m256d;
type M = __m256d;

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
fn le(a: V, b: V) -> M {
    _mm256_cmp_pd::<_CMP_LE_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx2")]
fn lt(a: V, b: V) -> M {
    _mm256_cmp_pd::<_CMP_LT_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx2")]
fn ge(a: V, b: V) -> M {
    _mm256_cmp_pd::<_CMP_GE_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx2")]
fn gt(a: V, b: V) -> M {
    _mm256_cmp_pd::<_CMP_GT_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx2")]
fn eq(a: V, b: V) -> M {
    _mm256_cmp_pd::<_CMP_EQ_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx2")]
fn and(a: M, b: M) -> M {
    _mm256_and_pd(a, b)
}
#[inline]
#[target_feature(enable = "avx2")]
fn or(a: M, b: M) -> M {
    _mm256_or_pd(a, b)
}
/// `mask ? a : b` lane by lane.
#[inline]
#[target_feature(enable = "avx2")]
fn select(mask: M, a: V, b: V) -> V {
    _mm256_blendv_pd(b, a, mask)
}
/// `mask ? a : b` of two masks.
#[inline]
#[target_feature(enable = "avx2")]
fn select_mask(mask: M, a: M, b: M) -> M {
    _mm256_blendv_pd(b, a, mask)
}
#[inline]
#[target_feature(enable = "avx2")]
fn abs(a: V) -> V {
    _mm256_andnot_pd(_mm256_set1_pd(-0.0), a)
}
#[inline]
#[target_feature(enable = "avx2")]
fn lanes(a: V) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    // SAFETY: `out` holds four f64.
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), a) };
    out
}
#[inline]
#[target_feature(enable = "avx2")]
fn mask_bits(m: M) -> u32 {
    _mm256_movemask_pd(m) as u32
}
#[inline]
#[target_feature(enable = "avx2")]
fn load(a: &[f64; LANES]) -> V {
    // SAFETY: `a` holds four f64.
    unsafe { _mm256_loadu_pd(a.as_ptr()) }
}

/// The first 32 bytes of a `repr(C)` struct of f64s as a row.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn row<T>(x: &T) -> V {
    const { assert!(std::mem::size_of::<T>() >= 32) };
    // SAFETY: T is at least 32 bytes; the bytes read are its first four f64 fields.
    unsafe { _mm256_loadu_pd(x as *const T as *const f64) }
}

/// Three f64 and a zero lane from a 24-byte `repr(C)` record (a `DVec3`, a bond's
/// constants), reading exactly its 24 bytes.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn xyz<T: Three>(v: &T) -> V {
    const { assert!(std::mem::size_of::<T>() == 24) };
    let p = v as *const T as *const f64;
    // SAFETY: T is three f64 in `repr(C)` order; the mask leaves the fourth lane unread.
    unsafe { _mm256_maskload_pd(p, _mm256_set_epi64x(0, -1, -1, -1)) }
}

/// Records that are three f64 laid out in order.
pub(super) trait Three {}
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

/// Four rows (x, y, z, w) into four columns of four lanes.
#[inline]
#[target_feature(enable = "avx2")]
fn columns(row: impl Fn(usize) -> __m256d) -> [V; 4] {
    transpose(row(0), row(1), row(2), row(3))
}

/// Every lane written as rows: the shear spring with the (unchanged) plastic compaction as
/// the history's first 32 bytes, force and torque unit as 24-byte records (a 32-byte row
/// whose fourth lane the next row overwrites, the last one masked).
#[inline]
#[target_feature(enable = "avx2")]
fn store_all(
    sd: V3,
    plastic: V,
    total: V3,
    torque: V3,
    state: &mut [BondState; LANES],
    force: &mut [DVec3; LANES],
    tq: &mut [DVec3; LANES],
) {
    const { assert!(std::mem::size_of::<BondState>() >= 32) };
    let h = transpose(sd.x, sd.y, sd.z, plastic);
    for (k, row) in h.into_iter().enumerate() {
        // SAFETY: `BondState` is `repr(C)` with u_s and δ_p first, as `row` reads it.
        unsafe { _mm256_storeu_pd(&mut state[k] as *mut BondState as *mut f64, row) };
    }
    let zero = _mm256_setzero_pd();
    for (v, out) in [(total, &mut *force), (torque, &mut *tq)] {
        let rows = transpose(v.x, v.y, v.z, zero);
        let base = out.as_mut_ptr() as *mut f64;
        // SAFETY: four `repr(C)` DVec3 are twelve f64 from `base`; rows 0–2 write 32
        // bytes in order (each fourth lane is the next record's x, written after it),
        // row 3 exactly its 24.
        unsafe {
            _mm256_storeu_pd(base, rows[0]);
            _mm256_storeu_pd(base.add(3), rows[1]);
            _mm256_storeu_pd(base.add(6), rows[2]);
            _mm256_maskstore_pd(base.add(9), _mm256_set_epi64x(0, -1, -1, -1), rows[3]);
        }
    }
}

lane_law!("avx2");
