//! The cost of one evaluation of the constitutive law, alone (no memory traffic of a real
//! step): `cargo bench --bench bond_law`. A plain timing loop (best of several rounds), so
//! the benchmark adds no crates to the build.

use demlab::model::*;
use glam::DVec3;
use std::hint::black_box;
use std::time::Instant;

/// The paper's cement (Tables 2 and 3), as `specimens/cement-ucs.toml` holds it.
fn cement() -> LawParams {
    *demlab::input::default_specimen().law()
}

/// The best time per call of `f` over `rounds` rounds of `calls` calls [ns].
fn best_ns(rounds: usize, calls: usize, mut f: impl FnMut()) -> f64 {
    (0..rounds)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..calls {
                f();
            }
            t.elapsed().as_secs_f64() * 1e9 / calls as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let p = cement();
    let r = 0.45e-3;
    let area = std::f64::consts::PI * r * r;
    let g = BondGeom {
        d0: 2.0 * r,
        area,
        kn: area * p.young_modulus / (2.0 * r),
        cn: 1.0,
    };
    // 1024 bonds in mixed states: elastic compression, tension, plastic, damaged, broken.
    let states: Vec<(BondState, BondKinematics)> = (0..1024)
        .map(|k| {
            let x = k as f64 / 1024.0;
            let mut s = BondState::default();
            if k % 7 == 0 {
                s.status = BondStatus::BrokenShear;
            }
            if k % 5 == 0 {
                s.damage_normal = 0.3;
            }
            (
                s,
                BondKinematics {
                    normal_disp: (x - 0.6) * 4e-6,
                    normal_vel: 1e-3,
                    shear_increment: DVec3::new(1e-9 * x, -2e-9, 0.0),
                },
            )
        })
        .collect();
    let per_1024 = best_ns(20, 200, || {
        let mut acc = 0.0;
        for (s, k) in &states {
            let (f, next) = bond_law(black_box(&p), black_box(&g), s, k);
            acc += f.normal_total() + next.damage_shear;
        }
        black_box(acc);
    });
    println!(
        "bond_law, mixed states: {:.2} ns per bond ({per_1024:.0} ns per 1024)",
        per_1024 / 1024.0
    );
    let n = DVec3::new(0.01, 0.02, 1.0).normalize();
    let rot = best_ns(20, 100_000, || {
        black_box(rotate_onto_plane(
            black_box(DVec3::new(1e-9, 2e-9, 0.0)),
            black_box(n),
            black_box(1e-7),
        ));
    });
    println!("rotate_onto_plane: {rot:.2} ns");
}
