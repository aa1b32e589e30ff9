//! Calibration recovers a known parameter set: targets made by running the model with known
//! values, a calibration started from the files' values finds those values again.

use demlab::input::Specimen;
use demlab::study::calibrate::{Parameter, Response, Setup, apply, calibrate};
use demlab::study::validate::run_to_end;
use std::path::Path;

const SPHERES: usize = 400;

fn load(name: &str) -> Specimen {
    Specimen::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("specimens/{name}.toml")))
        .unwrap()
}

/// The file with Eq. 42's literal shear reading: this test checks the iteration, and at 400
/// spheres the default (authors') reading makes the UCS jump with the parameters (measured:
/// a 0.25 % change of the compressive scale moved it 1.9 %), more than the 1 % asked here.
fn load_smooth(name: &str) -> Specimen {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("specimens/{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "plastic_shear = \"authors\"",
        "plastic_shear = \"strength-only\"",
    );
    Specimen::parse(&text, &path.display().to_string()).unwrap()
}

#[test]
fn a_calibration_recovers_the_parameters_that_made_its_targets() {
    let (ucs, bts) = (load_smooth("cement-ucs"), load_smooth("cement-bts"));
    // The "laboratory": the model itself with σ_t = 4.0 MPa and τ_f, LCS × 0.85.
    let truth = [
        (Parameter::TensileStrength, 4.0),
        (Parameter::CompressiveScale, 0.85),
    ];
    let peak = |s: &Specimen| {
        run_to_end(apply(s, &truth).unwrap(), Some(SPHERES), None, None)
            .unwrap()
            .peak_stress_mpa
    };
    let (ucs_target, bts_target) = (peak(&ucs), peak(&bts));
    eprintln!("targets: UCS {ucs_target:.3} MPa, BTS {bts_target:.3} MPa");
    let dir = std::env::temp_dir().join(format!("demlab-calibrate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let setup = Setup {
        ucs: Some(ucs),
        bts: Some(bts),
        usc: None,
        targets: vec![
            (Response::UcsMpa, ucs_target),
            (Response::BtsMpa, bts_target),
        ],
        parameters: vec![Parameter::CompressiveScale, Parameter::TensileStrength],
        spheres: Some(SPHERES),
        seeds: 1,
        tolerance: 0.01,
        max_iterations: 10,
        cache: Some(dir.join("cache.jsonl")),
        // The targets come from the file's own packing: the packings' noise is not in them.
        check_noise: false,
        ranks: demlab::study::farm::StudyRanks::one_process(),
    };
    let o = calibrate(&setup, |it| eprintln!("{it:?}")).unwrap();
    eprintln!(
        "{}: {:?} after {} iterations",
        o.reason, o.end, o.iterations
    );
    assert!(o.converged, "{}", o.reason);
    assert!(o.errors.iter().all(|e| e.abs() <= 0.01), "{:?}", o.errors);
    // At 400 spheres a response moves in steps (a split or a shear band starts at one bond
    // chain): it stays within 1 % over a few per cent of a parameter, so the set is recovered
    // to 10 % (measured: 0.847 for 0.85, 3.74 MPa for 4.0).
    assert!(
        (o.end[0] / 0.85 - 1.0).abs() < 0.10,
        "compressive scale {}",
        o.end[0]
    );
    assert!((o.end[1] / 4.0 - 1.0).abs() < 0.10, "σ_t {}", o.end[1]);
    // The sensitivities are the micro–macro relations: the UCS follows the compressive scale
    // more than σ_t, the BTS σ_t more than the compressive scale.
    let s = &o.sensitivity;
    assert!(s[0][0] > s[0][1] && s[1][1] > s[1][0], "{s:?}");

    // A second run reads every evaluation from the cache: no new run.
    let again = calibrate(&setup, |_| {}).unwrap();
    assert_eq!(again.runs, 0);
    assert_eq!(
        again.cached_runs, o.runs,
        "every run the first made, read back once"
    );
    assert_eq!(o.cached_runs, 0);
    assert_eq!(again.end, o.end);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_calibrations_are_refused_with_the_reason() {
    let (ucs, bts) = (load("cement-ucs"), load("concrete-bts"));
    let base = Setup {
        ucs: Some(ucs.clone()),
        bts: Some(bts),
        usc: None,
        targets: vec![(Response::UcsMpa, 17.0), (Response::BtsMpa, 2.9)],
        parameters: vec![Parameter::CompressiveScale, Parameter::TensileStrength],
        spheres: Some(200),
        seeds: 1,
        tolerance: 0.02,
        max_iterations: 3,
        cache: None,
        // Refused before any run.
        check_noise: false,
        ranks: demlab::study::farm::StudyRanks::one_process(),
    };
    let refused = |s: &Setup, needle: &str| {
        let e = calibrate(s, |_| {}).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
    };
    refused(&base, "different materials");
    let mut s = base.clone();
    s.bts = Some(load("cement-bts"));
    s.targets[0].1 = -1.0;
    refused(&s, "positive");
    let mut s = base.clone();
    s.bts = None;
    refused(&s, "needs a --bts");
    let mut s = base.clone();
    s.bts = Some(load("cement-bts"));
    s.parameters.push(Parameter::Alpha);
    refused(&s, "at most one per target");
    // A plateau target needs the uniaxial strain file, and that option a USC file.
    let mut s = base.clone();
    s.bts = Some(load("cement-bts"));
    s.targets = vec![(Response::UscPlateauMpa, 10.0)];
    s.parameters = vec![Parameter::LcsScale];
    refused(&s, "needs a --usc");
    s.usc = Some(load("cement-ucs"));
    refused(&s, "--usc needs a USC file");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-usc.toml");
    let stiffer = std::fs::read_to_string(&path)
        .unwrap()
        .replace("young_modulus_gpa = 3.8", "young_modulus_gpa = 5.0");
    s.usc = Some(Specimen::parse(&stiffer, "stiffer-usc.toml").unwrap());
    refused(&s, "different materials");
    assert!(
        Parameter::parse("friction")
            .unwrap_err()
            .contains("tensile_strength")
    );
    assert!(Response::parse("ucs").unwrap_err().contains("ucs_mpa"));
}

#[test]
fn a_usc_calibration_recovers_the_lcs_scale_that_made_its_plateau() {
    // The "laboratory": the cement USC with LCS1–3 × 0.7; the calibration starts from the
    // file's LCS (scale 1) and fits the scale to that plateau alone.
    let usc = load("cement-usc");
    let spheres = 200;
    let truth = [(Parameter::LcsScale, 0.7)];
    let target = run_to_end(apply(&usc, &truth).unwrap(), Some(spheres), None, None)
        .unwrap()
        .usc_plateau_mpa
        .expect("the file compacts to 12 %, past the plateau's 5 %");
    let setup = Setup {
        ucs: None,
        bts: None,
        usc: Some(usc),
        targets: vec![(Response::UscPlateauMpa, target)],
        parameters: vec![Response::UscPlateauMpa.default_parameter()],
        spheres: Some(spheres),
        seeds: 1,
        tolerance: 0.01,
        max_iterations: 8,
        cache: None,
        // The target comes from the file's own packing: the packings' noise is not in it.
        check_noise: false,
        ranks: demlab::study::farm::StudyRanks::one_process(),
    };
    let o = calibrate(&setup, |it| eprintln!("{it:?}")).unwrap();
    assert!(o.converged, "{}", o.reason);
    assert_eq!(o.parameters, [Parameter::LcsScale]);
    // At 200 spheres the plateau moves by about 0.3 % per % of the LCS (measured: 24.75 MPa
    // at scale 1, 22.3–23.1 near 0.7; the cell's wall and the elastic bonds carry the rest),
    // so the 1 % asked of the response is about 3 % of the scale: back within 5 %
    // (measured 0.710).
    assert!(
        (o.end[0] / 0.7 - 1.0).abs() < 0.05,
        "LCS scale {}",
        o.end[0]
    );
    assert!(o.sensitivity[0][0] > 0.1, "{:?}", o.sensitivity);
}
