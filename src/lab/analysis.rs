//! What a test's results mean: the secant modulus and Poisson ratio of the loading curve, and
//! the bond orientation study of §9 (Fig. 11).

use super::sample::Sample;
use crate::solver::World;
use glam::DVec3;

/// One inclination bin of the bond orientation study: the interface stresses that the paper's
/// Fig. 11 plots against the angle of the contact normal (§9).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrientationBin {
    /// Bin centre: angle between the bond normal and the plane normal to the loading axis [°]
    /// (0 across the load, 90 along it).
    pub inclination_deg: f64,
    /// Bonds in the bin (intact and broken: a broken bond still carries compression).
    pub bonds: usize,
    /// Mean normal stress F_n/Ā (Eq. 20) over the bin, compression positive [MPa].
    pub normal_stress_mpa: f64,
    /// Mean shear stress |F_s|/Ā (Eq. 31) over the bin [MPa].
    pub shear_stress_mpa: f64,
}

/// Mean interface stresses of the bonds binned by inclination to the loading axis in
/// `bins` equal bins over 0–90° (the micro–macro study of §9, Fig. 11). Divided by the
/// specimen's axial stress, the normal stress of the bins near 90° is the paper's ratio
/// r = σ_nc/σ_a, which it found to be 0.55–0.65 in its UCS and triaxial tests on cement.
/// Summed in bond order on one thread: the same for any thread count.
pub fn orientation_study(world: &World, axis: DVec3, bins: usize) -> Vec<OrientationBin> {
    let bins = bins.max(1);
    let width = 90.0 / bins as f64;
    let mut out: Vec<OrientationBin> = (0..bins)
        .map(|k| OrientationBin {
            inclination_deg: (k as f64 + 0.5) * width,
            ..OrientationBin::default()
        })
        .collect();
    let pos = &world.particles().pos;
    let b = world.bonds();
    for (k, &[i, j]) in b.pairs.iter().enumerate() {
        let d = pos[j as usize] - pos[i as usize];
        let len = d.length();
        if len == 0.0 {
            continue;
        }
        let n = d / len;
        let inclination = n.dot(axis).abs().min(1.0).asin().to_degrees();
        let bin = ((inclination / width) as usize).min(bins - 1);
        let f = b.force[k];
        // The force on i is f_n·n + f_s with f_n > 0 in tension (law.rs conventions).
        let normal = f.dot(n);
        let area = b.constants[k].area;
        let o = &mut out[bin];
        o.bonds += 1;
        o.normal_stress_mpa += -normal / area / 1e6;
        o.shear_stress_mpa += (f - normal * n).length() / area / 1e6;
    }
    for o in &mut out {
        if o.bonds > 0 {
            o.normal_stress_mpa /= o.bonds as f64;
            o.shear_stress_mpa /= o.bonds as f64;
        }
    }
    out
}

/// Secant modulus and Poisson ratio between 20 % and 50 % of the peak on the loading branch
/// before the peak. Returns (E [Pa], ν); None before any loading. The rigs whose curve has a
/// Young modulus ask for it (`Rig::summarise`): not a BTS (no axial stress–strain curve), nor
/// a USC: its wall holds the radial strain, so the axial curve's slope is the constrained
/// modulus, not E, and its "peak" is the stress at the final compaction, whose 20–50 % lie
/// on the plastic branches (a cement USC at 16,000 spheres gave "E" = 1.57 GPa, ν = 0.013).
pub fn secant_elastic(samples: &[Sample], peak: f64) -> (Option<f64>, Option<f64>) {
    if peak <= 0.0 {
        return (None, None);
    }
    let loading: Vec<&Sample> = samples.iter().filter(|s| s.axial_strain > 0.0).collect();
    let at = |level: f64| -> Option<(f64, f64)> {
        let mut prev: Option<&Sample> = None;
        for s in &loading {
            if s.deviatoric_stress_mpa >= level {
                let (e0, r0, q0) = match prev {
                    Some(p) => (p.axial_strain, p.radial_strain, p.deviatoric_stress_mpa),
                    None => (0.0, 0.0, 0.0),
                };
                let w = if s.deviatoric_stress_mpa > q0 {
                    (level - q0) / (s.deviatoric_stress_mpa - q0)
                } else {
                    1.0
                };
                return Some((
                    e0 + w * (s.axial_strain - e0),
                    r0 + w * (s.radial_strain - r0),
                ));
            }
            prev = Some(s);
        }
        None
    };
    let q_peak = loading
        .iter()
        .map(|s| s.deviatoric_stress_mpa)
        .fold(0.0, f64::max);
    let (lo, hi) = (0.2 * q_peak, 0.5 * q_peak);
    match (at(lo), at(hi)) {
        (Some((ea, ra)), Some((eb, rb))) if eb > ea => {
            let e = (hi - lo) * 1e6 / (eb - ea);
            let nu = -(rb - ra) / (eb - ea);
            (Some(e), Some(nu))
        }
        _ => (None, None),
    }
}

