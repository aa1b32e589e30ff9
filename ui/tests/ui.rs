//! The desktop lab driven through its controls (egui_kittest, headless: no display needed).

use demlab::session::live::RunState;
use demlab_ui::{LabApp, LaunchOptions, Tab};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn specimens() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specimens")
}

fn harness(spheres: usize) -> Harness<'static, LabApp> {
    let launch = LaunchOptions {
        specimens_dir: specimens(),
        spheres: Some(spheres),
        ..LaunchOptions::default()
    };
    Harness::builder()
        .with_size(egui::vec2(1300.0, 820.0))
        .build_eframe(move |_cc| LabApp::new(launch))
}

/// Step the window until `ok` holds (the solver runs on its own thread meanwhile).
fn wait(h: &mut Harness<'static, LabApp>, what: &str, ok: impl Fn(&LabApp) -> bool) {
    let t0 = Instant::now();
    while !ok(h.state()) {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "timed out waiting for {what}: {:?}",
            h.state().state()
        );
        h.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    h.step();
}

fn step_of(app: &LabApp) -> u64 {
    app.snapshot().map_or(0, |s| s.step())
}

#[test]
fn the_window_shows_its_controls_with_a_specimen_ready() {
    let mut h = harness(300);
    h.step();
    for label in [
        "Start",
        "Pause",
        "Step",
        "Reset",
        "Record .rrd",
        "Save view PNG",
        "Save plot PNG",
        "Run sweep",
        "broken bonds",
        "section plane",
        "perspective",
        "Confinement sweep",
    ] {
        h.get_by_label(label);
    }
    wait(&mut h, "the specimen prepared and paused", |a| {
        a.state() == Some(RunState::Paused)
    });
    assert_eq!(step_of(h.state()), 0);
    let snap = h.state().snapshot().unwrap().clone();
    assert_eq!(snap.frame.len(), 300);
    // The status bar tells the setup of the specimen.
    h.get_by_label_contains("300 spheres");
}

#[test]
fn start_pause_step_and_reset_drive_the_solver() {
    let mut h = harness(300);
    wait(&mut h, "prepared", |a| a.state() == Some(RunState::Paused));

    h.get_by_label("Step").click();
    wait(&mut h, "100 steps", |a| {
        a.state() == Some(RunState::Paused) && step_of(a) == 100
    });

    h.get_by_label("Start").click();
    wait(&mut h, "running on", |a| step_of(a) > 400);
    h.get_by_label("Pause").click();
    wait(&mut h, "paused", |a| a.state() == Some(RunState::Paused));
    let held = step_of(h.state());
    for _ in 0..10 {
        h.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(step_of(h.state()), held, "a paused run does not step");
    assert!(!h.state().snapshot().unwrap().samples.is_empty());

    h.get_by_label("Reset").click();
    wait(&mut h, "a fresh run", |a| {
        a.state() == Some(RunState::Paused) && a.snapshot().is_some_and(|s| s.step() == 0)
    });
    assert!(h.state().snapshot().unwrap().samples.is_empty());
}

#[test]
fn a_bad_specimen_path_is_reported_in_the_window() {
    let mut h = harness(300);
    h.step();
    h.state_mut().open(Path::new("no/such/specimen.toml"));
    h.step();
    h.get_by_label_contains("no/such/specimen.toml");
    // The run of the good specimen goes on.
    wait(&mut h, "the old run still prepared", |a| {
        a.state() == Some(RunState::Paused)
    });
}

#[test]
fn the_sweep_starts_one_run_per_confinement() {
    let launch = LaunchOptions {
        specimens_dir: specimens(),
        specimen: Some(specimens().join("cement-triaxial-500psi.toml")),
        spheres: Some(300),
        ..LaunchOptions::default()
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1300.0, 820.0))
        .build_eframe(move |_cc| LabApp::new(launch));
    h.step();
    h.state_mut().sweep_text = "0, 1000".into();
    h.state_mut().sweep_spheres = 300;
    h.get_by_label("Run sweep").click();
    h.step();
    assert_eq!(h.state().tab, Tab::Sweep);
    wait(&mut h, "both runs stepping", |a| {
        let s = a.sweep_status();
        s.len() == 2 && s.iter().all(|(_, _, step)| *step > 200)
    });
    let labels: Vec<String> = h.state().sweep_status().into_iter().map(|s| s.0).collect();
    assert_eq!(labels, ["0 psi", "1000 psi"]);
}

#[test]
fn changed_loading_is_flagged_until_reset_applies_it() {
    let mut h = harness(300);
    wait(&mut h, "prepared", |a| a.state() == Some(RunState::Paused));
    assert!(
        h.query_by_label("settings changed: Reset applies them")
            .is_none()
    );
    h.state_mut().confinement = 500.0; // psi, the cement UCS file has 70
    h.step();
    h.get_by_label("settings changed: Reset applies them");
    h.get_by_label("Reset").click();
    // One frame handles the click (the hint was drawn before the button), the next redraws.
    h.step();
    h.step();
    wait(&mut h, "the run with the new confinement", |a| {
        a.state() == Some(RunState::Paused)
    });
    assert!(
        h.query_by_label("settings changed: Reset applies them")
            .is_none()
    );
}

#[test]
fn a_checkpoint_saved_from_the_window_opens_and_runs_on() {
    let mut h = harness(300);
    wait(&mut h, "prepared", |a| a.state() == Some(RunState::Paused));
    h.get_by_label("Step").click();
    wait(&mut h, "100 steps", |a| {
        a.state() == Some(RunState::Paused) && step_of(a) == 100
    });
    h.get_by_label("Save checkpoint").click();
    let path = Path::new("demlab-out/cement-ucs-00000100.ck");
    wait(&mut h, "the checkpoint written", |a| {
        a.snapshot()
            .and_then(|s| s.notice.clone())
            .is_some_and(|n| n.contains("saved the checkpoint"))
    });
    assert!(path.exists());
    let samples = h.state().snapshot().unwrap().samples.clone();

    h.state_mut().open(path);
    wait(&mut h, "the checkpoint open, paused at its step", |a| {
        a.state() == Some(RunState::Paused) && step_of(a) == 100
    });
    assert_eq!(h.state().snapshot().unwrap().samples, samples);
    h.get_by_label("Step").click();
    wait(&mut h, "100 more steps", |a| {
        a.state() == Some(RunState::Paused) && step_of(a) == 200
    });
    std::fs::remove_file(path).ok();
}

#[test]
fn a_direct_tension_test_runs_in_the_window_through_its_profile() {
    let launch = LaunchOptions {
        specimens_dir: specimens(),
        specimen: Some(specimens().join("cement-direct-tension.toml")),
        spheres: Some(300),
        ..LaunchOptions::default()
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1300.0, 820.0))
        .build_eframe(move |_cc| LabApp::new(launch));
    wait(&mut h, "prepared", |a| a.state() == Some(RunState::Paused));
    h.get_by_label("Start").click();
    wait(&mut h, "the pull to its end", |a| {
        a.state() == Some(RunState::Finished)
    });
    // The status line names the test's stress.
    h.get_by_label_contains("· σ_t ");
    let last = *h.state().snapshot().unwrap().samples.last().unwrap();
    assert!(
        last.axial_stress_mpa < 0.0 && last.axial_strain < 0.0,
        "{last:?}"
    );
    // It takes no confinement: the sweep is not offered, and refuses if started anyway.
    assert!(h.query_by_label("Run sweep").is_none());
    h.get_by_label_contains("takes no confinement: open a UCS");
    h.state_mut().start_sweep();
    h.step();
    h.get_by_label_contains("it takes no confinement; open a UCS");
}
