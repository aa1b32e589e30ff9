//! Eight bonds in 512-bit lanes; masks are AVX-512 mask registers (a bit a lane). The
//! operands are loaded as rows and transposed (no gather instruction: its cost varies with
//! the microcode's mitigations, the loads' does not).

use std::arch::x86_64::*;

const LANES: usize = 8;
type V = __m512d;
type M = __mmask8;

#[inline]
#[target_feature(enable = "avx512f")]
fn splat(v: f64) -> V {
    _mm512_set1_pd(v)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn add(a: V, b: V) -> V {
    _mm512_add_pd(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn sub(a: V, b: V) -> V {
    _mm512_sub_pd(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn mul(a: V, b: V) -> V {
    _mm512_mul_pd(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn div(a: V, b: V) -> V {
    _mm512_div_pd(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn sqrt(a: V) -> V {
    _mm512_sqrt_pd(a)
}
/// The sign bit flipped (as the scalar `-x`; 0 − x would give +0 for x = +0).
#[inline]
#[target_feature(enable = "avx512f")]
fn neg(a: V) -> V {
    _mm512_castsi512_pd(_mm512_xor_si512(
        _mm512_castpd_si512(a),
        _mm512_set1_epi64(i64::MIN),
    ))
}
#[inline]
#[target_feature(enable = "avx512f")]
fn le(a: V, b: V) -> M {
    _mm512_cmp_pd_mask::<_CMP_LE_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn lt(a: V, b: V) -> M {
    _mm512_cmp_pd_mask::<_CMP_LT_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn ge(a: V, b: V) -> M {
    _mm512_cmp_pd_mask::<_CMP_GE_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn gt(a: V, b: V) -> M {
    _mm512_cmp_pd_mask::<_CMP_GT_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn eq(a: V, b: V) -> M {
    _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(a, b)
}
#[inline]
fn and(a: M, b: M) -> M {
    a & b
}
#[inline]
fn or(a: M, b: M) -> M {
    a | b
}
/// `mask ? a : b` lane by lane.
#[inline]
#[target_feature(enable = "avx512f")]
fn select(mask: M, a: V, b: V) -> V {
    _mm512_mask_blend_pd(mask, b, a)
}
/// `mask ? a : b` of two masks.
#[inline]
fn select_mask(mask: M, a: M, b: M) -> M {
    (mask & a) | (!mask & b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn abs(a: V) -> V {
    _mm512_abs_pd(a)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn lanes(a: V) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    // SAFETY: `out` holds eight f64.
    unsafe { _mm512_storeu_pd(out.as_mut_ptr(), a) };
    out
}
#[inline]
fn mask_bits(m: M) -> u32 {
    u32::from(m)
}

/// Eight rows of four (bonds 0–7) into four columns of eight: row k beside row k + 4
/// in one register, then the AVX2 transpose's unpacks in each 256-bit half and one
/// two-source permute a column.
#[inline]
#[target_feature(enable = "avx512f")]
fn transpose8(r: [__m256d; 8]) -> [V; 4] {
    let z: [V; 4] =
        std::array::from_fn(|k| _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(r[k]), r[k + 4]));
    let t0 = _mm512_unpacklo_pd(z[0], z[1]);
    let t1 = _mm512_unpackhi_pd(z[0], z[1]);
    let t2 = _mm512_unpacklo_pd(z[2], z[3]);
    let t3 = _mm512_unpackhi_pd(z[2], z[3]);
    let low = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    let high = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    [
        _mm512_permutex2var_pd(t0, low, t2),
        _mm512_permutex2var_pd(t1, low, t3),
        _mm512_permutex2var_pd(t0, high, t2),
        _mm512_permutex2var_pd(t1, high, t3),
    ]
}

#[inline]
#[target_feature(enable = "avx512f")]
fn load(a: &[f64; LANES]) -> V {
    // SAFETY: `a` holds eight f64.
    unsafe { _mm512_loadu_pd(a.as_ptr()) }
}

/// Eight rows (x, y, z, w) into four columns of eight lanes.
#[inline]
#[target_feature(enable = "avx512f")]
fn columns(row: impl Fn(usize) -> __m256d) -> [V; 4] {
    transpose8(std::array::from_fn(row))
}

/// Every lane written, one by one.
#[inline]
#[target_feature(enable = "avx512f")]
fn store_all(
    sd: V3,
    _plastic: V,
    total: V3,
    torque: V3,
    state: &mut [BondState; LANES],
    force: &mut [DVec3; LANES],
    tq: &mut [DVec3; LANES],
) {
    store_some(ALL_LANES, sd, total, torque, state, force, tq);
}

lane_law!("avx512f");