/// The paper's micro–macro ratio r = σ_nc/σ_a (§9, Fig. 11): the mean normal interface stress
/// of the bonds nearest the loading axis (the last bin) over the specimen's axial stress.
/// `None` without bins or without axial stress.
pub fn axial_ratio(bins: &[OrientationBin], axial_stress_mpa: f64) -> Option<f64> {
    let top = bins.last()?;
    (axial_stress_mpa > 0.0).then(|| top.normal_stress_mpa / axial_stress_mpa)
}

/// The bins the recordings, the desktop lab and `--orientation` use: nine of 10°.
pub const ORIENTATION_BINS: usize = 9;

/// A USC's elastic figures, measured on its loading curve (a wall that holds the radial
/// strain has no Young modulus to show, `secant_elastic`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstrainedElastic {
    /// The constrained (oedometric) modulus M = Δσ_ax/Δε_ax [Pa].
    pub modulus: f64,
    /// K0 = Δσ_lat/Δσ_ax, the lateral stress the wall carries per axial stress.
    pub lateral_stress_ratio: f64,
}

/// The secant constrained modulus and K0 of a USC between the axial strains `strains` (values
/// interpolated between the samples on each side). Under uniform strain no bond leaves Fig. 10's
/// elastic line before ε_ax = LCS1/E0 (the bonds along the axis are the most compressed ones),
/// so the summary takes ¼ to ½ of that: elastic, and past the start of the loading, whose
/// first samples carry the platen's seating and the waves of the start. `None` if the run did
/// not reach the window's end.
pub fn constrained_elastic(samples: &[Sample], strains: (f64, f64)) -> Option<ConstrainedElastic> {
    let at = |e: f64| -> Option<(f64, f64)> {
        let k = samples.iter().position(|s| s.axial_strain >= e)?;
        let b = &samples[k];
        let Some(a) = k.checked_sub(1).map(|j| &samples[j]) else {
            return Some((b.axial_stress_mpa, b.lateral_stress_mpa));
        };
        let span = b.axial_strain - a.axial_strain;
        let t = if span > 0.0 {
            (e - a.axial_strain) / span
        } else {
            1.0
        };
        let lerp = |x: f64, y: f64| x + t * (y - x);
        Some((
            lerp(a.axial_stress_mpa, b.axial_stress_mpa),
            lerp(a.lateral_stress_mpa, b.lateral_stress_mpa),
        ))
    };
    let (lo, hi) = strains;
    let ((ax0, lat0), (ax1, lat1)) = (at(lo)?, at(hi)?);
    (hi > lo && ax1 > ax0).then(|| ConstrainedElastic {
        modulus: (ax1 - ax0) * 1e6 / (hi - lo),
        lateral_stress_ratio: (lat1 - lat0) / (ax1 - ax0),
    })
}

/// The axial strains over which a USC's differential stress is averaged: Fig. 13's "flat
/// part" after the limit stress of about 10 MPa (§10.1.1), before the hardening branch.
pub const USC_PLATEAU_STRAINS: (f64, f64) = (0.02, 0.05);

/// The USC's plateau: the mean differential stress (axial − lateral, Fig. 13) of the samples
/// whose axial strain lies in `strains` [MPa]. The samples are equally spaced in time, and so in
/// strain at the rig's constant rate. `None` if the run did not reach the band's end.
pub fn differential_plateau_mpa(samples: &[Sample], strains: (f64, f64)) -> Option<f64> {
    band_mean_mpa(samples, strains, Sample::differential_stress_mpa)
}

