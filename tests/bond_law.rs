//! One bond, no particles: the 1-D force–displacement curves of Figs. 8 and 10 against their
//! closed forms.

use demlab::model::*;
use glam::DVec3;
use std::f64::consts::PI;

/// The paper's cement (Tables 2 and 3), as `specimens/cement-ucs.toml` holds it.
fn cement() -> LawParams {
    *demlab::input::default_specimen().law()
}

fn geom(p: &LawParams) -> BondGeom {
    let r = 0.5e-3;
    let area = PI * r * r;
    let d0 = 2.0 * r;
    BondGeom {
        d0,
        area,
        kn: area * p.young_modulus / d0,
        cn: 0.0,
    }
}

/// Drive the normal law along a path of normal displacements; returns (u, F) pairs.
fn pull(p: &LawParams, g: &BondGeom, path: &[f64]) -> (Vec<(f64, f64)>, BondState) {
    let mut s = BondState::default();
    let mut out = Vec::new();
    for &u in path {
        let kin = BondKinematics {
            normal_disp: u,
            normal_vel: 0.0,
            shear_increment: DVec3::ZERO,
        };
        let (f, next) = bond_law(p, g, &s, &kin);
        s = next;
        out.push((u, f.normal_elastic));
    }
    (out, s)
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect()
}

#[test]
fn tension_is_linear_to_strength_then_softens_linearly_to_zero() {
    let p = cement();
    let g = geom(&p);
    let f_nt = p.tensile_strength * g.area;
    let u_l = f_nt / g.kn;
    let u_f = u_l * (1.0 + p.softening_normal);
    let (curve, state) = pull(&p, &g, &linspace(0.0, 1.5 * u_f, 3000));
    for &(u, f) in &curve {
        let expected = if u <= u_l {
            g.kn * u
        } else if u < u_f {
            f_nt * (u_f - u) / (u_f - u_l)
        } else {
            0.0
        };
        // Round-off only: the law evaluates these closed forms.
        assert!(
            (f - expected).abs() <= 1e-9 * f_nt,
            "u = {u:e}: force {f} vs {expected}"
        );
    }
    assert_eq!(state.status, BondStatus::BrokenTension);
    assert_eq!(state.damage_normal, 1.0);
}

#[test]
fn dissipated_energy_is_the_area_under_the_curve() {
    let p = cement();
    let g = geom(&p);
    let f_nt = p.tensile_strength * g.area;
    let u_f = f_nt / g.kn * (1.0 + p.softening_normal);
    let n = 20_000;
    let (curve, _) = pull(&p, &g, &linspace(0.0, 1.2 * u_f, n));
    let work: f64 = curve
        .windows(2)
        .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
        .sum();
    // A fully broken bond stores nothing, so the work done is all dissipated: ½·F_nt·u_f.
    let expected = 0.5 * f_nt * u_f;
    // Trapezoid error at the two kinks: O((Δu)²) per kink, far below 1e-6 here.
    assert!(
        (work - expected).abs() < 1e-6 * expected,
        "{work} vs {expected}"
    );
}

#[test]
fn unloading_after_partial_damage_follows_the_damaged_secant() {
    let p = cement();
    let g = geom(&p);
    let f_nt = p.tensile_strength * g.area;
    let u_l = f_nt / g.kn;
    let u_max = u_l * (1.0 + 0.5 * p.softening_normal); // halfway down the softening branch
    let mut path = linspace(0.0, u_max, 500);
    path.extend(linspace(u_max, 0.0, 500));
    path.extend(linspace(0.0, u_max, 500));
    let (curve, state) = pull(&p, &g, &path);
    assert!((state.damage_normal - 0.5).abs() < 1e-9);
    let f_at_max = f_nt * 0.5;
    let secant = f_at_max / u_max;
    for &(u, f) in &curve[501..] {
        assert!(
            (f - secant * u).abs() <= 1e-9 * f_nt,
            "u = {u:e}: {f} vs secant {}",
            secant * u
        );
    }
    assert_eq!(state.status, BondStatus::Intact);
}

#[test]
fn damage_never_decreases_and_compression_is_not_softened_by_it() {
    let p = cement();
    let g = geom(&p);
    let u_l = p.tensile_strength * g.area / g.kn;
    let mut path = linspace(0.0, 1.1 * u_l, 100);
    path.extend(linspace(1.1 * u_l, -0.5 * u_l, 100));
    let mut s = BondState::default();
    let mut last = 0.0;
    for &u in &path {
        let kin = BondKinematics {
            normal_disp: u,
            normal_vel: 0.0,
            shear_increment: DVec3::ZERO,
        };
        let (f, next) = bond_law(&p, &g, &s, &kin);
        assert!(next.damage_normal >= last);
        last = next.damage_normal;
        s = next;
        if u < 0.0 {
            assert!((f.normal_elastic - g.kn * u).abs() < 1e-9 * g.kn * u_l);
        }
    }
}

