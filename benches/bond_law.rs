//! The cost of one evaluation of the constitutive law, alone (no memory traffic of a real
//! step): `cargo bench --bench bond_law`.

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use demlab::law::*;
use glam::DVec3;

/// The paper's cement (Tables 2 and 3), as `specimens/cement-ucs.toml` holds it.
fn cement() -> LawParams {
    demlab::specimen::default_specimen().law
}

fn bench(c: &mut Criterion) {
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
    c.bench_function("bond_law x1024 (mixed states)", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (s, k) in &states {
                let (f, next) = bond_law(black_box(&p), black_box(&g), s, k);
                acc += f.normal_total() + next.damage_shear;
            }
            black_box(acc)
        })
    });
    c.bench_function("rotate_onto_plane", |b| {
        let n = DVec3::new(0.01, 0.02, 1.0).normalize();
        b.iter(|| {
            rotate_onto_plane(
                black_box(DVec3::new(1e-9, 2e-9, 0.0)),
                black_box(n),
                black_box(1e-7),
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
