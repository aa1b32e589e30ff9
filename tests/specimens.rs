//! Specimen files and packings: every file of the paper's tests loads; packings have the
//! geometry and density figures the model needs; bad input gets a clear message.

use demlab::input::{Specimen, SpecimenError, TestKind};
use demlab::packing::{Envelope, PackRequest, pack, stats};
use std::path::Path;

const FILES: &[(&str, TestKind, usize)] = &[
    ("cement-ucs", TestKind::Ucs, 42000),
    ("cement-triaxial-500psi", TestKind::Triaxial, 42000),
    ("cement-triaxial-1000psi", TestKind::Triaxial, 42000),
    ("cement-triaxial-2000psi", TestKind::Triaxial, 42000),
    ("cement-triaxial-4000psi", TestKind::Triaxial, 42000),
    ("cement-usc", TestKind::Usc, 16000),
    ("cement-bts", TestKind::Bts, 16000),
    ("concrete-ucs", TestKind::Ucs, 13000),
    ("concrete-triaxial-4.5mpa", TestKind::Triaxial, 13000),
    ("concrete-triaxial-9mpa", TestKind::Triaxial, 13000),
    ("concrete-triaxial-60mpa", TestKind::Triaxial, 13000),
    ("concrete-triaxial-40mpa-cycles", TestKind::Triaxial, 4000),
    ("concrete-bts", TestKind::Bts, 27000),
    ("shale-ucs", TestKind::Ucs, 37000),
    ("shale-bts", TestKind::Bts, 27000),
];

fn load(name: &str) -> Specimen {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("specimens")
        .join(format!("{name}.toml"));
    Specimen::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_paper_test_has_a_valid_specimen_file() {
    for &(name, kind, spheres) in FILES {
        let s = load(name);
        assert_eq!(s.name(), name);
        assert_eq!(s.test(), kind, "{name}");
        assert_eq!(
            s.file().packing.spheres,
            spheres,
            "{name}: the paper's count"
        );
        assert!((s.file().model.interaction_range - 0.1).abs() < 1e-12);
    }
    // Spot checks against the paper's tables.
    let c = load("cement-triaxial-4000psi");
    assert_eq!(c.law().limit_compressive_stress, [21e6, 23e6, 26e6]);
    assert!((c.confinement() - 4000.0 * demlab::input::PSI).abs() < 1e-6);
    let s = load("shale-ucs");
    assert_eq!(s.law().young_modulus, 30e9);
    assert_eq!(
        s.reference(demlab::input::Quantity::PeakStressMpa)
            .unwrap()
            .experiment,
        Some(50.0)
    );
    assert_eq!(
        s.reference(demlab::input::Quantity::PeakStressMpa)
            .unwrap()
            .paper_dem,
        Some(48.0)
    );
    let b = load("cement-bts");
    assert!((b.envelope().radius - 0.5 * 1.487 * 0.0254).abs() < 1e-5);
    assert!((b.envelope().height - 0.863 * 0.0254).abs() < 1e-5);
}

fn request(spheres: usize, seed: u64) -> PackRequest {
    PackRequest {
        envelope: Envelope {
            radius: 0.0127,
            height: 0.0508,
        },
        spheres,
        radius_ratio: 2.0,
        solid_fraction: 0.78,
        seed,
        max_overlap: demlab::packing::MAX_OVERLAP,
    }
}

#[test]
fn packing_fills_the_envelope_densely_with_flat_ends() {
    let req = request(3000, 5);
    let p = pack(&req).unwrap();
    assert_eq!(p.pos.len(), 3000);
    let env = req.envelope;
    for (x, r) in p.pos.iter().zip(&p.radius) {
        assert!(x.truncate().length() <= env.radius + 1e-12);
        assert!(x.z >= 0.0 && x.z <= env.height);
        // Every sphere inside the envelope (projection is exact up to round-off).
        assert!(x.truncate().length() + r <= env.radius * (1.0 + 1e-9));
        assert!(x.z - r >= -1e-12 && x.z + r <= env.height + 1e-12);
    }
    let s = stats(&p, &env, 0.1);
    eprintln!(
        "porosity {:.3}, N_c {:.2}, alpha {:.2}, max overlap {:.3}, skin {}",
        s.porosity, s.coordination, s.alpha, s.max_overlap, s.skin_spheres
    );
    // The targets, the paper's mesh (§5.1): porosity of the specimen volume 0.25–0.36
    // (the packer aims at 1 − 0.78 = 0.22; the mesh repair of the strongest overlaps shrinks a
    // few spheres, measured 0.25–0.27 from 3,000 to 42,000 spheres), N_c near 10 within β,
    // so α of Eq. 22 near 1.
    assert!(
        (0.24..0.30).contains(&s.porosity),
        "porosity {}",
        s.porosity
    );
    assert!(
        (9.0..10.5).contains(&s.coordination),
        "N_c {}",
        s.coordination
    );
    assert!((0.9..1.3).contains(&s.alpha), "alpha {}", s.alpha);
    assert!(s.max_overlap <= demlab::packing::MAX_OVERLAP + 1e-12);
    assert!(s.max_protrusion < 1e-9);
    assert_eq!(s.coordination_histogram.iter().sum::<usize>(), 3000);
    // Flat ends: spheres rest on both end planes.
    let bottom = p
        .pos
        .iter()
        .zip(&p.radius)
        .filter(|(x, r)| x.z - *r < 1e-9)
        .count();
    let top = p
        .pos
        .iter()
        .zip(&p.radius)
        .filter(|(x, r)| x.z + *r > env.height - 1e-9)
        .count();
    assert!(bottom > 30 && top > 30, "bottom {bottom}, top {top}");
    // The skin is the outer layer: about a fifth of a 3000-sphere cylinder.
    assert!(
        s.skin_spheres > 300 && s.skin_spheres < 1200,
        "{}",
        s.skin_spheres
    );
}

#[test]
fn packing_is_deterministic_for_a_seed_and_any_thread_count() {
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| pack(&request(1500, 9)).unwrap())
    };
    let a = run(1);
    let b = run(2);
    assert_eq!(a, b);
    let c = pack(&request(1500, 10)).unwrap();
    assert_ne!(a.pos, c.pos);
}

