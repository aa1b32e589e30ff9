//! What kind of band a cylinder broke in: where along the axis it shortened, where its bonds
//! compacted plastically, and where across the section its bonds broke (issue 27).
//!
//! [`damage_profile`](super::damage_profile) says that the damage sits in one slab; these say
//! what the slab is. A *compaction band* (a slab across the axis that takes the shortening by
//! crushing, as porous rock forms under Fig. 10's nearly flat hardening branches) carries the
//! axial strain and the plastic compaction of Eqs. 52–53 in the same tenths as the broken bonds,
//! its damage evenly across the section. A shear band or a pair of cones breaks the section's
//! rim first at the ends and reaches the axis only between them; an axial split runs through
//! the axis over the height.

use crate::solver::EndView;
use glam::DVec3;

/// Tenths of the height: the resolution of every profile here and of `damage_by_tenth`.
pub const TENTHS: usize = 10;

/// The compressive axial strain of each of `bins` equal slabs of `[lo, hi]`: the least-squares
/// slope of `displacement` (along the axis) against `height` (both in metres, `height` on the
/// specimen as made) over the points in the slab, negated so that shortening is positive.
/// `None` for a slab with fewer than three points or no spread of heights. A slab's strain read
/// this way does not depend on the slab's rigid motion, only on how its points close up.
pub fn local_axial_strain(
    height: &[f64],
    displacement: &[f64],
    (lo, hi): (f64, f64),
    bins: usize,
) -> Vec<Option<f64>> {
    let length = hi - lo;
    // n, Σz, Σu, Σzz, Σzu per slab.
    let mut sums = vec![[0.0f64; 5]; bins];
    if length.is_nan() || length <= 0.0 || bins == 0 {
        return vec![None; bins];
    }
    for (&z, &u) in height.iter().zip(displacement) {
        let k = (((z - lo) / length * bins as f64).max(0.0) as usize).min(bins - 1);
        let s = &mut sums[k];
        s[0] += 1.0;
        s[1] += z;
        s[2] += u;
        s[3] += z * z;
        s[4] += z * u;
    }
    sums.iter()
        .map(|&[n, sz, su, szz, szu]| {
            if n < 3.0 {
                return None;
            }
            let var = szz - sz * sz / n;
            (var > 0.0).then(|| -(szu - sz * su / n) / var)
        })
        .collect()
}

/// Where along the axis and across the section a cylinder shortened, compacted and broke.
#[derive(Clone, Debug, PartialEq)]
pub struct BandProfile {
    /// The compressive axial strain of each tenth of the height, bottom to top, from the
    /// spheres' displacements ([`local_axial_strain`]) [-].
    /// `None` for a tenth without three spheres at distinct heights.
    pub axial_strain: [Option<f64>; TENTHS],
    /// The lateral strain of each tenth, extension positive: the least-squares ε in u_r = ε·r
    /// over the tenth's spheres (u_r their radial displacement, r their initial distance from
    /// the axis). A compaction band shortens with little of it; a crushed, dilating zone
    /// (splitting, spalling) bulges.
    pub lateral_strain: [Option<f64>; TENTHS],
    /// The mean plastic compaction δ_p/d0 of the bonds (broken or not) whose midpoints lie in
    /// each tenth (Eqs. 52–53: what Fig. 10's envelope left as permanent set) [-].
    pub plastic_compaction: [f64; TENTHS],
    /// The share of the broken bonds inside the inner half of the cross-section's area
    /// (r < R/√2): 0.5 for damage spread evenly across the section, 1/√2 ≈ 0.71 for a split
    /// through the axis, near 0 for damage at the rim only (spalling, the flanks of a cone).
    pub core_share: Option<f64>,
    /// The same share for the broken bonds of each tenth; `None` for a tenth with under ten.
    pub core_share_by_tenth: [Option<f64>; TENTHS],
    /// The volumetric strain of the tenth with the most broken bonds, dilation positive
    /// (2·lateral − axial): above 0 a band that bulges as it breaks (a crush band, splitting),
    /// below 0 one that compacts (a compaction band). `None` under ten broken bonds.
    pub band_dilation: Option<f64>,
}