/// Shear a bond under a constant compressive normal force.
fn shear_curve(
    p: &LawParams,
    g: &BondGeom,
    f_nc: f64,
    us_max: f64,
    n: usize,
) -> Vec<(f64, f64, BondStatus)> {
    let u_n = -f_nc / g.kn; // below LCS1 for the values used: elastic compression
    let du = us_max / n as f64;
    let mut s = BondState::default();
    let mut out = Vec::new();
    for k in 1..=n {
        let kin = BondKinematics {
            normal_disp: u_n,
            normal_vel: 0.0,
            shear_increment: DVec3::new(du, 0.0, 0.0),
        };
        let (f, next) = bond_law(p, g, &s, &kin);
        s = next;
        out.push((k as f64 * du, f.shear.x, s.status));
    }
    out
}

#[test]
fn shear_under_compression_peaks_softens_then_slides_at_mu2() {
    let p = cement();
    let g = geom(&p);
    let f_nc = 0.5 * p.limit_compressive_stress[0] * g.area;
    let ks = g.kn * p.shear_ratio();
    let peak = p.shear_strength * g.area + p.static_friction * f_nc;
    let u_l = peak / ks;
    let u_f = u_l * (1.0 + p.softening_shear);
    let curve = shear_curve(&p, &g, f_nc, 2.0 * u_f, 4000);
    let max = curve.iter().map(|c| c.1).fold(0.0, f64::max);
    // The peak is reached at a sample within one increment of u_s^l.
    assert!(
        (max - peak).abs() < 2.0 * ks * (2.0 * u_f / 4000.0),
        "{max} vs {peak}"
    );
    for &(u, f, status) in &curve {
        if u <= u_l {
            assert!((f - ks * u).abs() < 1e-9 * peak);
        } else if u < u_f - 1e-12 {
            let expected = peak * (u_f - u) / (u_f - u_l);
            assert!(
                (f - expected).abs() < 1e-6 * peak,
                "u {u:e}: {f} vs {expected}"
            );
            assert_eq!(status, BondStatus::Intact);
        } else if u > u_f * 1.01 {
            assert_eq!(status, BondStatus::BrokenShear);
            assert!((f - p.dynamic_friction * f_nc).abs() < 1e-9 * peak, "{f}");
        }
    }
}

#[test]
fn coupled_criterion_lowers_shear_strength_in_tension() {
    let mut p = cement();
    let g = geom(&p);
    let f_nt = p.tensile_strength * g.area;
    assert_eq!(
        shear_strength(&p, &g, 0.5 * f_nt),
        p.shear_strength * g.area
    );
    p.failure_criterion = FailureCriterion::Coupled;
    let s = shear_strength(&p, &g, 0.5 * f_nt);
    assert!((s - 0.5 * p.shear_strength * g.area).abs() < 1e-9 * s);
}

/// Pure normal compression by `delta` from d0, no shear, at rest.
fn compressed(delta: f64) -> BondKinematics {
    BondKinematics {
        normal_disp: -delta,
        normal_vel: 0.0,
        shear_increment: DVec3::ZERO,
    }
}