/// The mean of `stress` over the samples whose axial strain lies in `strains` [MPa]: the USC
/// read both ways, the axial stress of Fig. 12 (what the authors' material-test driver
/// records) and the differential stress of Fig. 13. `None` if the run did not reach the band's
/// end.
pub fn band_mean_mpa(
    samples: &[Sample],
    strains: (f64, f64),
    stress: fn(&Sample) -> f64,
) -> Option<f64> {
    let (lo, hi) = strains;
    let reached = samples.iter().any(|s| s.axial_strain >= hi);
    let band: Vec<f64> = samples
        .iter()
        .filter(|s| (lo..=hi).contains(&s.axial_strain))
        .map(stress)
        .collect();
    (reached && !band.is_empty()).then(|| band.iter().sum::<f64>() / band.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear loading branch σ = E·ε, ε_r = −ν·ε up to the peak, then a drop.
    fn linear(e_mpa: f64, nu: f64, peak: f64) -> Vec<Sample> {
        let mut v: Vec<Sample> = (1..=100)
            .map(|k| {
                let strain = peak / e_mpa * k as f64 / 100.0;
                Sample {
                    axial_strain: strain,
                    radial_strain: -nu * strain,
                    axial_stress_mpa: e_mpa * strain,
                    deviatoric_stress_mpa: e_mpa * strain,
                    ..Sample::default()
                }
            })
            .collect();
        let last = *v.last().unwrap();
        v.push(Sample {
            axial_strain: 1.1 * last.axial_strain,
            axial_stress_mpa: 0.5 * peak,
            deviatoric_stress_mpa: 0.5 * peak,
            ..last
        });
        v
    }

    #[test]
    fn the_secant_of_a_linear_branch_is_its_modulus_and_poisson_ratio() {
        let samples = linear(3800.0, 0.2, 17.0);
        let (e, nu) = secant_elastic(&samples, 17.0);
        assert!((e.unwrap() - 3.8e9).abs() < 1e-6 * 3.8e9, "{e:?}");
        assert!((nu.unwrap() - 0.2).abs() < 1e-9, "{nu:?}");
        // No modulus before any loading.
        assert_eq!(secant_elastic(&[], 0.0), (None, None));
    }

    #[test]
    fn the_secant_ignores_the_hydrostatic_samples_and_the_confinement() {
        // A triaxial: the deviatoric stress starts at 0 after the hydrostatic stage.
        let mut samples = vec![Sample::default(); 5];
        samples.extend(linear(2000.0, 0.25, 10.0).into_iter().map(|s| Sample {
            axial_stress_mpa: s.axial_stress_mpa + 5.0,
            confinement_mpa: 5.0,
            ..s
        }));
        let (e, nu) = secant_elastic(&samples, 15.0);
        assert!((e.unwrap() - 2.0e9).abs() < 1e-6 * 2.0e9);
        assert!((nu.unwrap() - 0.25).abs() < 1e-9);
    }

    #[test]
    fn the_axial_ratio_is_the_top_bin_over_the_axial_stress() {
        let bins = [
            OrientationBin {
                inclination_deg: 5.0,
                bonds: 3,
                normal_stress_mpa: 1.0,
                shear_stress_mpa: 0.5,
            },
            OrientationBin {
                inclination_deg: 85.0,
                bonds: 4,
                normal_stress_mpa: 6.0,
                shear_stress_mpa: 0.5,
            },
        ];
        assert_eq!(axial_ratio(&bins, 10.0), Some(0.6));
        assert_eq!(axial_ratio(&bins, 0.0), None);
        assert_eq!(axial_ratio(&[], 10.0), None);
    }
    #[test]
    fn the_constrained_modulus_and_k0_are_the_secants_of_the_elastic_window() {
        // σ_ax = 5 GPa·ε and σ_lat = 0.25·σ_ax, sampled every 0.03 % (off the window's ends):
        // M = 5 GPa and K0 = 0.25 by interpolation; a curve that stops inside has none.
        let samples: Vec<Sample> = (0..20)
            .map(|k| {
                let e = k as f64 * 0.0003;
                Sample {
                    axial_strain: e,
                    axial_stress_mpa: 5000.0 * e,
                    lateral_stress_mpa: 1250.0 * e,
                    ..Sample::default()
                }
            })
            .collect();
        let c = constrained_elastic(&samples, (0.0005, 0.0011)).unwrap();
        assert!((c.modulus / 5e9 - 1.0).abs() < 1e-9, "{c:?}");
        assert!((c.lateral_stress_ratio - 0.25).abs() < 1e-9, "{c:?}");
        assert_eq!(constrained_elastic(&samples[..3], (0.0005, 0.0011)), None);
    }

    #[test]
    fn the_usc_plateau_is_the_mean_differential_stress_over_its_strains() {
        // σ_ax = 10 + 100·ε, σ_lat = 2 + 20·ε every 0.1 % (at 0.05 %, 0.15 %, … 5.95 %): the
        // differential stress 8 + 80·ε averages 8 + 80·0.035 = 10.8 MPa over 2–5 %.
        let samples: Vec<Sample> = (0..60)
            .map(|k| {
                let e = (k as f64 + 0.5) * 0.001;
                Sample {
                    axial_strain: e,
                    axial_stress_mpa: 10.0 + 100.0 * e,
                    lateral_stress_mpa: 2.0 + 20.0 * e,
                    ..Sample::default()
                }
            })
            .collect();
        let p = differential_plateau_mpa(&samples, USC_PLATEAU_STRAINS).unwrap();
        assert!((p - 10.8).abs() < 1e-9, "{p}");
        // A run that stopped inside the band has no plateau.
        assert_eq!(
            differential_plateau_mpa(&samples[..40], USC_PLATEAU_STRAINS),
            None
        );
    }
}

/// Where the bonds sit on Fig. 10 now: counts by the normal stress F/Ā of each bond against
/// LCS1–3 (intact and broken bonds in compression alike), bonds in tension, broken bonds, and
/// those that yielded at some point (δ_p > 0). The uniaxial strain test's study of what carries
/// the load after first yield (issue of the USC plateau).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct BranchCensus {
    pub bonds: usize,
    /// Intact bonds carrying tension.
    pub tension: usize,
    /// Compressed below LCS1 (the elastic line, or unloaded below it).
    pub below_lcs1: usize,
    /// Compressed between LCS1 and LCS2, LCS2 and LCS3, above LCS3.
    pub lcs1_to_lcs2: usize,
    pub lcs2_to_lcs3: usize,
    pub above_lcs3: usize,
    pub broken: usize,
    /// Bonds with plastic compaction: they reached the envelope beyond LCS1 at some point.
    pub yielded: usize,
}

