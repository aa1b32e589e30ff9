//! The command line as a user meets it: bad input exits non-zero with a message, no panic.

use std::process::Command;

fn demlab() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_demlab"));
    c.env(
        "DEMLAB_CACHE",
        std::env::temp_dir().join("demlab-test-cache"),
    );
    c
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("demlab-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Assert that a command succeeded, showing its stderr when not.
fn assert_success(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_bad_specimen_file_exits_non_zero_with_the_field_named() {
    let dir = scratch("cli");
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specimens/cement-ucs.toml"
    ))
    .unwrap()
    .lines()
    .map(|l| {
        if l.starts_with("poisson_ratio") {
            "poisson_ratio = 0.7"
        } else {
            l
        }
    })
    .collect::<Vec<_>>()
    .join("\n");
    assert!(text.contains("poisson_ratio = 0.7"));
    std::fs::write(&bad, text).unwrap();
    let out = demlab().arg("run").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("material.poisson_ratio"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");

    let out = demlab()
        .arg("run")
        .arg(dir.join("missing.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.toml"));
}

#[test]
fn affine_writes_the_uniform_strain_curve_of_a_usc_and_refuses_a_ucs() {
    let dir = scratch("affine");
    let csv = dir.join("a.csv");
    let out = demlab()
        .args([
            "affine",
            concat!(env!("CARGO_MANIFEST_DIR"), "/specimens/cement-usc.toml"),
            "--spheres",
            "800",
            "--steps",
            "120",
            "--directions",
            "500",
            "--csv",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    assert_success(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    for key in ["bond density", "elastic", "differential", "2-5 % strain"] {
        assert!(stdout.contains(key), "{key} missing in:\n{stdout}");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("axial_strain,axial_stress_mpa,lateral_stress_mpa,"));
    assert_eq!(text.lines().count(), 122);
    // The USC is strain-driven and hardens (Fig. 12): at 12 % well above the stress at 1 %.
    let axial: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(axial[120] > 1.5 * axial[10], "{axial:?}");

    let out = demlab()
        .args([
            "affine",
            concat!(env!("CARGO_MANIFEST_DIR"), "/specimens/cement-ucs.toml"),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cement-ucs.toml") && stderr.contains("usc"),
        "{stderr}"
    );
}

#[test]
fn pack_writes_the_spheres_and_reports_the_figures() {
    let dir = scratch("pack");
    let csv = dir.join("p.csv");
    let out = demlab()
        .args([
            "pack",
            concat!(env!("CARGO_MANIFEST_DIR"), "/specimens/cement-bts.toml"),
            "--spheres",
            "800",
            "--out",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    assert_success(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    for key in [
        "porosity",
        "N_c",
        "alpha (Eq.22)",
        "max overlap",
        "max gap",
        "skin spheres",
    ] {
        assert!(stdout.contains(key), "{key} missing in:\n{stdout}");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().next(), Some("x,y,z,r,skin"));
    assert_eq!(text.lines().count(), 801);
}

#[test]
fn run_saves_a_frame_that_render_draws_from_another_camera() {
    let dir = scratch("render");
    let frame = dir.join("f.json");
    let out = demlab()
        .args([
            "run",
            concat!(env!("CARGO_MANIFEST_DIR"), "/specimens/cement-bts.toml"),
            "--spheres",
            "500",
            "--max-steps",
            "400",
        ])
        .arg("--csv")
        .arg(dir.join("r.csv"))
        .arg("--summary")
        .arg(dir.join("r.json"))
        .arg("--frame")
        .arg(&frame)
        .output()
        .unwrap();
    assert_success(&out);
    let png = dir.join("oblique.png");
    let out = demlab()
        .arg("render")
        .arg(&frame)
        .args([
            "--yaw",
            "30",
            "--pitch",
            "40",
            "--section",
            "--field",
            "axial-stress",
            "--width",
            "640",
            "--height",
            "480",
        ])
        .arg("--out")
        .arg(&png)
        .output()
        .unwrap();
    assert_success(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("500 spheres"));
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (640, 480));

    // A frame that is not one: the file is named, no panic.
    std::fs::write(dir.join("bad.json"), "{\"positions\": 3}").unwrap();
    let out = demlab()
        .arg("render")
        .arg(dir.join("bad.json"))
        .arg("--out")
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.json") && !err.contains("panicked"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn validate_over_seeds_reports_the_mean_and_the_range() {
    let dir = scratch("validate");
    let specimens = dir.join("specimens");
    std::fs::create_dir_all(&specimens).unwrap();
    // The shale UCS at 600 spheres: the smallest of the paper's tests that still breaks.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specimens/shale-ucs.toml"
    ))
    .unwrap()
    .lines()
    .map(|l| {
        if l.starts_with("spheres") {
            "spheres = 600".to_string()
        } else {
            l.to_string()
        }
    })
    .collect::<Vec<_>>()
    .join("\n");
    std::fs::write(specimens.join("shale-ucs.toml"), text).unwrap();
    let json = dir.join("rows.json");
    // `demlab validate ARGS --only shale-ucs` on the folder, the rows to `json`.
    let validate = |args: &[&str]| {
        demlab()
            .arg("validate")
            .args(args)
            .args(["--only", "shale-ucs", "--specimens"])
            .arg(&specimens)
            .arg("--json")
            .arg(&json)
            .output()
            .unwrap()
    };
    let out = validate(&["--quick", "--seeds", "2"]);
    assert_success(&out);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("2 seeds"), "{table}");
    let rows: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(rows.len(), 2, "peak and modulus rows");
    for r in &rows {
        assert_eq!(r["seeds"], 2);
        assert_eq!(r["spheres"], 600);
        let (lo, mean, hi) = (
            r["demlab_min"].as_f64().unwrap(),
            r["demlab"].as_f64().unwrap(),
            r["demlab_max"].as_f64().unwrap(),
        );
        // Two packings give two different values, the mean between them.
        assert!(lo < mean && mean < hi, "{r}");
        let e = r["experiment"].as_f64().unwrap();
        let err = r["error_pct"].as_f64().unwrap();
        assert!((err - 100.0 * (mean - e) / e).abs() < 1e-9);
    }
    let out = demlab()
        .args(["validate", "--seeds", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "clap refuses 0 seeds");

    // A convergence study: the file's count times the scale.
    let out = validate(&["--spheres-scale", "0.5"]);
    assert_success(&out);
    let rows: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(rows.iter().all(|r| r["spheres"] == 300), "{rows:?}");
    // A scaled count outside the packing's range is refused before any run, the file named.
    let out = validate(&["--spheres-scale", "0.05"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("shale-ucs.toml") && err.contains("30") && !err.contains("panicked"),
        "{err}"
    );
    let out = demlab()
        .args(["validate", "--quick", "--spheres-scale", "2"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "clap refuses --quick with a scale"
    );
}

#[test]
fn confinement_can_be_set_from_the_command_line() {
    let dir = scratch("confinement");
    let json = dir.join("s.json");
    let out = demlab()
        .args(["run", "specimens/cement-triaxial-500psi.toml"])
        .args([
            "--spheres",
            "300",
            "--max-steps",
            "300",
            "--confinement-mpa",
            "13.79",
        ])
        .arg("--csv")
        .arg(dir.join("s.csv"))
        .arg("--summary")
        .arg(&json)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_success(&out);
    let sum: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(
        (sum["confinement_mpa"].as_f64().unwrap() - 13.79).abs() < 1e-9,
        "{sum}"
    );

    let out = demlab()
        .args(["run", "specimens/cement-bts.toml", "--confinement-mpa", "1"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cement-bts.toml") && err.contains("confining"),
        "{err}"
    );
}

#[test]
fn a_bond_kernel_that_does_not_exist_is_refused_by_name() {
    let out = demlab()
        .env("DEMLAB_BOND_KERNEL", "avx9")
        .args(["bench", "--spheres", "200", "--steps", "1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("DEMLAB_BOND_KERNEL") && err.contains("scalar, avx2 or avx512"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bench_names_the_bond_kernel_it_ran() {
    let out = demlab()
        .env("DEMLAB_BOND_KERNEL", "scalar")
        .args(["bench", "--spheres", "200", "--steps", "2"])
        .output()
        .unwrap();
    assert_success(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("bond kernel        scalar"), "{text}");
}

#[test]
fn a_calibration_inside_the_packings_noise_exits_non_zero_and_leaves_drafts() {
    // The case at a tenth of its count: one seed, a 2 % tolerance, where one packing
    // scatters a BTS by far more.
    let dir = scratch("calibrate-noise");
    let out = demlab()
        .args([
            "calibrate",
            "--ucs",
            "specimens/concrete-ucs.toml",
            "--bts",
            "specimens/concrete-bts.toml",
            "--spheres",
            "300",
            "--seeds",
            "1",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stdout}\n{stderr}");
    // Every target lies inside its noise at this count: left out, none fitted, none resolved.
    assert!(stdout.contains("already inside its noise"), "{stdout}");
    assert!(
        stdout.contains("or more spheres would resolve it"),
        "{stdout}"
    );
    assert!(stderr.contains("are drafts"), "{stderr}");
    let draft = std::fs::read_to_string(dir.join("concrete-ucs.toml")).unwrap();
    assert!(draft.contains("NOT converged"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sweep_writes_each_runs_files_the_table_and_the_picture() {
    let dir = scratch("sweep");
    let out = demlab()
        .args([
            "sweep",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/specimens/cement-triaxial-500psi.toml"
            ),
            "--confinement-psi",
            "0,2000",
            "--spheres",
            "400",
            "--threads",
            "1",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert_success(&out);
    for stem in [
        "cement-triaxial-500psi-0psi",
        "cement-triaxial-500psi-2000psi",
    ] {
        for end in [".csv", ".json", "_section.png"] {
            assert!(dir.join(format!("{stem}{end}")).exists(), "{stem}{end}");
        }
    }
    let table = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2);
    // The confinement raises the strength; each run says where it broke.
    let peak = |r: &Vec<&str>| r[2].parse::<f64>().unwrap();
    assert!(peak(&rows[1]) > peak(&rows[0]), "{table}");
    for r in &rows {
        let local: f64 = r[4].parse().unwrap();
        assert!((1.0 / 3.0 - 1e-9..=1.0).contains(&local), "{table}");
        // And what its band did: a volumetric strain of a few per cent at most either way.
        let dilation: f64 = r[6].parse().unwrap();
        assert!(dilation.abs() < 0.2, "{table}");
    }
    let png = image::open(dir.join("sweep.png")).unwrap();
    assert!(png.width() >= 600 && png.height() > 520);
    // A disc takes no confinement: refused by name, no panic.
    let bts = demlab()
        .args([
            "sweep",
            concat!(env!("CARGO_MANIFEST_DIR"), "/specimens/cement-bts.toml"),
            "--confinement-psi",
            "0",
        ])
        .output()
        .unwrap();
    assert!(!bts.status.success());
    assert!(String::from_utf8_lossy(&bts.stderr).contains("takes no confinement"));
}

#[test]
fn a_sequence_of_sections_lands_at_its_strains_in_one_picture() {
    let dir = scratch("sequence");
    let out = demlab()
        .args([
            "run",
            concat!(env!("CARGO_MANIFEST_DIR"), "/specimens/cement-ucs.toml"),
            "--spheres",
            "400",
            "--threads",
            "1",
            "--max-strain",
            "0.004",
            "--sequence-strains",
            "0.3,0.1,0.2",
        ])
        .arg("--csv")
        .arg(dir.join("r.csv"))
        .arg("--summary")
        .arg(dir.join("r.json"))
        .arg("--png")
        .arg(&dir)
        .output()
        .unwrap();
    assert_success(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("(3 of the 3 sections asked for)"),
        "{stdout}"
    );
    let img = image::open(dir.join("cement-ucs_sequence.png")).unwrap();
    // Three sections side by side (300 px each), in rising strain whatever the order asked.
    assert_eq!(img.width(), 900);
    // A strain out of range is refused by name.
    let bad = demlab()
        .args([
            "run",
            concat!(env!("CARGO_MANIFEST_DIR"), "/specimens/cement-ucs.toml"),
            "--sequence-strains",
            "0",
            "--png",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("in per cent"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn resume_writes_a_checkpoint_of_its_own() {
    // `demlab resume A --checkpoint B`: the resumed run's checkpoint is an argument of the
    // same name as the one it resumes (clap once took them for one and refused the line).
    let dir = scratch("resume-ck");
    let (a, b) = (dir.join("a.ck"), dir.join("b.ck"));
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/specimens/cement-ucs.toml");
    let out = demlab()
        .args([
            "run",
            spec,
            "--spheres",
            "300",
            "--max-steps",
            "200",
            "--threads",
            "1",
        ])
        .arg("--csv")
        .arg(dir.join("a.csv"))
        .arg("--summary")
        .arg(dir.join("a.json"))
        .arg("--checkpoint")
        .arg(&a)
        .output()
        .unwrap();
    assert_success(&out);
    let out = demlab()
        .arg("resume")
        .arg(&a)
        .args(["--max-steps", "400", "--threads", "1"])
        .arg("--csv")
        .arg(dir.join("b.csv"))
        .arg("--summary")
        .arg(dir.join("b.json"))
        .arg("--checkpoint")
        .arg(&b)
        .output()
        .unwrap();
    assert_success(&out);
    assert!(b.exists(), "the resumed run wrote no checkpoint");
}

#[cfg(not(feature = "mpi"))]
#[test]
fn a_build_without_mpi_started_by_mpirun_says_how_to_get_mpi() {
    // What `mpirun` sets for each rank; a build without the feature would otherwise run the
    // same test once per rank.
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/specimens/cement-ucs.toml");
    let out = demlab()
        .args(["run", spec, "--spheres", "300"])
        .env("OMPI_COMM_WORLD_SIZE", "2")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--features mpi"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