#[test]
fn compression_hardens_with_the_trilinear_slopes_and_keeps_plastic_set() {
    let p = cement();
    let g = geom(&p);
    let n1 = p.limit_compressive_stress[0] * g.area;
    let n2 = p.limit_compressive_stress[1] * g.area;
    let n3 = p.limit_compressive_stress[2] * g.area;
    let d1 = n1 / g.kn;
    let d2 = d1 + (n2 - n1) * p.young_reduction[0] / g.kn;
    let d3 = d2 + (n3 - n2) * p.young_reduction[1] / g.kn;
    // Load past LCS2 to halfway along the third branch, then unload to zero force.
    let delta_max = 0.5 * (d2 + d3);
    let mut s = BondState::default();
    let mut curve = Vec::new();
    for k in 0..=4000 {
        let delta = delta_max * k as f64 / 4000.0;
        let (f, next) = bond_law(&p, &g, &s, &compressed(delta));
        s = next;
        curve.push((delta, -f.normal_elastic));
    }
    let slope = |a: f64, b: f64| {
        let fa = compression_envelope(&p, &g, a);
        let fb = compression_envelope(&p, &g, b);
        (fb - fa) / (b - a)
    };
    let tol = 1e-9;
    assert!((slope(0.1 * d1, 0.9 * d1) / g.kn - 1.0).abs() < tol);
    assert!((slope(d1 * 1.01, d2 * 0.99) / (g.kn / p.young_reduction[0]) - 1.0).abs() < tol);
    assert!((slope(d2 * 1.01, d3 * 0.99) / (g.kn / p.young_reduction[1]) - 1.0).abs() < tol);
    assert!((slope(d3 * 1.01, d3 * 2.0) / (g.kn / p.young_reduction[2]) - 1.0).abs() < tol);
    // The path followed the envelope.
    for &(delta, f) in &curve {
        assert!((f - compression_envelope(&p, &g, delta)).abs() < 1e-9 * n3);
    }
    // Unloading with K_n0 (Eq. 52b): residual plastic compaction δ_max − F_max/K_n0.
    let f_max = compression_envelope(&p, &g, delta_max);
    let predicted = delta_max - f_max / g.kn;
    assert!((s.plastic_compaction - predicted).abs() < 1e-12 * delta_max);
    let mut prev = None;
    for k in 0..=1000 {
        let delta = delta_max - (delta_max - predicted) * k as f64 / 1000.0;
        let (f, next) = bond_law(&p, &g, &s, &compressed(delta));
        s = next;
        let force = -f.normal_elastic;
        if let Some((d0, f0)) = prev {
            let k_unload: f64 = (f0 - force) / (d0 - delta);
            assert!(
                (k_unload / g.kn - 1.0).abs() < 1e-6,
                "unloading slope {k_unload}"
            );
        }
        prev = Some((delta, force));
    }
    assert!(
        prev.unwrap().1.abs() < 1e-9 * f_max,
        "zero force at the plastic set"
    );
    assert!((s.plastic_compaction - predicted).abs() < 1e-12 * delta_max);
}

#[test]
fn a_broken_bond_carries_no_tension_but_compression_and_friction() {
    let p = cement();
    let g = geom(&p);
    let s = BondState {
        status: BondStatus::BrokenTension,
        damage_normal: 1.0,
        ..BondState::default()
    };
    let open = BondKinematics {
        normal_disp: 1e-6,
        normal_vel: 1.0,
        shear_increment: DVec3::new(1e-6, 0.0, 0.0),
    };
    let (f, _) = bond_law(&p, &g, &s, &open);
    assert_eq!(f.normal_total(), 0.0);
    assert_eq!(f.shear, DVec3::ZERO);
    let u = -1e-7;
    let closed = BondKinematics {
        normal_disp: u,
        normal_vel: 0.0,
        shear_increment: DVec3::new(1e-3, 0.0, 0.0),
    };
    let (f, _) = bond_law(&p, &g, &s, &closed);
    assert!((f.normal_elastic - g.kn * u).abs() < 1e-9 * g.kn * u.abs());
    assert!((f.shear.length() - p.dynamic_friction * g.kn * (-u)).abs() < 1e-9 * g.kn * (-u));
}

#[test]
fn the_authors_frozen_reading_keeps_a_broken_bonds_shear_force_uncapped() {
    // `post_failure_shear = "frozen"` (KRATOS DEM_Dempack as stored): the spring the failing
    // step left, neither loaded by the new increment nor capped by Coulomb, open or closed.
    let mut p = cement();
    p.post_failure_shear = PostFailureShear::Frozen;
    let g = geom(&p);
    let left = DVec3::new(2e-7, -1e-7, 0.0);
    let s = BondState {
        status: BondStatus::BrokenShear,
        damage_shear: 1.0,
        shear_disp: left,
        ..BondState::default()
    };
    let ks = g.kn * p.shear_ratio();
    for normal_disp in [1e-6, -1e-9] {
        let kin = BondKinematics {
            normal_disp,
            normal_vel: 0.0,
            shear_increment: DVec3::new(1e-3, 0.0, 0.0),
        };
        let (f, next) = bond_law(&p, &g, &s, &kin);
        assert_eq!(next.shear_disp, left);
        assert_eq!(f.shear, ks * left);
        // The paper's reading caps it (nothing when open, μ2·|F_n| when closed).
        p.post_failure_shear = PostFailureShear::Coulomb;
        let (c, _) = bond_law(&p, &g, &s, &kin);
        assert!(c.shear.length() <= p.dynamic_friction * (-f.normal_elastic).max(0.0) * 1.000001);
        p.post_failure_shear = PostFailureShear::Frozen;
    }
}

