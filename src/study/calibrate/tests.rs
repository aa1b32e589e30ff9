//! The calibration's pure parts: the steps, the noise, the files.

use super::*;

#[test]
fn a_parameter_no_response_feels_is_reported_inert() {
    // The concrete's sensitivities at its solution: the compressive scale moves nothing.
    let s = vec![
        vec![0.93, 0.00, 0.03],
        vec![0.86, 0.004, 0.70],
        vec![0.88, -0.02, 1.18],
    ];
    assert_eq!(inert_parameters(&s, INERT_SENSITIVITY), vec![1]);
    assert!(inert_parameters(&[vec![0.9, 0.06], vec![0.0, 0.0]], INERT_SENSITIVITY).is_empty());
}

#[test]
fn the_damped_step_solves_a_square_linear_system() {
    let jac = vec![vec![2.0, 0.5], vec![0.1, 1.0]];
    let r = vec![1.0, -0.5];
    let x = damped_step(&jac, &r, 0.0).unwrap();
    for (row, ri) in jac.iter().zip(&r) {
        let jx: f64 = row.iter().zip(&x).map(|(a, b)| a * b).sum();
        assert!((jx + ri).abs() < 1e-12);
    }
    assert!(damped_step(&[vec![1.0, 1.0], vec![1.0, 1.0]], &r, 0.0).is_none());
}

#[test]
fn every_trial_step_is_capped_and_descends_on_an_ill_conditioned_jacobian() {
    // Two responses that move almost alike with two parameters (the shale's UCS and BTS
    // with the compressive scale and σ_t at 8,000 spheres): the Newton step asks for large
    // opposite moves; the damped ones must still lower the linear model's residual.
    let jac = vec![vec![0.35, 0.63], vec![0.78, 1.03]];
    let r = vec![0.054, -0.085];
    let grad: Vec<f64> = (0..2)
        .map(|j| jac.iter().zip(&r).map(|(row, ri)| row[j] * ri).sum())
        .collect();
    let linear = |step: &[f64]| -> f64 {
        let res: Vec<f64> = jac
            .iter()
            .zip(&r)
            .map(|(row, ri)| ri + row.iter().zip(step).map(|(a, b)| a * b).sum::<f64>())
            .collect();
        norm(&res)
    };
    let mut last_norm = f64::INFINITY;
    for &(lambda, fraction) in TRIAL_STEPS {
        let step = capped_step(&jac, &r, lambda, fraction, &[false, false]).unwrap();
        assert!(
            step.iter().all(|s| s.abs() <= 2f64.ln() + 1e-12),
            "{step:?}"
        );
        assert!(linear(&step) < norm(&r), "λ {lambda}: {step:?}");
        let size = norm(&step);
        assert!(
            size <= last_norm + 1e-12,
            "the steps shrink as they are damped"
        );
        last_norm = size;
    }
    // The most damped step points down each parameter's own gradient.
    let damped = capped_step(&jac, &r, 10.0, 1.0, &[false, false]).unwrap();
    for (s, g) in damped.iter().zip(&grad) {
        assert!(s * g < 0.0, "{damped:?} against the gradient {grad:?}");
    }
}

#[test]
fn a_frozen_parameter_does_not_move_and_the_others_still_step() {
    // Two targets, two parameters, the second moving nothing (saturated).
    let jac = vec![vec![0.5, 0.0], vec![0.8, 1e-6]];
    let r = vec![0.1, 0.2];
    let step = capped_step(&jac, &r, 1e-3, 1.0, &[false, true]).unwrap();
    assert_eq!(step[1], 0.0);
    assert!(step[0] < 0.0, "{step:?}");
    // The least-squares step of the free one: −(Jᵀr)/(JᵀJ), damped by 1e-3.
    let expected = -(0.5 * 0.1 + 0.8 * 0.2) / ((0.5f64 * 0.5 + 0.8 * 0.8) * (1.0 + 1e-3));
    assert!((step[0] - expected).abs() < 1e-12, "{step:?} {expected}");
    assert!(capped_step(&jac, &r, 1e-3, 1.0, &[true, true]).is_none());
}

#[test]
fn a_tolerance_inside_the_packings_noise_is_said_with_the_seeds_that_resolve_it() {
    let spec =
        Specimen::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-ucs.toml"))
            .unwrap();
    let setup = Setup {
        ucs: Some(spec),
        bts: None,
        usc: None,
        targets: vec![(Response::UcsMpa, 17.0), (Response::YoungModulusGpa, 3.8)],
        parameters: vec![Parameter::CompressiveScale, Parameter::Alpha],
        spheres: Some(1500),
        seeds: 1,
        tolerance: 0.02,
        max_iterations: 12,
        cache: None,
        check_noise: true,
        ranks: crate::study::farm::StudyRanks::one_process(),
    };
    // One packing scatters the UCS by 3 % (the mean of one seed by ±6 %: out), the modulus
    // by 0.5 % (±1 %: in).
    let text = noise::noisy_targets(&setup, &[0.03, 0.005], 1500);
    assert!(
        text.contains("ucs_mpa: one packing scatters by 3.0 % at 1500 spheres"),
        "{text}"
    );
    assert!(text.contains("a mean over 1 by ±6.0 %"), "{text}");
    assert!(text.contains("fitted to its noise only"), "{text}");
    assert!(text.contains("--seeds 9 or more spheres"), "{text}");
    assert!(!text.contains("young_modulus_gpa"), "{text}");
    assert_eq!(noise::noisy_targets(&setup, &[0.005, 0.005], 1500), "");
}

