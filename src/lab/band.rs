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

use crate::solver::{EndView, SphereFold, World};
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
    let mut slabs = SlabFit::new((lo, hi), bins);
    for (&z, &u) in height.iter().zip(displacement) {
        slabs.add(z, u);
    }
    slabs.strains()
}

/// The sums of [`local_axial_strain`]'s fit, added a point at a time in the points' order (the
/// band reads its spheres so, with no array of their heights and displacements: 16 B a sphere).
#[derive(Clone, Debug)]
pub struct SlabFit {
    lo: f64,
    length: f64,
    /// n, Σz, Σu, Σzz, Σzu per slab.
    sums: Vec<[f64; 5]>,
}

impl SlabFit {
    pub fn new((lo, hi): (f64, f64), bins: usize) -> SlabFit {
        SlabFit {
            lo,
            length: hi - lo,
            sums: vec![[0.0; 5]; bins],
        }
    }

    /// Whether the slabs have an extent to place points in.
    fn placed(&self) -> bool {
        !(self.length.is_nan() || self.length <= 0.0 || self.sums.is_empty())
    }

    /// Add a point at `height` with `displacement` [m].
    #[inline]
    pub fn add(&mut self, z: f64, u: f64) {
        if !self.placed() {
            return;
        }
        let bins = self.sums.len();
        let k = (((z - self.lo) / self.length * bins as f64).max(0.0) as usize).min(bins - 1);
        let s = &mut self.sums[k];
        s[0] += 1.0;
        s[1] += z;
        s[2] += u;
        s[3] += z * z;
        s[4] += z * u;
    }

    /// Each slab's strain (see [`local_axial_strain`]).
    pub fn strains(&self) -> Vec<Option<f64>> {
        if !self.placed() {
            return vec![None; self.sums.len()];
        }
        self.sums
            .iter()
            .map(|&[n, sz, su, szz, szu]| {
                if n < 3.0 {
                    return None;
                }
                let var = szz - sz * sz / n;
                (var > 0.0).then(|| -(szu - sz * su / n) / var)
            })
            .collect()
    }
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

/// Where the band's tenths lie: the specimen as made (its initial positions), so the bins do
/// not follow the platens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandFrame {
    axis: DVec3,
    /// The mean initial position.
    centre: DVec3,
    /// The lowest and highest sphere surfaces along the axis
    /// ([`super::localisation::axial_extent`]).
    lo: f64,
    hi: f64,
    /// The largest distance of a sphere's surface from the axis through the centre.
    radius: f64,
}

impl BandFrame {
    fn across(&self, x: DVec3) -> f64 {
        let d = x - self.centre;
        (d - d.dot(self.axis) * self.axis).length()
    }

    fn tenth(&self, z: f64) -> usize {
        ((((z - self.lo) / (self.hi - self.lo)) * TENTHS as f64) as usize).min(TENTHS - 1)
    }
}

/// What the spheres give the band: its frame and the sums over the spheres in their order —
/// the slab fit's of the axial displacements and Σ u_r·r, Σ r² of the radial ones, by tenth.
/// Folded over the spheres ([`SphereFold`]) as one process adds them, in one process or rank
/// to rank on a distributed world that no rank holds whole ([`band_spheres`]; issue 38).
#[derive(Clone, Debug)]
pub struct BandSpheres {
    frame: BandFrame,
    slabs: SlabFit,
    radial: [[f64; 2]; TENTHS],
}

/// The band's frame as three folds over the spheres: the centre (Σ x₀/n, in order) and the
/// axial extent, then the radius about the centre.
struct CentreFold {
    axis: DVec3,
    n: f64,
    centre: DVec3,
    lo: f64,
    hi: f64,
}

impl SphereFold for CentreFold {
    fn add(&mut self, r: f64, x0: DVec3, _: DVec3) {
        self.centre += x0 / self.n;
        let z = x0.dot(self.axis);
        self.lo = self.lo.min(z - r);
        self.hi = self.hi.max(z + r);
    }
    fn write(&self, out: &mut Vec<f64>) {
        out.extend(self.centre.to_array());
        out.extend([self.lo, self.hi]);
    }
    fn read(&mut self, v: &[f64]) {
        self.centre = DVec3::new(v[0], v[1], v[2]);
        (self.lo, self.hi) = (v[3], v[4]);
    }
}

struct RadiusFold(BandFrame);

impl SphereFold for RadiusFold {
    fn add(&mut self, r: f64, x0: DVec3, _: DVec3) {
        self.0.radius = self.0.radius.max(self.0.across(x0) + r);
    }
    fn write(&self, out: &mut Vec<f64>) {
        out.push(self.0.radius);
    }
    fn read(&mut self, v: &[f64]) {
        self.0.radius = v[0];
    }
}

