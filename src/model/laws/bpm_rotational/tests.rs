//! The springs of `bpm-rotational` against their closed forms, one displacement at a time.

use super::*;

const D0: f64 = 2e-3;

/// Every coefficient 1 in SI but the strengths (never reached) and no damping.
fn law() -> BpmRotational {
    BpmRotational {
        kr: 3.0e6,
        ks: 1.0e6,
        kt: 2.0,
        kb: 5.0,
        fcr: 1e30,
        fcs: 1e30,
        tct: 1e30,
        tcb: 1e30,
        gnorm: 0.0,
        gslide: 0.0,
        groll: 0.0,
        gtwist: 0.0,
        smooth: false,
        normalize: false,
        breaks: true,
        after_break: AfterBreak::None,
        from_material: false,
    }
}

/// Sphere i at the origin, j at `xj`, orientations `qi`, `qj`, at rest.
fn bodies(xj: DVec3, qi: DQuat, qj: DQuat) -> PairBodies {
    PairBodies {
        pos: [DVec3::ZERO, xj],
        vel: [DVec3::ZERO; 2],
        omega: [DVec3::ZERO; 2],
        orientation: [qi, qj],
        radius: [1e-3; 2],
        mass: [7e-6; 2],
    }
}

/// The reference of a bond along z of length D0: x_i − x_j.
fn r0() -> DVec3 {
    DVec3::new(0.0, 0.0, -D0)
}

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).length() <= tol * b.length().max(1e-12)
}

#[test]
fn a_stretch_pulls_with_kr_times_the_extension_and_no_torque() {
    let du = 1e-6;
    let b = bodies(
        DVec3::new(0.0, 0.0, D0 + du),
        DQuat::IDENTITY,
        DQuat::IDENTITY,
    );
    let e = law().elastic(&b, r0());
    // i pulls j back toward itself (−z) with K_r·Δu.
    assert!(close(
        e.force_i_on_j,
        DVec3::new(0.0, 0.0, -3.0e6 * du),
        1e-9
    ));
    assert!(e.torque_on_i.length() < 1e-15 && e.torque_on_j.length() < 1e-15);
    assert!(e.tensile);
}

#[test]
fn a_sideways_shift_gives_ks_times_length_times_angle() {
    let u = 1e-5;
    let xj = DVec3::new(u, 0.0, D0);
    let b = bodies(xj, DQuat::IDENTITY, DQuat::IDENTITY);
    let e = law().elastic(&b, r0());
    let r = xj.length();
    let gamma = (u / D0).atan();
    // Shear along −x on j (back toward the reference), K_s·|r|·γ; the normal part K_r·(|r| − d0).
    let n = -xj / r;
    let shear = e.force_i_on_j - e.force_i_on_j.dot(n) * n;
    let expected = 1.0e6 * r * gamma;
    assert!(
        (shear.length() - expected).abs() <= 1e-9 * expected,
        "{shear} against {expected}"
    );
    assert!(shear.x < 0.0);
    assert!((e.force_i_on_j.dot(n) - 3.0e6 * (r - D0)).abs() < 1e-9 * expected);
}

#[test]
fn a_twist_about_the_bond_resists_with_kt_times_the_angle() {
    let psi = 0.01;
    let twist = DQuat::from_axis_angle(DVec3::Z, psi);
    let b = bodies(DVec3::new(0.0, 0.0, D0), twist, DQuat::IDENTITY);
    let e = law().elastic(&b, r0());
    // Sphere i turned by +ψ about z: its torque is −K_t·ψ about z, j's the opposite.
    assert!(close(e.torque_on_i, DVec3::new(0.0, 0.0, -2.0 * psi), 1e-9));
    assert!(close(e.torque_on_j, DVec3::new(0.0, 0.0, 2.0 * psi), 1e-9));
    assert!(e.force_i_on_j.length() < 1e-12);
}

#[test]
fn a_bend_resists_with_kb_times_the_angle() {
    let theta = 0.01;
    // Only the bending moment can break the bond: B = |T_b|/T_cb.
    let law = BpmRotational { tcb: 1.0, ..law() };
    let bend = DQuat::from_axis_angle(DVec3::X, theta);
    let b = bodies(DVec3::new(0.0, 0.0, D0), bend, DQuat::IDENTITY);
    let e = law.elastic(&b, r0());
    assert!(
        (e.breaking - 5.0 * theta).abs() < 1e-9,
        "B = {}",
        e.breaking
    );
    // The torque on i turns it back about x.
    assert!(e.torque_on_i.x < 0.0, "{}", e.torque_on_i);
}

