//! Where along its loading axis a specimen broke: the measure of a fracture pattern (issue 27).
//!
//! A rock mechanician reads a UCS cylinder crushed across its width in one slab as a different
//! failure from an inclined shear band, a cone or axial splits through the specimen: the slab
//! holds nearly all the broken bonds in a fraction of the height, the others spread them over
//! it. [`damage_profile`] says how much: the share of the broken bonds inside the densest slab
//! a third of the height thick (`damage_localisation`, 1/3 for damage spread evenly, near 1 for
//! a crushed slab or a crack across the axis), and the share in each tenth of the height.

use crate::solver::World;
use glam::DVec3;

/// Fewer broken bonds than this make no pattern.
const MIN_BROKEN: usize = 10;

/// How the broken bonds of a specimen lie along its axis.
#[derive(Clone, Debug, PartialEq)]
pub struct DamageProfile {
    /// The share of the broken bonds in each tenth of the height, bottom to top.
    pub tenths: [f64; 10],
    /// The largest share of the broken bonds inside any slab a third of the height thick,
    /// 1/3 to 1.
    pub localisation: f64,
    /// The centre of that slab, as a fraction of the height.
    pub band_centre: f64,
    pub broken: usize,
}

/// The profile of broken bonds at `heights`, fractions of the specimen's height (clamped into
/// [0, 1]); `None` below [`MIN_BROKEN`] bonds.
pub fn damage_profile(heights: &[f64]) -> Option<DamageProfile> {
    if heights.len() < MIN_BROKEN {
        return None;
    }
    let mut h: Vec<f64> = heights.iter().map(|x| x.clamp(0.0, 1.0)).collect();
    h.sort_by(f64::total_cmp);
    let n = h.len() as f64;
    let mut tenths = [0.0; 10];
    for x in &h {
        tenths[((x * 10.0) as usize).min(9)] += 1.0 / n;
    }
    // The densest slab [s, s + 1/3]: some optimal slab starts at a broken bond's height, or
    // at 2/3 where the slab meets the top (slide any other up until one of the two holds).
    let third = 1.0 / 3.0;
    let (mut best, mut start) = (0usize, 0.0);
    for &x in &h {
        let s = x.min(2.0 * third);
        let lo = h.partition_point(|&y| y < s);
        let hi = h.partition_point(|&y| y <= s + third);
        if hi - lo > best {
            (best, start) = (hi - lo, s);
        }
    }
    Some(DamageProfile {
        tenths,
        localisation: best as f64 / n,
        band_centre: start + 0.5 * third,
        broken: h.len(),
    })
}

/// The heights of the broken bonds of `world` along `axis`, fractions of the specimen's initial
/// extent along it: each bond at the midpoint of its spheres' *initial* positions, so the
/// pattern is read on the specimen as it was made, however the platens moved it.
pub fn broken_heights(world: &World, axis: DVec3) -> Vec<f64> {
    let p = world.particles();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (x, r) in p.initial_pos.iter().zip(&p.radius) {
        let z = x.dot(axis);
        lo = lo.min(z - r);
        hi = hi.max(z + r);
    }
    let length = hi - lo;
    if length.is_nan() || length <= 0.0 {
        return Vec::new();
    }
    let b = world.bonds();
    b.pairs
        .iter()
        .zip(&b.state)
        .filter(|(_, s)| s.status.is_broken())
        .map(|(&[i, j], _)| {
            let mid = 0.5 * (p.initial_pos[i as usize] + p.initial_pos[j as usize]);
            (mid.dot(axis) - lo) / length
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_damage_is_a_third_and_a_slab_is_all() {
        let even: Vec<f64> = (0..3000).map(|k| (k as f64 + 0.5) / 3000.0).collect();
        let p = damage_profile(&even).unwrap();
        assert!(
            (p.localisation - 1.0 / 3.0).abs() < 1e-3,
            "{}",
            p.localisation
        );
        assert!(p.tenths.iter().all(|t| (t - 0.1).abs() < 1e-9));
        // Everything between 0.6 and 0.8: one slab holds it all, centred over it.
        let slab: Vec<f64> = (0..100).map(|k| 0.6 + 0.2 * k as f64 / 99.0).collect();
        let p = damage_profile(&slab).unwrap();
        assert_eq!(p.localisation, 1.0);
        assert!(
            p.band_centre > 0.6 && p.band_centre < 0.8,
            "{}",
            p.band_centre
        );
        assert!((p.tenths[6] + p.tenths[7] - 1.0).abs() < 0.02);
    }

    #[test]
    fn the_slab_may_end_at_the_top_and_a_few_bonds_make_no_pattern() {
        let top: Vec<f64> = (0..50).map(|k| 1.0 - 0.01 * k as f64 / 49.0).collect();
        let p = damage_profile(&top).unwrap();
        assert_eq!(p.localisation, 1.0);
        assert!((p.band_centre - 5.0 / 6.0).abs() < 1e-12);
        assert_eq!(damage_profile(&[0.5; 9]), None);
        // Two thirds in the bottom slab, one third spread over the rest.
        let mut two: Vec<f64> = (0..200).map(|k| 0.3 * k as f64 / 199.0).collect();
        two.extend((0..100).map(|k| 0.4 + 0.6 * k as f64 / 99.0));
        let p = damage_profile(&two).unwrap();
        assert!((p.localisation - 0.7).abs() < 0.05, "{}", p.localisation);
    }
}
