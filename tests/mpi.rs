//! `mpirun -np 1|2|3|4 demlab run …` gives the single process's CSV, summary and end state byte
//! for byte, and a checkpoint written on two ranks resumed on three gives the uninterrupted
//! run (issue 29); the studies (sweep, validate, calibrate) on two ranks, and on four in groups
//! of two stepping each run together, give the single process's tables and files (issue 38). Built only with the `mpi` feature (`cargo test --release --features mpi
//! --test mpi`, which `.ci/run` runs); it needs `mpirun` (Open MPI) on the PATH.
#![cfg(feature = "mpi")]

use demlab::session::{RunOptions, Session, checkpoint};
use std::path::{Path, PathBuf};
use std::process::Command;

const DEMLAB: &str = env!("CARGO_BIN_EXE_demlab");

fn specimen() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-ucs.toml")
}

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("demlab-mpi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `demlab args` in one process (`ranks` 0) or under `mpirun -np ranks`.
fn demlab(ranks: usize, args: &[&str]) {
    let out = demlab_output(ranks, args);
    assert!(
        out.status.success(),
        "demlab {args:?} on {ranks} ranks failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// What `demlab args` printed and how it exited, in one process (`ranks` 0) or on `ranks`.
fn demlab_output(ranks: usize, args: &[&str]) -> std::process::Output {
    let mut cmd = if ranks == 0 {
        Command::new(DEMLAB)
    } else {
        let mut c = Command::new("mpirun");
        c.args(["--oversubscribe", "-np", &ranks.to_string(), DEMLAB]);
        c
    };
    // CI runs as root, which Open MPI refuses unless told.
    cmd.args(args)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1");
    cmd.output()
        .unwrap_or_else(|e| panic!("cannot start {cmd:?} (is Open MPI installed?): {e}"))
}

/// What a run left: its CSV, its summary without the wall time, and the end state's bytes.
fn outcome(dir: &Path, name: &str) -> (String, String, Vec<u8>) {
    let csv = std::fs::read_to_string(dir.join(format!("{name}.csv"))).unwrap();
    let summary = std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap();
    let summary: String = summary
        .lines()
        .filter(|l| !l.contains("\"wall_s\""))
        .collect();
    let ck = checkpoint::read(&dir.join(format!("{name}.ck"))).unwrap();
    let session = Session::resume(ck, &RunOptions::default()).unwrap();
    let world = postcard::to_stdvec(session.world()).unwrap();
    (csv, summary, world)
}

fn run_args<'a>(dir: &'a Path, name: &str, extra: &[&'a str]) -> Vec<String> {
    let mut v: Vec<String> = vec![
        "run".into(),
        specimen().display().to_string(),
        "--spheres".into(),
        "2000".into(),
        "--threads".into(),
        "1".into(),
    ];
    for (flag, ext) in [
        ("--csv", "csv"),
        ("--summary", "json"),
        ("--checkpoint", "ck"),
        ("--ae", "ae.csv"),
    ] {
        v.push(flag.into());
        v.push(dir.join(format!("{name}.{ext}")).display().to_string());
    }
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

#[test]
fn one_to_four_ranks_give_the_single_process_bytes() {
    let dir = scratch();
    demlab(0, &strs(&run_args(&dir, "single", &[])));
    let expected = outcome(&dir, "single");
    assert!(expected.0.lines().count() > 100, "a whole UCS curve");
    for ranks in 1..=4 {
        let name = format!("ranks{ranks}");
        // Without pictures (2 and 3 ranks) no rank is made whole: the summary reads the end
        // state gathered to rank 0 (issue 38); with them rank 0 is, for the pictures.
        let extra: &[&str] = if matches!(ranks, 2 | 3) {
            &["--no-png"]
        } else {
            &[]
        };
        demlab(ranks, &strs(&run_args(&dir, &name, extra)));
        let got = outcome(&dir, &name);
        assert!(got.0 == expected.0, "{ranks} rank(s): the CSV differs");
        assert_eq!(got.1, expected.1, "{ranks} rank(s): the summary differs");
        assert!(
            got.2 == expected.2,
            "{ranks} rank(s): the end state differs"
        );
        // The acoustic emission, measured on rank 0 from the watched bonds' probes.
        let catalogue = |n: &str| std::fs::read(dir.join(format!("{n}.ae.csv"))).unwrap();
        assert!(
            catalogue(&name) == catalogue("single"),
            "{ranks} rank(s): the AE catalogue differs"
        );
    }
    assert!(
        std::fs::read_to_string(dir.join("single.ae.csv"))
            .unwrap()
            .lines()
            .count()
            > 1
    );
}

#[test]
fn a_checkpoint_written_on_two_ranks_resumed_on_three_is_the_uninterrupted_run() {
    let dir = scratch().join("resume");
    std::fs::create_dir_all(&dir).unwrap();
    demlab(0, &strs(&run_args(&dir, "whole", &[])));
    // Stopped after 8,000 steps (bonds breaking: the peak comes near 11,000), with checkpoints on
    // the way: the world is synchronised at those steps only (a stale world panics on writing).
    demlab(
        2,
        &strs(&run_args(
            &dir,
            "first",
            &["--max-steps", "8000", "--checkpoint-every", "3000"],
        )),
    );
    let ck = dir.join("first.ck").display().to_string();
    let mut resume: Vec<String> = vec!["resume".into(), ck, "--threads".into(), "1".into()];
    for (flag, ext) in [
        ("--csv", "csv"),
        ("--summary", "json"),
        ("--checkpoint", "ck"),
    ] {
        resume.push(flag.into());
        resume.push(dir.join(format!("second.{ext}")).display().to_string());
    }
    demlab(3, &strs(&resume));
    let (whole, second) = (outcome(&dir, "whole"), outcome(&dir, "second"));
    assert!(second.0 == whole.0, "the resumed CSV differs");
    assert!(second.2 == whole.2, "the resumed end state differs");
}

#[test]
fn a_command_that_does_not_run_across_ranks_says_so() {
    let dir = scratch();
    let out = Command::new("mpirun")
        .args(["--oversubscribe", "-np", "2", DEMLAB, "pack"])
        .arg(specimen())
        .args(["--spheres", "300", "--out"])
        .arg(dir.join("p.csv"))
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("does not run across MPI ranks"), "{err}");
}

#[test]
fn ctrl_c_to_mpirun_stops_every_rank_and_keeps_the_outputs() {
    // mpirun passes Ctrl-C to its ranks as SIGTERM: they agree to stop at one step, rank 0
    // finishes the CSV and the summary, and the job ends without MPI_Abort.
    let dir = scratch().join("interrupt");
    std::fs::create_dir_all(&dir).unwrap();
    let args = run_args(&dir, "cut", &[]);
    let child = Command::new("mpirun")
        .args(["--oversubscribe", "-np", "2", DEMLAB])
        .args(strs(&args))
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let csv = dir.join("cut.csv");
    let rows = || std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count());
    let t0 = std::time::Instant::now();
    while rows() < 40 {
        assert!(t0.elapsed().as_secs() < 120, "the run wrote no rows");
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("MPI_ABORT"), "{err}");
    let summary = std::fs::read_to_string(dir.join("cut.json")).unwrap();
    assert!(summary.contains("interrupted (Ctrl-C)"), "{summary}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let last = text.lines().last().unwrap();
    assert_eq!(
        last.split(',').count(),
        text.lines().next().unwrap().split(',').count(),
        "the CSV's last row is whole"
    );
}

/// A file's text without its wall times (a summary's `wall_s`, a calibrated file's "in N s").
fn without_wall_times(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.contains("\"wall_s\""))
        .map(|l| match l.find(" runs in ") {
            Some(at) => {
                let tail = l[at..].find(" s").map_or("", |e| &l[at + e..]);
                format!("{}{tail}", &l[..at])
            }
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The files of two folders, every one the same but the wall times.
fn same_files(a: &Path, b: &Path) -> usize {
    let mut names: Vec<_> = std::fs::read_dir(a)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    for name in &names {
        let (x, y) = (a.join(name), b.join(name));
        if name.to_string_lossy().ends_with(".png") {
            assert!(
                std::fs::read(&x).unwrap() == std::fs::read(&y).unwrap(),
                "{name:?} differs"
            );
        } else if name.to_string_lossy().ends_with(".jsonl") {
            // The calibration's cache: one line a run, in the order the runs ended.
            let lines = |p: &Path| {
                let mut v: Vec<String> = std::fs::read_to_string(p)
                    .unwrap()
                    .lines()
                    .map(String::from)
                    .collect();
                v.sort();
                v
            };
            assert_eq!(lines(&x), lines(&y), "{name:?} differs");
        } else {
            assert_eq!(
                without_wall_times(&x),
                without_wall_times(&y),
                "{name:?} differs"
            );
        }
    }
    names.len()
}

#[test]
fn studies_on_two_ranks_and_in_groups_give_the_single_process_tables_and_files() {
    let root = scratch().join("studies");
    let specimens = Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens");
    let (one, two, four) = (root.join("one"), root.join("two"), root.join("four"));
    // Each study in one process, on 2 ranks (each run one rank's) and on 4 ranks in groups
    // of 2 (each run stepped by its group's two ranks together).
    let cases = [(0, &one, "1"), (2, &two, "1"), (4, &four, "2")];
    // A sweep: each confinement one rank's run, the table and picture rank 0's.
    for (ranks, dir, per_run) in cases {
        let out = dir.join("sweep").display().to_string();
        demlab(
            ranks,
            &[
                "sweep",
                &specimen().display().to_string(),
                "--confinement-psi",
                "0,1000,4000",
                "--spheres",
                "400",
                "--out",
                &out,
                "--ranks-per-run",
                per_run,
            ],
        );
    }
    for other in [&two, &four] {
        assert_eq!(
            same_files(&one.join("sweep"), &other.join("sweep")),
            3 * 3 + 2
        );
    }
    // A validation: each file on each seed one run, merged by file.
    for (ranks, dir, per_run) in cases {
        let json = dir.join("validation.json").display().to_string();
        demlab(
            ranks,
            &[
                "validate",
                "--specimens",
                &specimens.display().to_string(),
                "--only",
                "shale",
                "--spheres-scale",
                "0.015",
                "--seeds",
                "2",
                "--json",
                &json,
                "--ranks-per-run",
                per_run,
            ],
        );
    }
    for other in [&two, &four] {
        assert_eq!(
            without_wall_times(&one.join("validation.json")),
            without_wall_times(&other.join("validation.json"))
        );
    }
    // A calibration: each evaluation's runs across the ranks, every rank iterating alike.
    let mut exits = Vec::new();
    for (ranks, dir, per_run) in cases {
        let out = dir.join("calibrated").display().to_string();
        let bts = specimens.join("cement-bts.toml").display().to_string();
        let o = demlab_output(
            ranks,
            &[
                "calibrate",
                "--bts",
                &bts,
                "--spheres",
                "300",
                "--seeds",
                "2",
                "--max-iterations",
                "1",
                "--out",
                &out,
                "--ranks-per-run",
                per_run,
            ],
        );
        let stdout = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(
            stdout.contains("iteration  1"),
            "{stdout}\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        exits.push(o.status.success());
    }
    assert!(exits.iter().all(|&e| e == exits[0]), "the same exit");
    for other in [&two, &four] {
        assert!(same_files(&one.join("calibrated"), &other.join("calibrated")) > 3);
    }
    // Groups that do not divide the ranks are refused, on every rank alike and said once.
    let ucs = specimen().display().to_string();
    let out = root.join("refused").display().to_string();
    let args = ["sweep", &ucs, "--confinement-psi", "0", "--out", &out];
    let o = demlab_output(4, &[&args[..], &["--ranks-per-run", "3"]].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert_eq!(err.matches("do not make groups of 3").count(), 1, "{err}");
}

/// Debian's python (VTK's package installs there), else the first `python3`; `None` without
/// VTK (an error where CI asks for it).
fn python_with_vtk() -> Option<&'static str> {
    let python = if Path::new("/usr/bin/python3").exists() {
        "/usr/bin/python3"
    } else {
        "python3"
    };
    let ok = Command::new(python)
        .args(["-c", "import vtk"])
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        ok || std::env::var_os("DEMLAB_REQUIRE_VTK").is_none(),
        "DEMLAB_REQUIRE_VTK is set but `{python} -c 'import vtk'` fails"
    );
    ok.then_some(python)
}

#[test]
fn paraview_pieces_on_two_ranks_read_back_as_the_single_process_frames() {
    let Some(python) = python_with_vtk() else {
        eprintln!("VTK's python module is missing: install python3-vtk9 to run this test");
        return;
    };
    let root = scratch().join("pieces");
    let (one, two) = (root.join("one"), root.join("two"));
    for (ranks, dir) in [(0, &one), (2, &two)] {
        let mut args = run_args(dir, "ucs", &["--max-steps", "16000", "--vtk-every", "8000"]);
        args.extend(["--vtk".to_string(), dir.join("vtk").display().to_string()]);
        demlab(ranks, &strs(&args));
    }
    // The pieces and the parallel files rank 0 writes beside them; the collections name the
    // parallel files.
    assert!(two.join("vtk/cement-ucs_spheres_00016000_1.vtp").exists());
    let pvd = std::fs::read_to_string(two.join("vtk/cement-ucs.pvd")).unwrap();
    assert!(pvd.contains("cement-ucs_bonds_00008000.pvtp"), "{pvd}");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/support/compare_vtk_pieces.py");
    let out = Command::new(python)
        .arg(script)
        .arg(one.join("vtk"))
        .arg(two.join("vtk"))
        .args(["cement-ucs", "00000000", "00008000", "00016000"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{said}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(said.contains("cracks 00016000"), "{said}");
}