#[test]
fn a_rigid_rotation_of_the_pair_loads_nothing() {
    // Both spheres turned with the bond: an objective law sees no deformation.
    let q = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.7);
    let xj = q * DVec3::new(0.0, 0.0, D0);
    let e = law().elastic(&bodies(xj, q, q), r0());
    assert!(e.force_i_on_j.length() < 1e-6, "{}", e.force_i_on_j);
    assert!(e.torque_on_i.length() < 1e-9 && e.torque_on_j.length() < 1e-9);
}

#[test]
fn the_bond_breaks_at_b_one_and_compression_holds_it() {
    let fcr = 3.0;
    let law = BpmRotational { fcr, ..law() };
    let geom = BondGeom {
        d0: D0,
        area: 1e-6,
        kn: 3.0e6,
        cn: 0.0,
    };
    let contact = *crate::input::default_specimen().law();
    let step = |dz: f64, state: &mut BondState| {
        let b = bodies(
            DVec3::new(0.0, 0.0, D0 + dz),
            DQuat::IDENTITY,
            DQuat::IDENTITY,
        );
        let inc = PairIncrement {
            n: DVec3::Z,
            d: D0 + dz,
            normal_vel: 0.0,
            shear_increment: DVec3::ZERO,
            twist: 0.0,
        };
        let h = law.history_at_creation(&bodies(
            DVec3::new(0.0, 0.0, D0),
            DQuat::IDENTITY,
            DQuat::IDENTITY,
        ));
        law.evaluate(&contact, &geom, &b, &inc, &h, state, 1e-7)
    };
    let mut s = BondState::default();
    // F_r = F_cr·0.99: intact, the force on i toward j.
    let f = step(0.99 * fcr / 3.0e6, &mut s);
    assert_eq!(s.status, BondStatus::Intact);
    assert!((f.force_on_i.z - 0.99 * fcr).abs() < 1e-9);
    // Compressed far past F_cr in magnitude: B < 0 is held at 0, intact.
    step(-10.0 * fcr / 3.0e6, &mut s);
    assert_eq!(s.status, BondStatus::Intact);
    let f = step(1.01 * fcr / 3.0e6, &mut s);
    assert_eq!(s.status, BondStatus::BrokenTension);
    assert_eq!(f, PairLoads::default());
}

#[test]
fn smoothing_scales_the_loads_by_one_minus_b_to_the_fourth() {
    let law = BpmRotational {
        fcr: 1.0,
        smooth: true,
        ..law()
    };
    let geom = BondGeom {
        d0: D0,
        area: 1e-6,
        kn: 3.0e6,
        cn: 0.0,
    };
    let contact = *crate::input::default_specimen().law();
    let dz = 0.5 / 3.0e6;
    let b = bodies(
        DVec3::new(0.0, 0.0, D0 + dz),
        DQuat::IDENTITY,
        DQuat::IDENTITY,
    );
    let inc = PairIncrement {
        n: DVec3::Z,
        d: D0 + dz,
        normal_vel: 0.0,
        shear_increment: DVec3::ZERO,
        twist: 0.0,
    };
    let mut s = BondState::default();
    let f = law.evaluate(
        &contact,
        &geom,
        &b,
        &inc,
        &[D0, 0.0, 0.0, -D0],
        &mut s,
        1e-7,
    );
    // B = 0.5: the 0.5 N pull times 1 − 0.5⁴.
    assert!(
        (f.force_on_i.z - 0.5 * (1.0 - 0.0625)).abs() < 1e-9,
        "{}",
        f.force_on_i
    );
}

#[test]
fn the_normal_dashpot_opposes_the_opening_speed() {
    let law = BpmRotational {
        gnorm: 7.0,
        ..law()
    };
    let mut b = bodies(DVec3::new(0.0, 0.0, D0), DQuat::IDENTITY, DQuat::IDENTITY);
    b.vel[1] = DVec3::new(0.0, 0.0, 0.01);
    let mut e = law.elastic(&b, r0());
    law.damp(&b, &mut e);
    // j moving away at 0.01 m/s: i holds it back with γ_norm·0.01.
    assert!(close(e.force_i_on_j, DVec3::new(0.0, 0.0, -0.07), 1e-12));
}

