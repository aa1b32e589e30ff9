//! Where along its loading axis a specimen broke: the measure of a fracture pattern (issue 27).
//!
//! A rock mechanician reads a UCS cylinder crushed across its width in one slab as a different
//! failure from an inclined shear band, a cone or axial splits through the specimen: the slab
//! holds nearly all the broken bonds in a fraction of the height, the others spread them over
//! it. [`damage_profile`] says how much: the share of the broken bonds inside the densest slab
//! a third of the height thick (`damage_localisation`, 1/3 for damage spread evenly, near 1 for
//! a crushed slab or a crack across the axis), and the share in each tenth of the height.
//! [`damage_plane`] says which way the damage lies: the tilt of the plane fitted through the
//! broken bonds as a height over the cross-section, 0° for a slab across the axis, an inclined
//! shear band's angle; with the share of the heights it explains.

use crate::solver::EndView;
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
pub fn broken_heights(specimen: &EndView, axis: DVec3) -> Vec<f64> {
    let Some((lo, hi)) = axial_extent(specimen, axis) else {
        return Vec::new();
    };
    let length = hi - lo;
    broken_midpoints(specimen)
        .into_iter()
        .map(|mid| (mid.dot(axis) - lo) / length)
        .collect()
}

/// The specimen's extent along `axis` as made: the lowest and highest sphere surfaces of the
/// initial positions; `None` for an empty world or no extent.
pub fn axial_extent(specimen: &EndView, axis: DVec3) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (x, r) in specimen.initial_pos.iter().zip(specimen.radius) {
        let z = x.dot(axis);
        lo = lo.min(z - r);
        hi = hi.max(z + r);
    }
    (hi - lo > 0.0).then_some((lo, hi))
}

/// The plane the broken bonds lie in, as a height over the cross-section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DamagePlane {
    /// The plane's angle from the cross-section [°]: the height h = a + b·x + c·y (x, y across
    /// the axis) fitted to the broken bonds' midpoints by least squares, atan |(b, c)|. 0° a
    /// slab, cone pair or barrel (symmetric about the axis), an inclined shear band's angle
    /// (Fig. 17). An axial split reads as damage spread over the height (`localisation` near
    /// 1/3), not as a tilt: a height fitted over a vertical plane is undetermined.
    pub tilt_deg: f64,
    /// The share of the heights' variance the plane explains, 0 to 1: near 1 for a thin
    /// inclined band, near 0 for a slab across the axis or symmetric damage.
    pub fit: f64,
}

/// The plane of the damage at `points` (the broken bonds' midpoints) against `axis`; `None`
/// below [`MIN_BROKEN`] points or when they span no cross-section.
pub fn damage_plane(points: &[DVec3], axis: DVec3) -> Option<DamagePlane> {
    if points.len() < MIN_BROKEN {
        return None;
    }
    let axis = axis.normalize();
    // Two directions across the axis.
    let e1 = axis.any_orthonormal_vector();
    let e2 = axis.cross(e1);
    let n = points.len() as f64;
    let coords: Vec<[f64; 3]> = points
        .iter()
        .map(|p| [p.dot(e1), p.dot(e2), p.dot(axis)])
        .collect();
    let mean = coords.iter().fold([0.0; 3], |m, c| {
        [m[0] + c[0] / n, m[1] + c[1] / n, m[2] + c[2] / n]
    });
    let (mut sxx, mut sxy, mut syy, mut sxh, mut syh, mut shh) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for c in &coords {
        let (x, y, h) = (c[0] - mean[0], c[1] - mean[1], c[2] - mean[2]);
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
        sxh += x * h;
        syh += y * h;
        shh += h * h;
    }
    let det = sxx * syy - sxy * sxy;
    if det <= 0.0 || shh <= 0.0 {
        return None;
    }
    // The normal equations of h = a + b·x + c·y.
    let b = (syy * sxh - sxy * syh) / det;
    let c = (sxx * syh - sxy * sxh) / det;
    let explained = b * sxh + c * syh;
    Some(DamagePlane {
        tilt_deg: b.hypot(c).atan().to_degrees(),
        fit: (explained / shh).clamp(0.0, 1.0),
    })
}

/// The broken bonds' midpoints in `specimen`, on the spheres' initial positions.
pub fn broken_midpoints(specimen: &EndView) -> Vec<DVec3> {
    let x0 = specimen.initial_pos;
    specimen
        .broken_pairs()
        .map(|[i, j]| 0.5 * (x0[i as usize] + x0[j as usize]))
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

    #[test]
    fn a_slab_is_flat_across_the_axis_and_a_band_tilts() {
        // Points on a grid in a thin layer: across the axis, then turned by 30° about x.
        let layer: Vec<DVec3> = (0..20)
            .flat_map(|a| (0..20).flat_map(move |b| (0..2).map(move |c| (a, b, c))))
            .map(|(a, b, c)| DVec3::new(a as f64, b as f64, 0.1 * c as f64))
            .collect();
        let flat = damage_plane(&layer, DVec3::Z).unwrap();
        assert!(flat.tilt_deg < 1e-6 && flat.fit < 1e-9, "{flat:?}");
        let turn = glam::DQuat::from_rotation_x(30f64.to_radians());
        let band: Vec<DVec3> = layer.iter().map(|&p| turn * p).collect();
        let tilted = damage_plane(&band, DVec3::Z).unwrap();
        // A layer 0.1 thick over 19 wide: the plane explains nearly all of the heights.
        assert!((tilted.tilt_deg - 30.0).abs() < 0.1, "{tilted:?}");
        assert!(tilted.fit > 0.99, "{tilted:?}");
    }
}
