//! How the confining pressure of the cell (or the jacket) reaches the specimen: as forces on
//! the lateral skin spheres, each carrying an area of the lateral surface (§10.1.1).

use crate::input::ConfinementTransfer;
use crate::packing::Envelope;
use crate::solver::Particles;
use glam::DVec3;
use std::f64::consts::PI;

/// The lateral skin's spheres (ascending) and the area each carries the pressure on [m²]:
/// every other sphere carries none.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkinAreas {
    pub spheres: Vec<usize>,
    pub areas: Vec<f64>,
}

/// The area each skin sphere carries the pressure on, and the factor by which the raw areas
/// were scaled so that they add up to the lateral area. The skin's alone (N^(2/3) of them):
/// an array of every sphere's, zeros off the skin, was 8 MB at 10⁶ spheres on every rank as a
/// session is made, rank 0's peak on 4 ranks (issue 38).
pub fn skin_areas(
    p: &Particles,
    envelope: &Envelope,
    transfer: ConfinementTransfer,
) -> (SkinAreas, f64) {
    let spheres: Vec<usize> = (0..p.len()).filter(|&i| p.skin[i]).collect();
    // π r_i² p_c on each skin sphere (§10.1.1), scaled so that the areas add up to the lateral
    // area the pressure acts on; or each sphere's tributary area.
    let mut areas: Vec<f64> = match transfer {
        ConfinementTransfer::Voronoi => {
            skin_tributary_areas(&p.pos, &spheres, envelope.radius, envelope.height)
        }
        ConfinementTransfer::ProjectedArea => spheres
            .iter()
            .map(|&i| PI * p.radius[i] * p.radius[i])
            .collect(),
    };
    // The skin's areas in the spheres' order: the sum over every sphere's, whose other terms
    // are +0 (adding them changes no bit of a sum that has a positive term).
    let raw: f64 = areas.iter().sum();
    let factor = envelope.lateral_area() / raw;
    for a in &mut areas {
        *a *= factor;
    }
    (SkinAreas { spheres, areas }, factor)
}

/// [`skin_tributary_areas`] for every sphere: 0 off the skin.
pub fn tributary_areas(pos: &[DVec3], skin: &[bool], radius: f64, height: f64) -> Vec<f64> {
    let skin_ids: Vec<usize> = (0..pos.len()).filter(|&i| skin[i]).collect();
    let mut areas = vec![0.0; pos.len()];
    for (&i, a) in skin_ids
        .iter()
        .zip(skin_tributary_areas(pos, &skin_ids, radius, height))
    {
        areas[i] = a;
    }
    areas
}

/// Tributary area of each skin sphere on the lateral surface of a cylinder (radius `radius`,
/// height `height`, axis z through the origin): the surface, unrolled to (R·θ, z), is sampled
/// on a fine grid and every sample is given to the nearest skin sphere centre (a discrete
/// Voronoi tessellation, periodic in θ), one a skin sphere (`skin_ids`, ascending). The areas
/// add up to the lateral area to the grid's resolution.
pub fn skin_tributary_areas(
    pos: &[DVec3],
    skin_ids: &[usize],
    radius: f64,
    height: f64,
) -> Vec<f64> {
    let circumference = 2.0 * PI * radius;
    let mut areas = vec![0.0; skin_ids.len()];
    if skin_ids.is_empty() {
        return areas;
    }
    // Unrolled coordinates of the skin centres.
    let uv: Vec<(f64, f64)> = skin_ids
        .iter()
        .map(|&i| {
            let theta = pos[i].y.atan2(pos[i].x).rem_euclid(2.0 * PI);
            (theta * radius, pos[i].z)
        })
        .collect();
    // A bucket grid over the unrolled surface with about one centre per bucket.
    let nb = (skin_ids.len() as f64).sqrt().max(1.0);
    let bu = ((nb * (circumference / height).sqrt()).ceil() as usize).max(1);
    let bv = ((nb * (height / circumference).sqrt()).ceil() as usize).max(1);
    let (du, dv) = (circumference / bu as f64, height / bv as f64);
    let mut buckets = vec![Vec::new(); bu * bv];
    for (k, &(u, v)) in uv.iter().enumerate() {
        let a = ((u / du) as usize).min(bu - 1);
        let b = ((v / dv).max(0.0) as usize).min(bv - 1);
        buckets[b * bu + a].push(k);
    }
    // Samples: about 64 per skin sphere.
    let (nu, nv) = ((8 * bu).max(64), (8 * bv).max(32));
    let cell_area = circumference / nu as f64 * (height / nv as f64);
    for iv in 0..nv {
        let v = (iv as f64 + 0.5) * height / nv as f64;
        for iu in 0..nu {
            let u = (iu as f64 + 0.5) * circumference / nu as f64;
            let (a0, b0) = (
                ((u / du) as usize).min(bu - 1),
                ((v / dv) as usize).min(bv - 1),
            );
            let mut best = (f64::INFINITY, usize::MAX);
            // Search rings of buckets until the nearest found is closer than the ring.
            for ring in 0..=bu.max(bv) {
                for db in -(ring as i64)..=(ring as i64) {
                    for da in -(ring as i64)..=(ring as i64) {
                        if db.unsigned_abs().max(da.unsigned_abs()) as usize != ring {
                            continue;
                        }
                        let b = b0 as i64 + db;
                        if b < 0 || b >= bv as i64 {
                            continue;
                        }
                        let a = (a0 as i64 + da).rem_euclid(bu as i64) as usize;
                        for &k in &buckets[b as usize * bu + a] {
                            let mut dx = (uv[k].0 - u).abs();
                            dx = dx.min(circumference - dx);
                            let d2 = dx * dx + (uv[k].1 - v) * (uv[k].1 - v);
                            if d2 < best.0 || (d2 == best.0 && k < best.1) {
                                best = (d2, k);
                            }
                        }
                    }
                }
                let reach = ring as f64 * du.min(dv);
                if best.1 != usize::MAX && best.0.sqrt() <= reach {
                    break;
                }
            }
            if best.1 != usize::MAX {
                areas[best.1] += cell_area;
            }
        }
    }
    areas
}
