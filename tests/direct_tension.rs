//! The direct tension test (a rig file, its specimen files and a registry line): a small
//! cement cylinder pulled by glued platens breaks in tension across its axis, near the bonds'
//! σ_t^f.
//!
//! Bands: measured at 1,200 spheres on seeds 1–3 (α 1.27 from Eq. 22 on this packing, whose
//! bond density makes the specimen 1.35 × E0 stiff): strength 5.52 / 5.61 / 5.57 MPa (1.15–1.17
//! σ_t^f), E in tension 5.10–5.14 GPa, the broken bonds' direction 1.4–6.1° off the axis, no
//! bond broken in shear but one.

use demlab::input::{Specimen, TestKind};
use demlab::session::{RunOptions, Session};
use std::path::Path;

const SPHERES: usize = 1200;

fn specimen(name: &str) -> Specimen {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("specimens")
        .join(format!("{name}.toml"));
    Specimen::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn run(spec: Specimen) -> Session {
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
    s.run_to_end().unwrap_or_else(|e| panic!("{e}"));
    assert!(s.summary().finished, "the test does not end");
    s
}

#[test]
fn the_direct_tension_files_load_as_the_registry_says() {
    for (name, spheres) in [
        ("cement-direct-tension", 42000),
        ("concrete-direct-tension", 13000),
    ] {
        let s = specimen(name);
        assert_eq!(s.test(), TestKind::DirectTension, "{name}");
        assert_eq!(s.test().label(), "direct tension");
        assert_eq!(
            s.file().packing.spheres,
            spheres,
            "{name}: the UCS cylinder's mesh"
        );
        assert_eq!(s.confinement(), 0.0, "{name}: no jacket");
    }
    // The keyword and its alias.
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-direct-tension.toml"),
    )
    .unwrap();
    let alias = text.replace("test = \"direct-tension\"", "test = \"dtt\"");
    assert_eq!(
        Specimen::parse(&alias, "alias").unwrap().test(),
        TestKind::DirectTension
    );
    // A direct tension test takes no confinement, and no disc.
    let confined = text.replace("[loading]", "[loading]\nconfinement_mpa = 1.0");
    let e = Specimen::parse(&confined, "confined.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("confined.toml"), "{e}");
    let disc = text
        .replace("shape = \"cylinder\"", "shape = \"disc\"")
        .replace("height_mm", "thickness_mm");
    let e = Specimen::parse(&disc, "disc.toml").unwrap_err().to_string();
    assert!(
        e.contains("geometry.shape") && e.contains("a direct tension test needs a \"cylinder\""),
        "{e}"
    );
}

#[test]
fn a_glued_cylinder_pulled_apart_breaks_in_tension_across_its_axis() {
    let spec = specimen("cement-direct-tension");
    let sigma_t = spec.law().tensile_strength / 1e6;
    let s = run(spec);
    let sum = s.summary();
    eprintln!("cement direct tension at {SPHERES}: {sum:?}");
    assert!(sum.finished);
    assert_eq!(sum.test, "direct tension");
    // The samples keep the lab's signs: tension is a negative axial stress and strain.
    let peak = s
        .samples()
        .iter()
        .map(|x| -x.axial_stress_mpa)
        .fold(0.0, f64::max);
    assert_eq!(peak, sum.peak_stress_mpa);
    assert!(s.samples().iter().all(|x| x.axial_strain <= 1e-12));
    // Near the bonds' strength: above it by the packing's stiffness over E0, below it by the
    // stress concentrations of a random packing.
    assert!(
        (0.8 * sigma_t..1.5 * sigma_t).contains(&sum.peak_stress_mpa),
        "peak {} against sigma_t {sigma_t}",
        sum.peak_stress_mpa
    );
    // Brittle: the test ended on the drop, well before its extension limit.
    let last = s.samples().last().unwrap();
    assert!(-last.axial_stress_mpa < 0.2 * sum.peak_stress_mpa);
    assert!(-last.axial_strain < 0.003);
    // The bonds broke in tension, across the axis.
    assert!(
        sum.broken_bonds_tension > 2 * sum.broken_bonds_shear,
        "{sum:?}"
    );
    let tilt = sum.figures["crack_tilt_deg"];
    assert!(tilt < 20.0, "crack tilt {tilt}");
    let height = sum.figures["crack_height_fraction"];
    assert!((0.0..1.0).contains(&height), "crack height {height}");
    // The modulus in tension, on the extensometer: the packing's (its bond density's) modulus.
    let e = sum.young_modulus_gpa.unwrap();
    assert!((0.8 * 3.8..1.6 * 3.8).contains(&e), "E {e}");
    let ratio = sum.figures["strength_over_bond_tensile_strength"];
    assert!((ratio - sum.peak_stress_mpa / sigma_t).abs() < 1e-12);
}