/// A converged outcome that ended at `values` (what `calibrated_text` reads of it).
fn ended_at(values: &[(Parameter, f64)]) -> Outcome {
    Outcome {
        parameters: values.iter().map(|v| v.0).collect(),
        start: vec![1.0; values.len()],
        end: values.iter().map(|v| v.1).collect(),
        targets: vec![],
        responses: vec![],
        errors: vec![],
        spread: vec![],
        converged: true,
        reason: String::new(),
        iterations: 1,
        history: vec![],
        sensitivity: vec![],
        runs: 0,
        cached_runs: 0,
        spheres: Some(0),
        seeds: 1,
    }
}

#[test]
fn a_calibrated_file_holds_exactly_the_values_the_calibration_ran() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/concrete-ucs.toml");
    let spec = Specimen::load(&path).unwrap();
    let awkward = [
        vec![
            (Parameter::Alpha, 0.923_726_680_994_304_2),
            (Parameter::CompressiveScale, 0.711_512_345_678_9),
            (Parameter::TensileStrength, 10.515_112_345_67),
        ],
        vec![
            (Parameter::LcsScale, 1.234_567_890_123),
            (Parameter::CompressiveScale, 0.876_543_210_987),
            (Parameter::YoungModulus, 29.111_111_111_11),
        ],
        vec![(Parameter::ShearStrength, 13.510_101_010_1)],
        vec![(Parameter::AlphaFactor, 0.912_345_678_901_234_5)],
    ];
    for values in awkward {
        let ran = apply(&spec, &values).unwrap();
        let outcome = ended_at(&values);
        let written = calibrated_text(&spec, &outcome, "# header\n").unwrap();
        let read = Specimen::parse(&written, "calibrated.toml").unwrap();
        let json = |s: &Specimen| {
            (
                serde_json::to_string(&s.file().material).unwrap(),
                serde_json::to_string(&s.file().model.alpha).unwrap(),
            )
        };
        assert_eq!(json(&read), json(&ran), "{values:?}\n{written}");
    }
}

#[test]
fn calibrated_files_keep_their_comments_and_scale_every_lcs_row() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-ucs.toml");
    let spec = Specimen::load(&path).unwrap();
    let outcome = ended_at(&[(Parameter::CompressiveScale, 0.5), (Parameter::Alpha, 1.2)]);
    let t = calibrated_text(&spec, &outcome, "# header\n").unwrap();
    assert!(t.starts_with("# header\n# Cement plug"), "{t}");
    assert!(
        t.contains("shear_strength_mpa = 4.25  # calibrated (was 8.5); tau_f = UCS/2 (Sec. 10.1)"),
        "{t}"
    );
    assert!(
        t.contains("limit_compressive_stress_mpa = [4.25, 4.5, 5.5]   # LCS1-3 (Fig. 10)"),
        "{t}"
    );
    assert!(
        t.contains("{ confinement_psi = 70, limit_compressive_stress_mpa = [4.25, 4.5, 5.5] },"),
        "{t}"
    );
    assert!(
        t.contains(
            "{ confinement_psi = 4000, limit_compressive_stress_mpa = [10.5, 11.5, 13.0] },"
        ),
        "{t}"
    );
    assert!(
        t.contains("alpha = 1.2  # calibrated (was \"from-packing\"); Eq. 22"),
        "{t}"
    );
    // Untouched lines are as they were, comments and all.
    assert!(
        t.contains("tensile_strength_mpa = 4.8      # sigma_t^f = 1.6 x BTS"),
        "{t}"
    );
}

#[test]
fn an_alpha_factor_is_added_to_a_file_that_leaves_it_at_its_default() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-ucs.toml");
    let spec = Specimen::load(&path).unwrap();
    assert_eq!(spec.file().model.alpha_factor, 1.0);
    let t = calibrated_text(&spec, &ended_at(&[(Parameter::AlphaFactor, 0.9)]), "").unwrap();
    assert!(
        t.contains("alpha_factor = 0.9  # calibrated (the default was 1)"),
        "{t}"
    );
    // α itself stays Eq. 22's on each packing.
    assert!(t.contains("alpha = \"from-packing\""), "{t}");
    let read = Specimen::parse(&t, "calibrated.toml").unwrap();
    assert_eq!(read.file().model.alpha_factor, 0.9);
}
