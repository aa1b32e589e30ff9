//! Checkpoint and restart: a run resumed from a checkpoint at step N is the uninterrupted run,
//! bit for bit (rows and end state), where bonds are breaking, in a triaxial's axial stage and
//! between two unload–reload loops; bad checkpoints are refused with a message; a branch takes
//! a new loading.

use demlab::input::Specimen;
use demlab::lab::{Rig, Stage};
use demlab::output::csv::sample_row;
use demlab::session::checkpoint;
use demlab::session::{Progress, RunOptions, Session};
use std::path::{Path, PathBuf};

fn specimen(name: &str) -> Specimen {
    Specimen::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("specimens/{name}.toml")))
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("demlab-ckpt-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn options(spheres: usize) -> RunOptions {
    RunOptions {
        spheres: Some(spheres),
        sample_every: Some(20),
        ..RunOptions::default()
    }
}

fn run_to_end(s: &mut Session) {
    loop {
        match s.advance(500).unwrap() {
            Progress::Finished => break,
            Progress::Running => assert!(s.world().step_count() < 2_000_000),
        }
    }
}

/// Run `name` to its end; run it again to the first step where `at` holds, checkpoint it,
/// resume from the file and run to the end; the rows and the end state must be the same bits.
fn resume_is_bit_identical(name: &str, spheres: usize, at: impl Fn(&Session) -> bool) {
    let mut whole = Session::new(specimen(name), &options(spheres)).unwrap();
    run_to_end(&mut whole);

    let mut first = Session::new(specimen(name), &options(spheres)).unwrap();
    while !at(&first) {
        first.advance(10).unwrap();
        assert!(
            !first.finished(),
            "{name}: the checkpoint moment never came"
        );
    }
    let step = first.world().step_count();
    let path = scratch(name).join("at.ck");
    checkpoint::write(&path, &first).unwrap();
    drop(first);
    let mut resumed = Session::resume(checkpoint::read(&path).unwrap(), &options(spheres)).unwrap();
    assert_eq!(resumed.world().step_count(), step);
    run_to_end(&mut resumed);

    let rows = |s: &Session| s.samples().iter().map(sample_row).collect::<Vec<_>>();
    assert_eq!(
        rows(&whole),
        rows(&resumed),
        "{name}: rows after step {step}"
    );
    let bits = |s: &Session| {
        let p = s.world().particles();
        p.pos
            .iter()
            .chain(&p.vel)
            .chain(&p.omega)
            .flat_map(|v| v.to_array().map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert!(bits(&whole) == bits(&resumed), "{name}: end state");
    assert_eq!(
        whole.world().bonds().state,
        resumed.world().bonds().state,
        "{name}: bond history"
    );
    assert_eq!(
        whole.summary().peak_stress_mpa,
        resumed.summary().peak_stress_mpa
    );
    std::fs::remove_dir_all(path.parent().unwrap()).ok();
}

#[test]
fn a_run_resumed_while_bonds_break_is_the_uninterrupted_run() {
    // The cement UCS past a few dozen broken bonds: cracks are growing at the checkpoint.
    resume_is_bit_identical("cement-ucs", 500, |s| {
        let (t, sh) = s.world().bonds().broken_counts();
        t + sh > 30
    });
}

#[test]
fn a_triaxial_resumed_in_its_axial_stage_is_the_uninterrupted_run() {
    resume_is_bit_identical("cement-triaxial-500psi", 400, |s| {
        s.rig().stage() == Stage::Loading && s.latest().is_some_and(|x| x.axial_strain > 0.002)
    });
}

#[test]
fn a_cycle_test_resumed_between_loops_is_the_uninterrupted_run() {
    // After the first unloading, on the way back up.
    let seen_unloading = std::cell::Cell::new(false);
    resume_is_bit_identical("concrete-triaxial-40mpa-cycles", 300, |s| {
        if s.rig().stage() == Stage::Unloading {
            seen_unloading.set(true);
        }
        seen_unloading.get() && s.rig().stage() == Stage::Loading
    });
}

#[test]
fn bad_checkpoints_are_refused_with_what_is_wrong() {
    let dir = scratch("bad");
    let mut s = Session::new(specimen("cement-bts"), &options(300)).unwrap();
    s.advance(200).unwrap();
    let good = dir.join("good.ck");
    checkpoint::write(&good, &s).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let refused = |name: &str, content: &[u8], needle: &str| {
        let p = dir.join(name);
        std::fs::write(&p, content).unwrap();
        let err = match checkpoint::read(&p) {
            Ok(_) => panic!("{name} was accepted"),
            Err(e) => e.to_string(),
        };
        assert!(err.contains(name) && err.contains(needle), "{err}");
    };
    refused("text.ck", b"x,y,z,r,skin\n", "not a demlab checkpoint");
    let mut other = bytes.clone();
    other[8..12].copy_from_slice(&99u32.to_le_bytes());
    refused("version.ck", &other, "version 99");
    refused("truncated.ck", &bytes[..bytes.len() / 2], "truncated");
    let mut flipped = bytes.clone();
    let k = bytes.len() - 100;
    flipped[k] ^= 0x10;
    refused("flipped.ck", &flipped, "checksum");
    // The good one reads back, and its specimen text is the run's.
    let ck = checkpoint::read(&good).unwrap();
    assert_eq!(ck.specimen_text, s.specimen.text());
    assert_eq!(ck.state.step(), 200);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_branch_takes_the_new_loading_and_refuses_another_packing() {
    let dir = scratch("branch");
    let mut s = Session::new(specimen("cement-triaxial-500psi"), &options(300)).unwrap();
    while s.latest().is_none_or(|x| x.axial_strain < 0.003) {
        s.advance(100).unwrap();
    }
    let path = dir.join("at.ck");
    checkpoint::write(&path, &s).unwrap();
    let from = s.world().step_count();

    // The same specimen at 1000 psi: the confinement ramps to the new one while loading goes on.
    let at_1000 = specimen("cement-triaxial-1000psi");
    let mut b = Session::branch(checkpoint::read(&path).unwrap(), at_1000, &options(300)).unwrap();
    assert_eq!(b.world().step_count(), from);
    assert_eq!(b.specimen.name(), "cement-triaxial-1000psi");
    b.advance(20_000).unwrap();
    let last = b.latest().unwrap();
    assert!(
        (last.confinement_mpa - 6.895).abs() < 0.01,
        "the new confinement is reached: {last:?}"
    );
    assert!(last.axial_strain > 0.003, "strains go on: {last:?}");

    // Another packing (sphere count) is refused, naming what differs.
    let other = specimen("cement-triaxial-1000psi")
        .with_fields(&[("packing.spheres", 9000i64.into())])
        .unwrap();
    let err = match Session::branch(checkpoint::read(&path).unwrap(), other, &options(300)) {
        Ok(_) => panic!("a branch onto another packing was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("[packing]"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_checkpoint_file_holds_the_bytes_of_its_encoding() {
    // The file is written by streaming the encoding (no copy of the state held): the same
    // bytes as the encoding made in memory, which a distributed run's ranks compare.
    let mut s = Session::new(specimen("cement-ucs"), &options(500)).unwrap();
    s.advance(300).unwrap();
    let path = scratch("streamed").join("run.ck");
    let written = checkpoint::write(&path, &s).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(written, bytes.len() as u64);
    assert!(
        bytes == checkpoint::to_bytes(&s).unwrap(),
        "the streamed file differs"
    );
}