/// `text` with the line `key = ...` replaced by `key = value` (exactly one such line).
fn with_field(text: &str, key: &str, value: &str) -> String {
    let prefix = format!("{key} =");
    let mut found = 0;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with(&prefix) {
                found += 1;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert_eq!(found, 1, "{key} must appear once");
    out.join("\n")
}

/// `text` without the line `key = ...`.
fn without_field(text: &str, key: &str) -> String {
    let prefix = format!("{key} =");
    text.lines()
        .filter(|l| !l.trim_start().starts_with(&prefix))
        .collect::<Vec<_>>()
        .join("\n")
}

fn parse_err(text: &str) -> String {
    match Specimen::parse(text, "bad.toml") {
        Ok(_) => panic!("accepted a bad file"),
        Err(e) => e.to_string(),
    }
}

fn good() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-ucs.toml"))
        .unwrap()
}

#[test]
fn bad_specimen_files_get_messages_naming_file_field_and_range() {
    let base = good();
    assert!(Specimen::parse(&base, "good.toml").is_ok());

    let m = parse_err(&with_field(&base, "young_modulus_gpa", "-3.8"));
    assert!(
        m.contains("bad.toml") && m.contains("material.young_modulus_gpa") && m.contains("> 0"),
        "{m}"
    );

    let m = parse_err(&with_field(&base, "interaction_range", "0.7"));
    assert!(
        m.contains("model.interaction_range") && m.contains("<= 0.5"),
        "{m}"
    );

    let m = parse_err(&with_field(&base, "spheres", "0"));
    assert!(
        m.contains("packing.spheres") && m.contains("between 50"),
        "{m}"
    );

    let m = parse_err(&with_field(&base, "test", "\"shear-box\""));
    assert!(
        m.contains("bad.toml") && m.contains("line") && m.contains("ucs"),
        "{m}"
    );

    let m = parse_err(&with_field(
        &base,
        "poisson_ratio",
        "0.2\npoisson_ration = 0.2",
    ));
    assert!(m.contains("poisson_ration") && m.contains("line"), "{m}");

    let m = parse_err(&without_field(&base, "density_g_cc"));
    assert!(m.contains("density_g_cc") && m.contains("missing"), "{m}");

    let m = parse_err(&with_field(
        &base,
        "limit_compressive_stress_mpa",
        "[9.5, 9.0, 11.0]",
    ));
    assert!(
        m.contains("limit_compressive_stress_mpa") && m.contains("LCS1 <= LCS2"),
        "{m}"
    );

    let m = parse_err(&with_field(
        &base,
        "young_modulus_reduction",
        "[0.5, 9.0, 24.0]",
    ));
    assert!(
        m.contains("young_modulus_reduction[0]") && m.contains(">= 1"),
        "{m}"
    );

    let m = parse_err(&with_field(&base, "alpha", "\"auto\""));
    assert!(
        m.contains("model.alpha") && m.contains("from-packing"),
        "{m}"
    );

    let m = parse_err(&with_field(&base, "plastic_shear", "\"bogus\""));
    assert!(
        m.contains("model.plastic_shear") && m.contains("strength-only") && m.contains("tangent"),
        "{m}"
    );
    let tangent = Specimen::parse(
        &with_field(&base, "plastic_shear", "\"tangent\""),
        "tangent.toml",
    )
    .unwrap();
    assert_eq!(
        tangent.law().plastic_shear,
        demlab::model::PlasticShear::Tangent
    );
    assert_eq!(
        Specimen::parse(&base, "good.toml")
            .unwrap()
            .law()
            .plastic_shear,
        demlab::model::PlasticShear::Authors
    );

    let m = parse_err(&with_field(&base, "shape", "\"disc\""));
    assert!(m.contains("geometry"), "{m}");

    let m = parse_err("not = [valid");
    assert!(m.contains("bad.toml") && m.contains("line 1"), "{m}");

    match Specimen::load(Path::new("/nonexistent/specimen.toml")) {
        Err(SpecimenError::Read { file, .. }) => assert!(file.contains("nonexistent")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn voronoi_tributary_areas_tile_the_lateral_surface() {
    use demlab::lab::tributary_areas;
    use glam::DVec3;
    // A regular arrangement: 12 columns × 6 rows on a cylinder of radius 1, height 2.
    let (r, h) = (1.0, 2.0);
    let mut pos = Vec::new();
    for row in 0..6 {
        for col in 0..12 {
            let th = (col as f64 + 0.5 * (row % 2) as f64) / 12.0 * std::f64::consts::TAU;
            pos.push(DVec3::new(th.cos(), th.sin(), (row as f64 + 0.5) / 6.0 * h));
        }
    }
    pos.push(DVec3::new(0.0, 0.0, 1.0)); // an interior sphere: not skin
    let mut skin = vec![true; 72];
    skin.push(false);
    let areas = tributary_areas(&pos, &skin, r, h);
    let lateral = std::f64::consts::TAU * r * h;
    let total: f64 = areas.iter().sum();
    assert!(
        (total - lateral).abs() < 1e-9 * lateral,
        "{total} vs {lateral}"
    );
    assert_eq!(areas[72], 0.0);
    // Equal cells in a regular pattern, to the sampling resolution (8 samples per cell edge).
    let mean = lateral / 72.0;
    for a in &areas[..72] {
        assert!((a / mean - 1.0).abs() < 0.15, "{a} vs {mean}");
    }
}

#[test]
fn the_confinement_transfer_is_checked() {
    let base = good();
    assert!(
        Specimen::parse(
            &with_field(
                &base,
                "platen_friction",
                "0.3\nconfinement_transfer = \"voronoi\""
            ),
            "v.toml"
        )
        .is_ok()
    );
    let m = parse_err(&with_field(
        &base,
        "platen_friction",
        "0.3\nconfinement_transfer = \"hydraulic\"",
    ));
    assert!(
        m.contains("loading.confinement_transfer") && m.contains("voronoi"),
        "{m}"
    );
}

#[test]
fn a_larger_overlap_allowance_packs_denser_with_more_bonds() {
    // The lever of `packing.max_overlap` (see the issue note on N_c): the default request
    // (solid fraction 0.78, 9 % overlaps allowed) must come out denser and better connected
    // than a random close packing with small overlaps (0.64, 5 %), the overlaps of each
    // within its allowance and β.
    let dense = request(3000, 11);
    let base = PackRequest {
        solid_fraction: 0.64,
        max_overlap: 0.05,
        ..dense
    };
    let env = base.envelope;
    let a = stats(&pack(&base).unwrap(), &env, 0.1);
    let b = stats(&pack(&dense).unwrap(), &env, 0.1);
    assert!(
        b.porosity < a.porosity - 0.05,
        "{} vs {}",
        b.porosity,
        a.porosity
    );
    assert!(
        b.coordination > a.coordination + 0.5,
        "{} vs {}",
        b.coordination,
        a.coordination
    );
    assert!(
        b.max_overlap <= 0.09 + 1e-9 && a.max_overlap <= 0.05 + 1e-9,
        "{} {}",
        b.max_overlap,
        a.max_overlap
    );
    assert_ne!(base.cache_key(), dense.cache_key());
}

#[test]
fn an_overlap_allowance_at_or_beyond_beta_is_refused() {
    let text =
        demlab::input::DEFAULT_SPECIMEN_TOML.replace("max_overlap = 0.09", "max_overlap = 0.1");
    let err = demlab::input::Specimen::parse(&text, "dense.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("dense.toml") && err.contains("packing.max_overlap"),
        "{err}"
    );
}

#[test]
fn the_lcs_table_follows_the_confinement_of_a_run() {
    use demlab::input::PSI;
    use demlab::input::lcs_at_confinement;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens");
    let s500 = Specimen::load(&dir.join("cement-triaxial-500psi.toml")).unwrap();
    let rows = &s500.file().material.limit_compressive_stress_by_confinement;
    assert_eq!(rows.len(), 5);
    // Table 3 below the jacket pressure, Table 4 beyond 4000 psi, linear between rows.
    assert_eq!(lcs_at_confinement(rows, 0.0), Some([8.5, 9.0, 11.0]));
    assert_eq!(
        lcs_at_confinement(rows, 8000.0 * PSI),
        Some([21.0, 23.0, 26.0])
    );
    let mid = lcs_at_confinement(rows, 750.0 * PSI).unwrap();
    for (got, want) in mid.iter().zip([9.75, 11.0, 13.5]) {
        assert!((got - want).abs() < 1e-9, "{mid:?}");
    }
    assert_eq!(lcs_at_confinement(&[], 1e6), None);

    // A run of the 500 psi file at 2000 psi takes Table 4's 2000 psi row, as the 2000 psi
    // file does.
    let moved = s500.with_loading(Some(2000.0 * PSI / 1e6), None).unwrap();
    let s2000 = Specimen::load(&dir.join("cement-triaxial-2000psi.toml")).unwrap();
    for i in 0..3 {
        let (a, b) = (
            moved.law().limit_compressive_stress[i],
            s2000.law().limit_compressive_stress[i],
        );
        assert!((a - b).abs() < 1e-6 * b, "{a} vs {b}");
    }
    assert!((moved.confinement() - s2000.confinement()).abs() < 1e-6);
    // Files without a table keep their one row at any confinement.
    let concrete = Specimen::load(&dir.join("concrete-triaxial-9mpa.toml")).unwrap();
    let c60 = concrete.with_loading(Some(60.0), None).unwrap();
    assert_eq!(
        c60.law().limit_compressive_stress,
        concrete.law().limit_compressive_stress
    );

    // The file's own row must agree with its table; rows must be sorted.
    let base = good();
    let refused = |text: &str, needles: &[&str]| {
        let m = parse_err(text);
        assert!(needles.iter().all(|n| m.contains(n)), "{m}");
    };
    refused(
        &with_field(&base, "limit_compressive_stress_mpa", "[9.0, 9.0, 11.0]"),
        &["material.limit_compressive_stress_by_confinement", "agree"],
    );
    let unsorted = base.replace("{ confinement_psi = 1000,", "{ confinement_psi = 400,");
    assert_ne!(unsorted, base);
    refused(
        &unsorted,
        &["limit_compressive_stress_by_confinement[2]", "sorted"],
    );
}
