//! Quick versions of the paper's lab tests (§10) at small sphere counts.
//!
//! Bands: the paper's values are for 13,000–42,000 spheres and the authors' meshes. At 1,200
//! spheres with α from Eq. 22 on demlab's packing (P ≈ 0.28, N_c ≈ 8.9, α ≈ 1.27: the flat
//! ends and the skin weigh more than at the paper's counts, see docs/validation.md), the
//! cement peaks come out about 30 % above the experiment and the moduli about 13 % above E0,
//! so the absolute bands are wide (peak in [0.8, 1.6] × 17 MPa, E in [0.8, 1.3] × E0): wide
//! enough for that known bias, narrow enough that a law that loses its strength, its
//! plasticity or its confinement falls outside. The shape checks (brittle drop, ductile
//! plateau, ordering with confinement, compaction plateau then hardening, unloading
//! stiffness) are sharp.

use demlab::input::Specimen;
use demlab::lab::Sample;
use demlab::session::{RunOptions, Session};
use std::path::Path;

const SPHERES: usize = 1200;

fn run(name: &str, edit: impl Fn(&str) -> String) -> Session {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("specimens")
        .join(format!("{name}.toml"));
    let text = edit(&std::fs::read_to_string(&path).unwrap());
    let spec = Specimen::parse(&text, name).unwrap();
    let mut s = Session::new(
        spec,
        &RunOptions {
            spheres: Some(SPHERES),
            sample_every: Some(25),
            // A test that does not end fails on its `finished` check, not by hanging.
            max_steps: Some(2_000_000),
            ..RunOptions::default()
        },
    )
    .unwrap();
    s.run_to_end().unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(s.summary().finished, "{name} does not end");
    s
}

fn same(t: &str) -> String {
    t.to_string()
}

fn stress_at(samples: &[Sample], strain: f64) -> f64 {
    samples
        .iter()
        .find(|s| s.axial_strain >= strain)
        .map(|s| s.axial_stress_mpa)
        .unwrap_or(f64::NAN)
}