/// The band profile of `specimen` along `axis`, on the spheres' initial positions (the
/// specimen as made, so the bins do not follow the platens); `None` for an empty world.
pub fn band_profile(specimen: &EndView, axis: DVec3) -> Option<BandProfile> {
    let axis = axis.normalize();
    let p = specimen;
    if p.initial_pos.is_empty() {
        return None;
    }
    let n = p.initial_pos.len() as f64;
    let centre = p.initial_pos.iter().fold(DVec3::ZERO, |c, &x| c + x / n);
    let across = |x: DVec3| {
        let d = x - centre;
        (d - d.dot(axis) * axis).length()
    };
    let (lo, hi) = super::localisation::axial_extent(specimen, axis)?;
    let radius = p
        .initial_pos
        .iter()
        .zip(p.radius)
        .fold(0.0f64, |m, (&x, &r)| m.max(across(x) + r));
    let length = hi - lo;
    let tenth = |z: f64| ((((z - lo) / length) * TENTHS as f64) as usize).min(TENTHS - 1);

    // The strain of a tenth from the spheres whose centres lie in it, on the bonds' bins.
    let (heights, displacements): (Vec<f64>, Vec<f64>) = p
        .initial_pos
        .iter()
        .zip(p.pos)
        .map(|(&x0, &x)| (x0.dot(axis), (x - x0).dot(axis)))
        .unzip();
    let strain = local_axial_strain(&heights, &displacements, (lo, hi), TENTHS);
    // Σ u_r·r and Σ r² per tenth.
    let mut radial = [[0.0f64; 2]; TENTHS];
    for (&x0, &x) in p.initial_pos.iter().zip(p.pos) {
        let d0 = x0 - centre;
        let r0 = d0 - d0.dot(axis) * axis;
        let r = r0.length();
        if r > 0.0 {
            let u_r = (x - x0).dot(r0 / r);
            let t = &mut radial[tenth(x0.dot(axis))];
            t[0] += u_r * r;
            t[1] += r * r;
        }
    }
    let lateral_strain = radial.map(|[ur, rr]| (rr > 0.0).then(|| ur / rr));
    let axial_strain: [Option<f64>; TENTHS] = strain.try_into().ok()?;

    let mid = |k: usize| {
        let [i, j] = p.pairs[k];
        0.5 * (p.initial_pos[i as usize] + p.initial_pos[j as usize])
    };
    let (mut compaction, mut count) = ([0.0; TENTHS], [0usize; TENTHS]);
    // The bonds that compacted alone, in the bond list's order: the others add zeros.
    for (&k, &c) in p.compacted.iter().zip(p.compaction) {
        compaction[tenth(mid(k as usize).dot(axis))] += c;
    }
    let (mut core, mut broken) = ([0usize; TENTHS], [0usize; TENTHS]);
    for k in 0..p.pairs.len() {
        let mid = mid(k);
        let t = tenth(mid.dot(axis));
        count[t] += 1;
        if p.status[k].is_broken() {
            broken[t] += 1;
            if across(mid) < radius * std::f64::consts::FRAC_1_SQRT_2 {
                core[t] += 1;
            }
        }
    }
    let mut plastic_compaction = [0.0; TENTHS];
    let mut core_share_by_tenth = [None; TENTHS];
    for t in 0..TENTHS {
        if count[t] > 0 {
            plastic_compaction[t] = compaction[t] / count[t] as f64;
        }
        if broken[t] >= 10 {
            core_share_by_tenth[t] = Some(core[t] as f64 / broken[t] as f64);
        }
    }
    let worst = (0..TENTHS).max_by_key(|&t| (broken[t], std::cmp::Reverse(t)));
    let band_dilation = worst
        .filter(|&t| broken[t] >= 10)
        .and_then(|t| Some(2.0 * lateral_strain[t]? - axial_strain[t]?));
    let all_broken: usize = broken.iter().sum();
    let core_share =
        (all_broken >= 10).then(|| core.iter().sum::<usize>() as f64 / all_broken as f64);
    Some(BandProfile {
        axial_strain,
        lateral_strain,
        plastic_compaction,
        core_share,
        core_share_by_tenth,
        band_dilation,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_strain_reads_alike_in_every_slab_and_a_band_only_in_its_own() {
        // 1 % shortening of a 0.05 m column sampled at 1,000 heights, moved 3 mm rigidly.
        let z: Vec<f64> = (0..1000).map(|k| 0.05 * k as f64 / 999.0).collect();
        let uniform: Vec<f64> = z.iter().map(|z| 0.003 - 0.01 * z).collect();
        for s in local_axial_strain(&z, &uniform, (0.0, 0.05), 10) {
            assert!((s.unwrap() - 0.01).abs() < 1e-12, "{s:?}");
        }
        // All the shortening (0.5 mm) inside the seventh tenth, the rest rigid.
        let band: Vec<f64> = z
            .iter()
            .map(|&z| -0.5e-3 * ((z - 0.030) / 0.005).clamp(0.0, 1.0))
            .collect();
        let s = local_axial_strain(&z, &band, (0.0, 0.05), 10);
        assert!((s[6].unwrap() - 0.1).abs() < 1e-9, "{s:?}");
        for (k, v) in s.iter().enumerate().filter(|(k, _)| *k != 6) {
            assert!(v.unwrap().abs() < 1e-9, "tenth {k}: {v:?}");
        }
    }

    #[test]
    fn too_few_points_give_no_strain() {
        let s = local_axial_strain(&[0.0, 1.0], &[0.0, 0.0], (0.0, 1.0), 2);
        assert_eq!(s, vec![None, None]);
        // Five points at one height: no slope to fit.
        assert_eq!(
            local_axial_strain(&[0.5; 5], &[0.0; 5], (0.0, 1.0), 3),
            vec![None; 3]
        );
    }
}