#[test]
fn coefficients_out_of_range_name_the_field() {
    let bad = BpmRotational { kr: 0.0, ..law() };
    assert_eq!(bad.check().unwrap_err().field, "bond_law.Kr");
    let bad = BpmRotational {
        groll: -1.0,
        ..law()
    };
    assert_eq!(bad.check().unwrap_err().field, "bond_law.groll");
    assert!(law().check().is_ok());
}

#[test]
fn a_broken_bond_pushes_only_when_closer_than_its_rest_distance() {
    // The spheres overlap at rest (d0 < r_i + r_j, as demlab's packings do): broken, the bond
    // is the paper's contact from d0, so at d0 it carries nothing and closer it pushes K_n·δ.
    let law = BpmRotational {
        after_break: AfterBreak::Contact,
        ..law()
    };
    let geom = BondGeom {
        d0: 0.95 * D0,
        area: 1e-6,
        kn: 3.0e6,
        cn: 0.0,
    };
    let contact = *crate::input::default_specimen().law();
    let at = |d: f64| {
        let mut s = BondState {
            status: BondStatus::BrokenTension,
            ..BondState::default()
        };
        let inc = PairIncrement {
            n: DVec3::Z,
            d,
            normal_vel: 0.0,
            shear_increment: DVec3::ZERO,
            twist: 0.0,
        };
        let b = bodies(DVec3::new(0.0, 0.0, d), DQuat::IDENTITY, DQuat::IDENTITY);
        law.evaluate(&contact, &geom, &b, &inc, &[0.0; 4], &mut s, 1e-7)
    };
    assert_eq!(at(0.95 * D0).force_on_i, DVec3::ZERO);
    let delta = 1e-7;
    let f = at(0.95 * D0 - delta).force_on_i;
    // On i, away from j (−z).
    assert!((f.z + 3.0e6 * delta).abs() < 1e-9, "{f}");
}

#[test]
fn from_material_makes_each_bond_a_beam_of_its_section() {
    let material = *crate::input::default_specimen().law();
    let law = BpmRotational {
        kr: 0.0,
        ks: 0.0,
        kt: 0.0,
        kb: 0.0,
        fcr: 0.0,
        fcs: 0.0,
        tct: 0.0,
        tcb: 0.0,
        from_material: true,
        ..law()
    };
    assert!(law.check().is_ok());
    let r = 1e-3;
    let area = std::f64::consts::PI * r * r;
    let g = BondGeom {
        d0: 2.0 * r,
        area,
        kn: crate::model::normal_stiffness(area, material.young_modulus, 2.0 * r),
        cn: 0.0,
    };
    let pair = bodies(DVec3::new(0.0, 0.0, D0), DQuat::IDENTITY, DQuat::IDENTITY);
    let b = law.for_bond(&material, &g, &pair);
    // K_r is the paper's K_n; the bending spring E0·(π r⁴/4)/d0; F_cr = σ_t·πr².
    assert!((b.kr - g.kn).abs() <= 1e-12 * g.kn);
    let kb = material.young_modulus * std::f64::consts::PI * r.powi(4) / 4.0 / (2.0 * r);
    assert!((b.kb - kb).abs() <= 1e-9 * kb, "{} against {kb}", b.kb);
    assert!((b.fcr - material.tensile_strength * area).abs() <= 1e-9 * b.fcr);
    let tcb = material.tensile_strength * std::f64::consts::PI * r.powi(3) / 4.0;
    assert!((b.tcb - tcb).abs() <= 1e-9 * tcb);
    let given = BpmRotational { kr: 1.0, ..law };
    assert_eq!(given.check().unwrap_err().field, "bond_law.Kr");
    // The normal dashpot a fraction of the pair's critical: 2ξ√(m_ij K_r), m_ij = m/2.
    let c = 2.0 * law.gnorm * (3.5e-6 * b.kr).sqrt();
    assert!((b.gnorm - c).abs() <= 1e-12 * c, "{} against {c}", b.gnorm);
    let over = BpmRotational { groll: 1.5, ..law };
    assert_eq!(over.check().unwrap_err().field, "bond_law.groll");
}