#[test]
fn ucs_on_cement_is_brittle_with_paper_like_strength_and_modulus() {
    let s = run("cement-ucs", same);
    let sum = s.summary();
    eprintln!("cement UCS at {SPHERES}: {sum:?}");
    assert!(sum.finished);
    // Bands for 1,200 spheres with α from Eq. 22 (1.27 there: P 0.283, N_c 9.0): measured
    // 24.1 MPa (+42 %; +30 % at the paper's 42,000) and E = 4.40 GPa (+16 %; +8 % at 42,000).
    // A modulus off by 30 % means the stiffness law or the packing broke.
    assert!(
        (0.8 * 17.0..1.6 * 17.0).contains(&sum.peak_stress_mpa),
        "peak {}",
        sum.peak_stress_mpa
    );
    let e = sum.young_modulus_gpa.unwrap();
    assert!((0.8 * 3.8..1.3 * 3.8).contains(&e), "E {e}");
    let nu = sum.poisson_ratio.unwrap();
    assert!((0.05..0.35).contains(&nu), "nu {nu}");
    // Brittle: the test ended on the stress drop, not at the strain limit.
    let last = s.samples().last().unwrap();
    assert!(last.axial_stress_mpa < 0.65 * sum.peak_stress_mpa);
    assert!(last.axial_strain < 0.015);
    assert!(sum.broken_bonds_tension + sum.broken_bonds_shear > sum.bonds / 50);
    // The jacket pressure acted: 70 psi = 0.483 MPa.
    assert!((last.confinement_mpa - 0.4826).abs() < 1e-3);
    // Where it broke: a share of the broken bonds in the densest third, and the tenths' shares.
    let local = sum.damage_localisation.expect("a cylinder that broke");
    assert!((1.0 / 3.0..=1.0).contains(&local), "{local}");
    let tenths = sum.damage_by_tenth.expect("with its profile");
    assert!((tenths.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    // What the band is: the tenths' axial strains, read from the spheres, average to the
    // platens' strain (8,000 spheres: 1.50 % against 1.48 %); the specimen bulged somewhere
    // and its bonds compacted (UCS cement passes LCS1); the core share is a share.
    let strain: Vec<f64> = sum
        .axial_strain_by_tenth
        .expect("a cylinder's strain profile")
        .into_iter()
        .map(|s| s.expect("every tenth holds spheres"))
        .collect();
    let mean = strain.iter().sum::<f64>() / 10.0;
    assert!(
        (mean - last.axial_strain).abs() < 0.2 * last.axial_strain,
        "tenths {strain:?} against the platens' {}",
        last.axial_strain
    );
    let lateral = sum.lateral_strain_by_tenth.expect("a lateral profile");
    assert!(lateral.iter().flatten().any(|&e| e > 0.0), "{lateral:?}");
    let compaction = sum
        .plastic_compaction_by_tenth
        .expect("a compaction profile");
    assert!(compaction.iter().all(|&c| c >= 0.0) && compaction.iter().any(|&c| c > 0.0));
    let core = sum
        .damage_core_share
        .expect("broken bonds across the section");
    assert!((0.0..=1.0).contains(&core), "{core}");
    // The band's volumetric strain: a few per cent either way (8,000 spheres: +0.99 %).
    let dilation = sum
        .damage_band_dilation
        .expect("a band's volumetric strain");
    assert!(dilation.abs() < 0.1, "{dilation}");
    // The window's frame (f32 positions) tells the same.
    let frame = demlab::output::frame::Frame::of(&s);
    let from_frame = frame
        .damage_profile()
        .expect("a cylinder's frame")
        .localisation;
    assert!(
        (from_frame - local).abs() < 0.01,
        "{from_frame} against {local}"
    );
}

#[test]
fn triaxial_peak_rises_with_confinement_and_turns_ductile() {
    let low = run("cement-triaxial-500psi", same);
    let high = run("cement-triaxial-4000psi", same);
    let (pl, ph) = (low.summary(), high.summary());
    eprintln!("500 psi: {pl:?}\n4000 psi: {ph:?}");
    // Hydrostatic stage first: confinement reached before axial loading starts.
    let first = high
        .samples()
        .iter()
        .find(|s| s.axial_strain > 0.0)
        .unwrap();
    assert!((first.confinement_mpa - 27.58).abs() < 0.1, "{first:?}");
    assert!(ph.peak_stress_mpa > pl.peak_stress_mpa * 1.3);
    // Softening at 500 psi: the stress falls after the peak (to about 0.8 of it by 3 % at
    // 1,200 spheres on the dense packing; the brittle drop at low confinement is the UCS
    // test's, at 70 psi).
    let last_low = low.samples().last().unwrap();
    assert!(
        last_low.axial_stress_mpa < 0.9 * pl.peak_stress_mpa,
        "{last_low:?}"
    );
    // Ductile at 4000 psi: no drop up to 2 % axial strain.
    let at2 = stress_at(high.samples(), 0.02);
    assert!(
        at2 > 0.9 * ph.peak_stress_mpa,
        "{at2} vs peak {}",
        ph.peak_stress_mpa
    );
    // The skin forces add up to p·A_lateral by construction; the factor is reported.
    assert!(ph.confinement_area_factor > 1.0 && ph.confinement_area_factor < 2.0);
}

#[test]
fn usc_hardens_through_a_compaction_plateau_and_the_wall_carries_growing_lateral_stress() {
    let s = run("cement-usc", same);
    let samples = s.samples();
    let at = |e: f64| {
        samples
            .iter()
            .find(|x| x.axial_strain >= e)
            .copied()
            .unwrap()
    };
    let (a, b, c) = (at(0.01), at(0.02), at(0.029));
    eprintln!("USC: {a:?}\n{b:?}\n{c:?}");
    assert!(a.lateral_stress_mpa > 0.5);
    assert!(
        b.lateral_stress_mpa > a.lateral_stress_mpa && c.lateral_stress_mpa > b.lateral_stress_mpa
    );
    assert!(c.axial_stress_mpa > b.axial_stress_mpa && b.axial_stress_mpa > a.axial_stress_mpa);
    // Radial strain is held by the wall.
    assert!(
        c.radial_strain.abs() < 0.1 * c.axial_strain,
        "{}",
        c.radial_strain
    );

    // Figs. 12-13: after yield the differential stress (axial - lateral) runs flat (the
    // compaction plateau), then hardens again as the stiffness recovers. Measured over 2 %
    // windows, which average out the 1,200-sphere noise (about 0.3 MPa).
    let last = *samples.last().unwrap();
    assert!(last.axial_strain > 0.119, "runs to 12 %: {last:?}");
    let tangent = |e0: f64| {
        let (p, q) = (at(e0), at(e0 + 0.02));
        (q.axial_stress_mpa - p.axial_stress_mpa) / (q.axial_strain - p.axial_strain)
    };
    let softest = (1..=6)
        .map(|k| tangent(0.01 * k as f64))
        .fold(f64::INFINITY, f64::min);
    let end = tangent(0.0995);
    eprintln!(
        "USC tangent: softest after yield {softest:.1} MPa, last 2 % {end:.1} MPa; end {last:?}"
    );
    // Measured at 1,200 spheres: 1.19 with the authors' shear reading (the default), 1.44
    // with Eq. 42's alone ("strength-only").
    assert!(end > 1.15 * softest, "stiffening {end} vs {softest}");
    let dev = |x: &Sample| x.differential_stress_mpa();
    // The plateau after yield: 2-5 % (the authors' reading yields more gradually, the
    // differential still rising by 12 % from 1 to 2 %).
    let plateau = [0.02, 0.03, 0.04, 0.05].map(|e| dev(&at(e)));
    let (lo, hi) = plateau
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    assert!(hi - lo < 0.1 * hi, "plateau 2-5 %: {plateau:?}");
    // The summary reads the band both ways: Fig. 12's axial stress minus Fig. 14's lateral
    // stress is Fig. 13's differential plateau.
    let sum = s.summary();
    let (axial, lateral) = (
        sum.figures["usc_axial_plateau_mpa"],
        sum.figures["usc_lateral_plateau_mpa"],
    );
    let differential = sum.usc_plateau_mpa.expect("the run passed 5 %");
    assert!(
        (axial - lateral - differential).abs() < 1e-9 * axial,
        "{sum:?}"
    );
    assert!(lateral > 0.0);
    assert!(
        dev(&last) > 1.25 * hi,
        "hardening after the plateau: {}",
        dev(&last)
    );
    // The packing follows the law's uniform-strain response (lab::affine) closely: the
    // plateau's height is the law's at this bond density, not the packing's relaxation.
    // Measured, differential DEM / uniform: 0.96-0.98 up to 1 % and 0.89-0.92 over 2-5 % at
    // 16,000 spheres; 0.95-1.06 at 1,200, where the wall carries less lateral stress than
    // the bonds would (K0 0.10 against 0.15 at 0.2 %) and the axial stress is 0.90-0.99 of
    // uniform strain's.
    let spec = &s.specimen;
    let c = demlab::lab::affine::bond_density(s.world(), spec.envelope().volume());
    let mut net = demlab::lab::affine::AffineNetwork::isotropic(*spec.law(), c, 1000);
    let uniform = net.uniaxial_strain(0.05, 500);
    let uniform_at = |e: f64| {
        *uniform
            .iter()
            .find(|p| p.axial_strain >= e * (1.0 - 1e-9))
            .unwrap()
    };
    for e in [0.005, 0.01, 0.02, 0.05] {
        let (dem, u) = (at(e), uniform_at(e));
        let differential = dev(&dem) / u.differential_stress_mpa();
        let axial = dem.axial_stress_mpa / u.axial_stress_mpa;
        eprintln!(
            "USC at {e}: DEM / uniform strain, differential {differential:.3}, axial {axial:.3}"
        );
        assert!(
            (0.85..=1.12).contains(&differential),
            "at {e}: {differential}"
        );
        assert!((0.85..=1.03).contains(&axial), "at {e}: {axial}");
    }
    // Elastic: the summary's constrained modulus and K0 against the closed forms of uniform
    // strain at this bond density (M = E(1 − ν)/((1 + ν)(1 − 2ν)), K0 = ν/(1 − ν)). Measured:
    // M 0.93 of uniform strain's here (1,200 spheres), 0.96 at 4,000 and 0.95 at 16,000; K0
    // 0.103, 0.126 and 0.14 against 0.152 (the packing relaxes laterally; the wall leans on
    // the skin).
    let sum = s.summary();
    let (e, nu) = demlab::lab::affine::elastic_closed_form(spec.law(), c);
    let m_uniform = demlab::lab::affine::constrained_modulus(e, nu) / 1e9;
    let m = sum.constrained_modulus_gpa.unwrap();
    let k0 = sum.lateral_stress_ratio.unwrap();
    eprintln!(
        "USC elastic: M {m:.3} GPa against {m_uniform:.3}, K0 {k0:.3} against {:.3}",
        nu / (1.0 - nu)
    );
    assert!(
        (0.85..=1.03).contains(&(m / m_uniform)),
        "M {m} / {m_uniform}"
    );
    assert!((0.05..=nu / (1.0 - nu)).contains(&k0), "K0 {k0}");
    assert_eq!(
        sum.young_modulus_gpa, None,
        "a USC has no Young modulus to show"
    );
    // The hardening comes with new contacts: pores close and spheres that were never bonded
    // (farther apart than β) touch: none at 1 %, over 1 % of the bond count at 12 %.
    let bonds = sum.bonds;
    assert!(
        10 * a.contacts < last.contacts && 100 * last.contacts > bonds,
        "contacts {} at 1 %, {} at the end, {bonds} bonds",
        a.contacts,
        last.contacts
    );
}

#[test]
fn bts_on_cement_splits_in_tension_near_the_measured_strength() {
    let s = run("cement-bts", same);
    let sum = s.summary();
    eprintln!("cement BTS at {SPHERES}: {sum:?}");
    // A disc has no height to localise along.
    assert_eq!(sum.damage_localisation, None);
    assert!(
        (0.6 * 2.9..1.7 * 2.9).contains(&sum.peak_stress_mpa),
        "sigma_t {}",
        sum.peak_stress_mpa
    );
    // At 1,200 spheres the disc is 14 spheres across: it splits, but crushed material under the
    // flat platens keeps carrying load and the load rises and falls as the crack grows, so only
    // a moderate drop somewhere after the peak is certain here (the last sample may sit on a
    // reloading branch: rounding-level changes move it between 0.8 and 0.95 of the peak).
    let samples = s.samples();
    let peak_at = samples
        .iter()
        .position(|x| x.bts_stress_mpa >= sum.peak_stress_mpa)
        .unwrap();
    let lowest_after = samples[peak_at..]
        .iter()
        .map(|x| x.bts_stress_mpa)
        .fold(f64::INFINITY, f64::min);
    assert!(
        lowest_after < 0.85 * sum.peak_stress_mpa,
        "lowest after the peak {lowest_after}, peak {}",
        sum.peak_stress_mpa
    );
    assert!(sum.broken_bonds_tension > sum.broken_bonds_shear);
}

#[test]
fn unload_reload_cycles_unload_stiffly_and_leave_growing_residual_strain() {
    let s = run("concrete-triaxial-40mpa-cycles", same);
    let samples = s.samples();
    // Loops: where the platen reversed and where it resumed loading.
    let mut reversals = Vec::new();
    let mut minima = Vec::new();
    for w in samples.windows(3) {
        if w[1].axial_strain > w[0].axial_strain && w[1].axial_strain > w[2].axial_strain {
            reversals.push(w[1]);
        }
        if w[1].axial_strain < w[0].axial_strain && w[1].axial_strain <= w[2].axial_strain {
            minima.push(w[1]);
        }
    }
    assert!(
        reversals.len() >= 2 && minima.len() >= 2,
        "{} {}",
        reversals.len(),
        minima.len()
    );
    // Residual strain after unloading grows loop by loop.
    assert!(minima[0].axial_strain > 0.0);
    assert!(minima[1].axial_strain > minima[0].axial_strain);
    // Unloading slope: at least the initial loading slope (elastic unloading with K_n0,
    // Eq. 52b), measured over the first third of the unloading branch.
    let first_loading: Vec<&Sample> = samples
        .iter()
        .filter(|x| x.axial_strain > 0.0 && x.step < reversals[0].step)
        .collect();
    let q_peak = reversals[0].deviatoric_stress_mpa;
    let lo = first_loading
        .iter()
        .find(|x| x.deviatoric_stress_mpa > 0.1 * q_peak)
        .unwrap();
    let hi = first_loading
        .iter()
        .find(|x| x.deviatoric_stress_mpa > 0.4 * q_peak)
        .unwrap();
    let loading_slope =
        (hi.deviatoric_stress_mpa - lo.deviatoric_stress_mpa) / (hi.axial_strain - lo.axial_strain);
    let unload: Vec<&Sample> = samples
        .iter()
        .filter(|x| x.step > reversals[0].step && x.step <= minima[0].step)
        .collect();
    let third = unload
        .iter()
        .find(|x| x.deviatoric_stress_mpa < 0.66 * q_peak)
        .unwrap();
    let unloading_slope = (reversals[0].deviatoric_stress_mpa - third.deviatoric_stress_mpa)
        / (reversals[0].axial_strain - third.axial_strain);
    eprintln!("loading slope {loading_slope:.0} MPa, unloading slope {unloading_slope:.0} MPa");
    assert!(unloading_slope > 0.9 * loading_slope);
}

#[test]
fn elastic_calibration_of_alpha_makes_the_measured_modulus_e0() {
    let s = run("cement-ucs", |t| {
        t.replace("alpha = \"from-packing\"", "alpha = \"calibrate-elastic\"")
    });
    let sum = s.summary();
    let cal = s.calibration().expect("calibration ran");
    eprintln!("calibration {cal:?}, UCS E {:?}", sum.young_modulus_gpa);
    assert_eq!(sum.alpha_mode, "calibrated on E0");
    assert!((1.0..1.8).contains(&sum.alpha), "alpha {}", sum.alpha);
    // The probe's own modulus after the last update is E0 to the probe's accuracy; the UCS
    // run measures it again with rough platens and damage starting: within 8 %.
    let e = sum.young_modulus_gpa.unwrap();
    assert!((e / 3.8 - 1.0).abs() < 0.08, "E {e}");
}

#[test]
fn orientation_study_bins_interface_stresses_by_inclination() {
    use demlab::lab::orientation_study;
    use demlab::solver::Particles;
    use demlab::solver::{SolverSettings, World};
    use glam::DVec3;
    // Two bonded pairs: one along the axis (z), one across it (x).
    let r = 0.5e-3;
    let p = Particles::new(
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 2.0 * r),
            DVec3::new(0.0, 0.01, 0.0),
            DVec3::new(2.0 * r, 0.01, 0.0),
        ],
        vec![r; 4],
        vec![false; 4],
        1700.0,
    );
    let mut w = World::new(
        p,
        *demlab::input::default_specimen().law(),
        SolverSettings::default(),
    );
    assert_eq!(w.bonds().len(), 2);
    let area = w.bonds().geom(0).area;
    // Forces on i: the axial bond compressed by 3 MPa and sheared by 1 MPa along x, the
    // lateral one pulled by 0.5 MPa.
    let axial = w.bonds().pairs.iter().position(|&[i, _]| i == 0).unwrap();
    let lateral = 1 - axial;
    w.bond_forces_mut()[axial] = DVec3::new(1e6 * area, 0.0, -3e6 * area);
    w.bond_forces_mut()[lateral] = DVec3::new(0.5e6 * area, 0.0, 0.0);
    let bins = orientation_study(&w, DVec3::Z, 9);
    assert_eq!(bins.len(), 9);
    assert_eq!(
        (bins[0].inclination_deg, bins[8].inclination_deg),
        (5.0, 85.0)
    );
    assert_eq!(bins.iter().map(|b| b.bonds).sum::<usize>(), 2);
    assert_eq!((bins[0].bonds, bins[8].bonds), (1, 1));
    assert!((bins[8].normal_stress_mpa - 3.0).abs() < 1e-9);
    assert!((bins[8].shear_stress_mpa - 1.0).abs() < 1e-9);
    assert!(
        (bins[0].normal_stress_mpa + 0.5).abs() < 1e-9,
        "tension negative"
    );
    assert!(bins[0].shear_stress_mpa.abs() < 1e-9);
}

