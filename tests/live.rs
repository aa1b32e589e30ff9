//! The solver on its own thread: commands drive it, snapshots come back, newest wins.

use demlab::input::Specimen;
use demlab::session::RunOptions;
use demlab::session::live::{Command, LiveRun, RunState};
use std::time::{Duration, Instant};

fn spec() -> Specimen {
    Specimen::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specimens/cement-ucs.toml"
    )))
    .unwrap()
}

fn wait_for(run: &LiveRun, what: &str, ok: impl Fn(&LiveRun) -> bool) {
    let t0 = Instant::now();
    while !ok(run) {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "timed out waiting for {what}: {:?}",
            run.state()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn commands_drive_the_solver_thread_and_snapshots_follow() {
    let opts = RunOptions {
        spheres: Some(400),
        sample_every: Some(10),
        ..RunOptions::default()
    };
    let run = LiveRun::spawn(spec(), opts, true);
    wait_for(&run, "paused after preparing", |r| {
        r.state() == RunState::Paused
    });
    let first = run.latest().expect("a snapshot of the prepared specimen");
    assert_eq!(first.step(), 0);
    assert_eq!(first.frame.positions.len(), 400);
    assert_eq!(first.frame.radii.len(), 400);

    run.send(Command::Step(120));
    wait_for(&run, "120 steps", |r| {
        r.state() == RunState::Paused && r.latest().is_some_and(|s| s.step() == 120)
    });
    assert_eq!(run.latest().unwrap().samples.len(), 12);

    run.send(Command::Resume);
    wait_for(&run, "running on", |r| {
        r.latest().is_some_and(|s| s.step() > 500)
    });
    run.send(Command::Pause);
    wait_for(&run, "paused", |r| r.state() == RunState::Paused);
    let held = run.latest().unwrap().step();
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(
        run.latest().unwrap().step(),
        held,
        "a paused run does not step"
    );
    drop(run); // Stop and join.
}

#[test]
fn a_run_that_cannot_start_reports_failure_instead_of_crashing() {
    let opts = RunOptions {
        spheres: Some(1),
        ..RunOptions::default()
    };
    let run = LiveRun::spawn(spec(), opts, false);
    wait_for(&run, "the failure", |r| {
        matches!(r.state(), RunState::Failed(_))
    });
    match run.state() {
        RunState::Failed(msg) => assert!(msg.contains("at least 2"), "{msg}"),
        other => panic!("{other:?}"),
    }
    assert!(run.latest().is_none());
}