/// Compress a bond along the envelope to `delta` (on its plastic branch), then one more step
/// that both compresses further and shears by `du`; returns the shear force of that step and
/// of a second step that shears by `du` while unloading elastically.
fn shear_on_the_plastic_branch(p: &LawParams, g: &BondGeom, delta: f64, du: f64) -> (f64, f64) {
    let mut s = BondState::default();
    for k in 1..=400 {
        let (_, next) = bond_law(p, g, &s, &compressed(delta * k as f64 / 400.0));
        s = next;
    }
    let shear = |d: f64| BondKinematics {
        normal_disp: -d,
        normal_vel: 0.0,
        shear_increment: DVec3::new(du, 0.0, 0.0),
    };
    let (loading, next) = bond_law(p, g, &s, &shear(delta * 1.001));
    let (unloading, _) = bond_law(p, g, &next, &shear(delta * 0.999));
    (loading.shear.x, unloading.shear.x - loading.shear.x)
}

#[test]
fn plastic_shear_reading_sets_the_shear_tangent_on_the_plastic_branch() {
    let mut p = cement();
    let g = geom(&p);
    let ks = g.kn * p.shear_ratio();
    let n1 = p.limit_compressive_stress[0] * g.area;
    let n2 = p.limit_compressive_stress[1] * g.area;
    let d1 = n1 / g.kn;
    let d2 = d1 + (n2 - n1) * p.young_reduction[0] / g.kn;
    // On the second plastic branch (E_T = E0/YRC2), far below any shear strength.
    let delta = 1.2 * d2;
    let du = 1e-4 * d1;
    assert_eq!(
        compression_envelope_and_tangent(&p, &g, delta).1,
        1.0 / p.young_reduction[1]
    );
    assert_eq!(compression_envelope_and_tangent(&p, &g, 0.5 * d1).1, 1.0);

    // Eq. 42 only: the spring keeps K_s.
    assert_eq!(
        p.plastic_shear,
        PlasticShear::Authors,
        "the default reading"
    );
    p.plastic_shear = PlasticShear::StrengthOnly;
    let (loading, unloading) = shear_on_the_plastic_branch(&p, &g, delta, du);
    assert!((loading / (ks * du) - 1.0).abs() < 1e-9, "{loading}");
    assert!((unloading / (ks * du) - 1.0).abs() < 1e-9, "{unloading}");

    // Eqs. 36 + 53: K_s·E_T/E0 while loading plastically, K_s again on elastic unloading.
    p.plastic_shear = PlasticShear::Tangent;
    let (loading, unloading) = shear_on_the_plastic_branch(&p, &g, delta, du);
    let tangent = ks * du / p.young_reduction[1];
    assert!(
        (loading / tangent - 1.0).abs() < 1e-9,
        "{loading} vs {tangent}"
    );
    assert!((unloading / (ks * du) - 1.0).abs() < 1e-9, "{unloading}");
}

/// The shear spring's increment over Δu (the factor g of the plastic-shear reading) of a bond
/// along a normal path: compressed to each of `deltas` in turn (a leg of 200 steps), then one
/// step a hair further (1e-6·`du`·1e3) that shears by `du`.
fn shear_stiffness_along(p: &LawParams, g: &BondGeom, deltas: &[f64], du: f64) -> Vec<f64> {
    let mut s = BondState::default();
    let mut at = 0.0;
    let mut out = Vec::new();
    for &d in deltas {
        for k in 1..=200 {
            let (_, next) = bond_law(p, g, &s, &compressed(at + (d - at) * k as f64 / 200.0));
            s = next;
        }
        at = d;
        let before = s.shear_disp.x;
        let (_, next) = bond_law(
            p,
            g,
            &s,
            &BondKinematics {
                normal_disp: -(d + 1e-3 * du),
                normal_vel: 0.0,
                shear_increment: DVec3::new(du, 0.0, 0.0),
            },
        );
        out.push((next.shear_disp.x - before) / du);
        s = next;
    }
    out
}