#[test]
fn the_authors_skin_shell_cell_holds_the_usc_as_the_smooth_wall_does_in_the_elastic_range() {
    // `usc_cell = "skin-shell"`: the spheres within three radii of the lateral surface held
    // laterally (the authors' oedometric driver) instead of a smooth wall. Elastic only (to
    // 0.4 %, past the secants at 1/4-1/2 of LCS1/E0), where both should hold the radius alike.
    let elastic = |t: &str| {
        t.lines()
            .map(|l| {
                if l.starts_with("max_axial_strain") {
                    "max_axial_strain = 0.004".to_string()
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let wall = run("cement-usc", elastic).summary();
    let shell = run("cement-usc", |t| {
        elastic(t).replace("[loading]", "[loading]\nusc_cell = \"skin-shell\"")
    })
    .summary();
    let (m_wall, m_shell) = (
        wall.constrained_modulus_gpa.unwrap(),
        shell.constrained_modulus_gpa.unwrap(),
    );
    let (k_wall, k_shell) = (
        wall.lateral_stress_ratio.unwrap(),
        shell.lateral_stress_ratio.unwrap(),
    );
    eprintln!(
        "USC elastic: wall M {m_wall:.3} GPa K0 {k_wall:.3}; shell M {m_shell:.3} K0 {k_shell:.3}"
    );
    assert!(
        (m_shell / m_wall - 1.0).abs() < 0.15,
        "M {m_wall} against {m_shell}"
    );
    assert!(
        k_shell > 0.5 * k_wall && k_shell < 2.0 * k_wall,
        "K0 {k_wall} against {k_shell}"
    );
}

#[test]
fn a_lateral_strain_servo_follows_the_ucs_past_its_peak_at_its_rate() {
    let servo = run("cement-ucs", |t| {
        t.replace(
            "platen_friction = 0.3",
            "platen_friction = 0.3\nplaten_control = \"lateral-strain\"\nlateral_strain_rate_per_s = 2.0",
        )
    });
    let plain = run("cement-ucs", same);
    let (s, p) = (servo.summary(), plain.summary());
    eprintln!("servo: {s:?}\naxial control: {p:?}");
    // The same material to its peak (the servo's pre-peak rate differs: ν of the packing
    // against the file's).
    assert!(
        (s.peak_stress_mpa - p.peak_stress_mpa).abs() < 0.1 * p.peak_stress_mpa,
        "{} against {}",
        s.peak_stress_mpa,
        p.peak_stress_mpa
    );
    // The gauge over the whole skin held its rate: the lateral strain grew at about 2/s
    // from the peak on (the samples' own gauge, a band at mid-height, reads somewhat
    // differently); and past the peak the platen backed off at least once.
    let samples = servo.samples();
    let peak = samples
        .iter()
        .position(|x| x.axial_stress_mpa >= s.peak_stress_mpa)
        .unwrap();
    let (a, b) = (&samples[peak], samples.last().unwrap());
    let rate = -(b.radial_strain - a.radial_strain) / (b.time_s - a.time_s);
    assert!((0.5..4.0).contains(&rate), "lateral rate {rate}/s");
    let backed_off = samples[peak..]
        .windows(2)
        .any(|w| w[1].axial_strain < w[0].axial_strain);
    assert!(backed_off, "the platen never backed off after the peak");
}

#[test]
fn lateral_strain_control_is_refused_where_it_drives_nothing() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-bts.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "[loading]",
        "[loading]\nplaten_control = \"lateral-strain\"",
    );
    let err = Specimen::parse(&text, "bts-servo").unwrap_err().to_string();
    assert!(err.contains("loading.platen_control"), "{err}");
    let ucs = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-ucs.toml"))
        .unwrap()
        .replace(
            "platen_friction = 0.3",
            "platen_friction = 0.3\nplaten_control = \"lateral-strain\"\nlateral_strain_rate_per_s = -1",
        );
    let err = Specimen::parse(&ucs, "ucs-servo").unwrap_err().to_string();
    assert!(err.contains("loading.lateral_strain_rate_per_s"), "{err}");
}
