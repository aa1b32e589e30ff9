//! The real window under a virtual X display: `demlab-ui --run-steps K --screenshot F` opens,
//! runs, saves a screenshot of the whole window and exits.
//!
//! Needs `xvfb-run` and Mesa's OpenGL (`.ci/run` installs them). Without them the test says so
//! and passes, unless `DEMLAB_REQUIRE_DISPLAY=1` (set by `.ci/run`) makes it fail instead.

use std::path::Path;
use std::process::Command;

#[test]
fn the_window_opens_runs_and_saves_a_screenshot() {
    let have_xvfb = Command::new("sh")
        .args(["-c", "command -v xvfb-run"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have_xvfb {
        assert!(
            std::env::var("DEMLAB_REQUIRE_DISPLAY").as_deref() != Ok("1"),
            "xvfb-run is missing but DEMLAB_REQUIRE_DISPLAY=1"
        );
        eprintln!("skipped: xvfb-run is not installed");
        return;
    }
    let dir = std::env::temp_dir().join(format!("demlab-window-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("window.png");
    let runtime = dir.join("xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    let specimens = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specimens");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(env!("CARGO_BIN_EXE_demlab-ui"))
        .arg("--specimens")
        .arg(&specimens)
        .args([
            "--spheres",
            "500",
            "--run-steps",
            "300",
            "--size",
            "1000x700",
        ])
        .arg("--screenshot")
        .arg(&shot)
        .env("XDG_RUNTIME_DIR", &runtime)
        .env("DEMLAB_CACHE", dir.join("cache"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "demlab-ui failed: {stderr}");
    let img = image::open(&shot)
        .unwrap_or_else(|e| panic!("no screenshot ({e}): {stderr}"))
        .to_rgb8();
    // The whole window, at its size in pixels (the display's scale is 1).
    assert_eq!(img.dimensions(), (1000, 700));
    // The 3D view's light background fills the middle of the window; the panels are dark.
    let light = |x: u32, y: u32| img.get_pixel(x, y).0.iter().all(|c| *c > 200);
    assert!(light(500, 100), "the 3D view's background");
    assert!(!light(20, 400), "the dark control panel");
    std::fs::remove_dir_all(&dir).ok();
}