impl SphereFold for BandSpheres {
    fn add(&mut self, _: f64, x0: DVec3, x: DVec3) {
        let f = &self.frame;
        // The strain of a tenth from the spheres whose centres lie in it, on the bonds' bins.
        self.slabs.add(x0.dot(f.axis), (x - x0).dot(f.axis));
        let d0 = x0 - f.centre;
        let r0 = d0 - d0.dot(f.axis) * f.axis;
        let r = r0.length();
        if r > 0.0 {
            let u_r = (x - x0).dot(r0 / r);
            let t = &mut self.radial[f.tenth(x0.dot(f.axis))];
            t[0] += u_r * r;
            t[1] += r * r;
        }
    }
    fn write(&self, out: &mut Vec<f64>) {
        out.extend(self.slabs.sums.iter().flatten());
        out.extend(self.radial.iter().flatten());
    }
    fn read(&mut self, v: &[f64]) {
        let (slabs, radial) = v.split_at(5 * self.slabs.sums.len());
        for (s, v) in self.slabs.sums.iter_mut().zip(slabs.chunks_exact(5)) {
            s.copy_from_slice(v);
        }
        for (t, v) in self.radial.iter_mut().zip(radial.chunks_exact(2)) {
            t.copy_from_slice(v);
        }
    }
}

/// What a fold over every sphere runs over: a world ([`World::ordered_fold_spheres`], a
/// collective on a distributed world, whose ranks then all call it) or an end view that holds
/// the positions ([`EndView::fold_spheres`]).
#[derive(Clone, Copy)]
pub enum Spheres<'a> {
    World(&'a World),
    View(&'a EndView<'a>),
}

impl Spheres<'_> {
    fn count(&self) -> usize {
        match self {
            Spheres::World(w) => w.sphere_count(),
            Spheres::View(v) => v.radius.len(),
        }
    }

    fn fold(&self, f: &mut impl SphereFold) {
        match self {
            Spheres::World(w) => w.ordered_fold_spheres(f),
            Spheres::View(v) => v.fold_spheres(f),
        }
    }
}

/// The spheres' part of the band along `axis` ([`BandSpheres`]); `None` for no spheres or no
/// extent along the axis (alike on every rank: each fold ends the same on all).
pub fn band_spheres(spheres: Spheres, axis: DVec3) -> Option<BandSpheres> {
    let axis = axis.normalize();
    let n = spheres.count();
    if n == 0 {
        return None;
    }
    let mut extent = CentreFold {
        axis,
        n: n as f64,
        centre: DVec3::ZERO,
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };
    spheres.fold(&mut extent);
    let CentreFold { centre, lo, hi, .. } = extent;
    // No extent (or none measured: NaN), as `axial_extent` reads it.
    if hi - lo <= 0.0 || (hi - lo).is_nan() {
        return None;
    }
    let mut radius = RadiusFold(BandFrame {
        axis,
        centre,
        lo,
        hi,
        radius: 0.0,
    });
    spheres.fold(&mut radius);
    let mut band = BandSpheres {
        frame: radius.0,
        slabs: SlabFit::new((lo, hi), TENTHS),
        radial: [[0.0; 2]; TENTHS],
    };
    spheres.fold(&mut band);
    Some(band)
}

/// The band profile of `specimen` with its spheres' part `spheres` ([`band_spheres`]).
pub fn band_profile(specimen: &EndView, spheres: &BandSpheres) -> BandProfile {
    let p = specimen;
    let f = &spheres.frame;
    let (axis, radius) = (f.axis, f.radius);
    let tenth = |z: f64| f.tenth(z);
    let across = |x: DVec3| f.across(x);
    let strain = spheres.slabs.strains();
    let lateral_strain = spheres.radial.map(|[ur, rr]| (rr > 0.0).then(|| ur / rr));
    let axial_strain: [Option<f64>; TENTHS] = strain
        .try_into()
        .expect("the slab fit has a strain a tenth");

    let mid = |k: usize| {
        let [i, j] = p.pairs.get(k);
        0.5 * (p.initial_pos[i as usize] + p.initial_pos[j as usize])
    };
    let (mut compaction, mut count) = ([0.0; TENTHS], [0usize; TENTHS]);
    // The bonds that compacted alone, in the bond list's order: the others add zeros.
    for (&k, &c) in p.compacted.iter().zip(p.compaction) {
        compaction[tenth(mid(k as usize).dot(axis))] += c;
    }
    let (mut core, mut broken) = ([0usize; TENTHS], [0usize; TENTHS]);
    for ([i, j], is_broken) in p.pairs_broken() {
        let mid = 0.5 * (p.initial_pos[i as usize] + p.initial_pos[j as usize]);
        let t = tenth(mid.dot(axis));
        count[t] += 1;
        if is_broken {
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
    BandProfile {
        axial_strain,
        lateral_strain,
        plastic_compaction,
        core_share,
        core_share_by_tenth,
        band_dilation,
    }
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
