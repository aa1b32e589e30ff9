//! A bond law beyond the paper's (`[bond_law] law = "bpm-rotational"`, LAMMPS' bpm/rotational)
//! runs a lab test through the same session, rigs and outputs: it breaks bonds, gives the same
//! bits on one and two threads, and a coefficient out of range is refused naming its field.
//! Its springs against their closed forms are the law file's unit tests.

use demlab::input::Specimen;
use demlab::session::{RunOptions, Session};
use std::path::Path;

fn specimen_text(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("specimens")
        .join(format!("{name}.toml"));
    std::fs::read_to_string(path).unwrap()
}

/// The 4,000-sphere file's direct tension at 600 spheres on `threads` threads: its samples'
/// bits and its summary.
fn tension(threads: usize) -> (Vec<u64>, demlab::lab::summary::Summary) {
    let spec = Specimen::parse(
        &specimen_text("cement-direct-tension-bpm"),
        "cement-direct-tension-bpm.toml",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut s = Session::new(
            spec,
            &RunOptions {
                spheres: Some(600),
                sample_every: Some(25),
                max_steps: Some(400_000),
                ..RunOptions::default()
            },
        )
        .unwrap();
        assert_eq!(s.world().bond_law().keyword(), "bpm-rotational");
        s.run_to_end().unwrap_or_else(|e| panic!("{e}"));
        let bits = s
            .samples()
            .iter()
            .flat_map(|x| [x.axial_stress_mpa.to_bits(), x.axial_strain.to_bits()])
            .collect();
        (bits, s.summary())
    })
}

#[test]
fn bpm_rotational_pulls_a_cylinder_apart_with_the_same_bits_on_any_thread_count() {
    let (one, summary) = tension(1);
    let (two, _) = tension(2);
    assert!(
        summary.finished,
        "the direct tension did not end at its break"
    );
    assert!(
        summary.peak_stress_mpa > 0.1,
        "peak {}",
        summary.peak_stress_mpa
    );
    assert!(summary.broken_bonds_tension + summary.broken_bonds_shear > 0);
    assert_eq!(one, two, "one and two threads differ");
}

#[test]
fn a_bpm_coefficient_out_of_range_is_refused_naming_it() {
    let good = specimen_text("cement-direct-tension-bpm");
    let refused = |text: String| Specimen::parse(&text, "bad.toml").unwrap_err().to_string();
    // A dashpot above critical, a spring given where the material sets each bond's, a field
    // the law does not have.
    let e = refused(good.replace("gnorm = 0.9", "gnorm = 1.5"));
    assert!(
        e.contains("bad.toml") && e.contains("bond_law.gnorm"),
        "{e}"
    );
    let e = refused(good.replace("from_material = true", "from_material = true\nKr = 5.9e6"));
    assert!(e.contains("bond_law.Kr"), "{e}");
    let e = refused(good.replace("from_material = true", "from_material = true\nKx = 5.9e6"));
    assert!(e.contains("Kx"), "{e}");
    let e = refused(good.replace("from_material = true\n", "Kr = -1.0\n"));
    assert!(e.contains("bond_law"), "{e}");
}