/// The census of a world's bonds (one pass; summed in bond order).
pub fn branch_census(world: &World) -> BranchCensus {
    let law = world.law();
    let (p, b) = (world.particles(), world.bonds());
    let mut c = BranchCensus {
        bonds: b.len(),
        ..BranchCensus::default()
    };
    for k in 0..b.len() {
        let [i, j] = b.pairs[k];
        let g = &b.geom(k);
        let s = &b.state[k];
        let d = p.pos[i as usize].distance(p.pos[j as usize]);
        let cohesive = !s.status.is_broken();
        let normal = crate::model::normal_law(
            law,
            g,
            s.plastic_compaction,
            s.damage_normal,
            s.envelope_shift,
            d - g.d0,
            cohesive,
        );
        if !cohesive {
            c.broken += 1;
        }
        if s.plastic_compaction > 0.0 {
            c.yielded += 1;
        }
        let stress = -normal.force / g.area;
        let lcs = law.limit_compressive_stress;
        if normal.force > 0.0 {
            c.tension += 1;
        } else if stress < lcs[0] {
            c.below_lcs1 += usize::from(cohesive || normal.force < 0.0);
        } else if stress < lcs[1] {
            c.lcs1_to_lcs2 += 1;
        } else if stress < lcs[2] {
            c.lcs2_to_lcs3 += 1;
        } else {
            c.above_lcs3 += 1;
        }
    }
    c
}