#[test]
fn the_persistent_reading_keeps_the_crushed_shear_stiffness_through_unload_and_reload() {
    let mut p = cement();
    let g = geom(&p);
    let n1 = p.limit_compressive_stress[0] * g.area;
    let n2 = p.limit_compressive_stress[1] * g.area;
    let d1 = n1 / g.kn;
    let d2 = d1 + (n2 - n1) * p.young_reduction[0] / g.kn;
    let du = 1e-5 * d1;
    // Elastic, loaded onto the second plastic branch, unloaded to half of it, reloaded
    // below the largest compaction, then loaded past it.
    let path = [0.5 * d1, 1.2 * d2, 0.6 * d2, 1.1 * d2, 1.3 * d2];
    let yrc2 = 1.0 / p.young_reduction[1];

    p.plastic_shear = PlasticShear::Persistent;
    let g_ = shear_stiffness_along(&p, &g, &path, du);
    for (got, want) in g_.iter().zip([1.0, yrc2, yrc2, yrc2, yrc2]) {
        assert!((got - want).abs() < 1e-9, "persistent: {g_:?}");
    }
    // The plastic compaction tells the branch it was left on.
    let s = pull(&p, &g, &linspace(0.0, -1.2 * d2, 400)).1;
    assert_eq!(
        tangent_at_plastic_compaction(&p, &g, s.plastic_compaction),
        yrc2
    );
    assert_eq!(tangent_at_plastic_compaction(&p, &g, 0.0), 1.0);

    // The authors' code: the branch's slope while loading on it (the steps that take the bond
    // past its largest compaction), K_p/K_n0 = 1 below it.
    p.plastic_shear = PlasticShear::Authors;
    let a = shear_stiffness_along(&p, &g, &path, du);
    for (got, want) in a.iter().zip([1.0, yrc2, 1.0, 1.0, yrc2]) {
        assert!((got - want).abs() < 1e-9, "authors: {a:?}");
    }
}

#[test]
fn in_tension_the_authors_reading_scales_shear_by_the_intact_fraction() {
    let mut p = cement();
    p.plastic_shear = PlasticShear::Authors;
    let g = geom(&p);
    let u_l = p.tensile_strength * g.area / g.kn;
    // Open the bond halfway along its softening branch: d_n = 0.5.
    let u = u_l * (1.0 + 0.5 * p.softening_normal);
    let (_, s) = pull(&p, &g, &linspace(0.0, u, 400));
    assert!((s.damage_normal - 0.5).abs() < 1e-6, "{}", s.damage_normal);
    let du = 1e-5 * u_l;
    let (_, next) = bond_law(
        &p,
        &g,
        &s,
        &BondKinematics {
            normal_disp: u,
            normal_vel: 0.0,
            shear_increment: DVec3::new(du, 0.0, 0.0),
        },
    );
    assert!(((next.shear_disp.x - s.shear_disp.x) / du - 0.5).abs() < 1e-6);
}

#[test]
fn a_shifted_envelope_starts_yielding_a_shift_later_and_is_fig_10_from_there() {
    let p = cement();
    let g = geom(&p);
    let d1 = p.limit_compressive_stress[0] * g.area / g.kn;
    let shift = 0.5 * d1;
    // Unshifted it is Fig. 10 exactly.
    for delta in [0.3 * d1, 1.5 * d1, 40.0 * d1] {
        assert_eq!(
            shifted_envelope_and_tangent(&p, &g, delta, 0.0),
            compression_envelope_and_tangent(&p, &g, delta)
        );
    }
    // Shifted: elastic until LCS1·Ā + K_n0·shift, then the branches from (shift, K_n0·shift).
    let mut s = BondState {
        envelope_shift: shift,
        ..BondState::default()
    };
    for k in 1..=400 {
        let (_, next) = bond_law(&p, &g, &s, &compressed(2.0 * d1 * k as f64 / 400.0));
        s = next;
    }
    let (f, _) = bond_law(&p, &g, &s, &compressed(2.0 * d1));
    let expected = g.kn * shift + compression_envelope(&p, &g, 2.0 * d1 - shift);
    assert!((-f.normal_elastic - expected).abs() < 1e-9 * expected);
    assert!(s.plastic_compaction > 0.0);
    let (f, _) = bond_law(
        &p,
        &g,
        &BondState {
            envelope_shift: shift,
            ..BondState::default()
        },
        &compressed(2.0 * d1),
    );
    // In one step from rest the same point: the return is exact.
    assert!((-f.normal_elastic - expected).abs() < 1e-9 * expected);
    // Below the shifted limit a bond stays elastic where Fig. 10 would have yielded it.
    let (f, s1) = bond_law(
        &p,
        &g,
        &BondState {
            envelope_shift: shift,
            ..BondState::default()
        },
        &compressed(1.4 * d1),
    );
    assert!((-f.normal_elastic - g.kn * 1.4 * d1).abs() < 1e-9 * g.kn * d1);
    assert_eq!(s1.plastic_compaction, 0.0);
}
