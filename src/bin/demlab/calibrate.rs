//! `demlab calibrate`: the library's calibration with progress on the terminal, tables at the
//! end, and the calibrated specimen files of the material.

use crate::args::CalibrateArgs;
use anyhow::{Context, Result};
use demlab::input::Specimen;
use demlab::study::calibrate::{
    Outcome, Parameter, Response, Setup, calibrate as run, default_targets, write_calibrated_files,
};
use std::time::Instant;

pub fn calibrate(args: CalibrateArgs) -> Result<()> {
    let setup = setup(&args)?;
    let pool = crate::thread_pool(crate::ranks::default_threads(args.threads))?;
    let t0 = Instant::now();
    let names: Vec<&str> = setup.parameters.iter().map(|p| p.key()).collect();
    // Across ranks every rank iterates alike on the gathered runs; rank 0 prints and writes.
    let root = setup.ranks.is_root();
    if root {
        println!(
            "calibrating {} on {} at {}, {} seeds: targets {}",
            names.join(", "),
            [&args.ucs, &args.bts, &args.usc]
                .iter()
                .filter_map(|p| p.as_ref().map(|p| p.display().to_string()))
                .collect::<Vec<_>>()
                .join(" and "),
            args.spheres,
            args.seeds,
            setup
                .targets
                .iter()
                .map(|(r, v)| format!("{}={v}", r.key()))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let outcome = pool
        .install(|| {
            run(&setup, |it| {
                if root {
                    print_iteration(&setup, it, t0)
                }
            })
        })
        .map_err(|e| crate::ranks::alike(e.into()))?;
    if !root {
        // The outcome is rank 0's too: the same exit.
        if !outcome.converged {
            return Err(crate::ranks::alike(anyhow::anyhow!(
                "the calibration did not converge (rank 0 wrote the drafts)"
            )));
        }
        return Ok(());
    }
    let secs = t0.elapsed().as_secs_f64();
    print_tables(&outcome);
    println!(
        "{} ({} in {secs:.0} s)",
        if outcome.converged {
            format!("converged: {}", outcome.reason)
        } else {
            format!("not converged: {}", outcome.reason)
        },
        outcome.runs_made()
    );
    let material = setup.reference().expect("one file");
    let written = write_calibrated_files(&args.out, material, &outcome, secs)?;
    println!(
        "wrote {} {} specimen files ({}) and {}",
        written.len(),
        if outcome.converged {
            "calibrated"
        } else {
            "draft"
        },
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        args.out.join("calibration.json").display()
    );
    // A script must not take a draft for a calibration.
    if !outcome.converged {
        return Err(crate::ranks::alike(anyhow::anyhow!(
            "the calibration did not converge: the {} files written to {} are drafts (their \
             header says NOT converged), not calibrated files",
            written.len(),
            args.out.display()
        )));
    }
    Ok(())
}

/// One iteration on the terminal: its parameters and responses with their errors.
fn print_iteration(setup: &Setup, it: &demlab::study::calibrate::Iteration, t0: Instant) {
    println!(
        "iteration {:>2} [{:>6.0} s, {} runs]: {} -> {}",
        it.iteration,
        t0.elapsed().as_secs_f64(),
        it.runs,
        setup
            .parameters
            .iter()
            .zip(&it.parameters)
            .map(|(p, v)| format!("{} {v:.4}", p.key()))
            .collect::<Vec<_>>()
            .join(", "),
        setup
            .targets
            .iter()
            .zip(it.responses.iter().zip(&it.errors))
            .map(|((r, _), (v, e))| format!("{} {v:.3} ({:+.1} %)", r.key(), 100.0 * e))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

/// The calibration the flags ask for: the files, the targets (`--target` or the files'
/// references), the parameters (`--fit` or one a target), the folder made.
fn setup(args: &CalibrateArgs) -> Result<Setup> {
    let ucs = args.ucs.as_ref().map(|p| Specimen::load(p)).transpose()?;
    let bts = args.bts.as_ref().map(|p| Specimen::load(p)).transpose()?;
    let usc = args.usc.as_ref().map(|p| Specimen::load(p)).transpose()?;
    anyhow::ensure!(
        ucs.is_some() || bts.is_some() || usc.is_some(),
        "give the material's --ucs file, its --bts file, its --usc file, or several"
    );
    let mut targets: Vec<(Response, f64)> = Vec::new();
    for t in &args.targets {
        let (k, v) = t
            .split_once('=')
            .with_context(|| format!("--target {t}: write RESPONSE=VALUE, e.g. ucs_mpa=17"))?;
        let r = Response::parse(k.trim()).map_err(anyhow::Error::msg)?;
        let v: f64 = v
            .trim()
            .parse()
            .with_context(|| format!("--target {t}: the value must be a number"))?;
        targets.retain(|(q, _)| *q != r);
        targets.push((r, v));
    }
    if args.targets.is_empty() {
        targets = default_targets(ucs.as_ref(), bts.as_ref(), usc.as_ref());
    }
    let parameters: Vec<Parameter> = if args.fit.is_empty() {
        targets.iter().map(|(r, _)| r.default_parameter()).collect()
    } else {
        args.fit
            .iter()
            .map(|s| Parameter::parse(s.trim()))
            .collect::<Result<_, _>>()
            .map_err(anyhow::Error::msg)?
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let setup = Setup {
        ucs,
        bts,
        usc,
        targets,
        parameters,
        spheres: args.spheres.spheres(),
        seeds: args.seeds as usize,
        tolerance: args.tolerance,
        max_iterations: args.max_iterations,
        cache: Some(args.out.join("runs.jsonl")),
        check_noise: true,
        ranks: crate::ranks::study_ranks()
            .in_groups(args.ranks_per_run as usize)
            .map_err(|e| crate::ranks::alike(anyhow::anyhow!(e)))?,
    };
    Ok(setup)
}

fn print_tables(o: &Outcome) {
    println!("\n| parameter | start | calibrated | change |\n|---|---|---|---|");
    for ((p, a), b) in o.parameters.iter().zip(&o.start).zip(&o.end) {
        println!(
            "| {} | {a:.4} {u} | {b:.4} {u} | {:+.1} % |",
            p.key(),
            100.0 * (b / a - 1.0),
            u = p.unit()
        );
    }
    println!(
        "\n| response | target | reached | error | one packing's spread |\n|---|---|---|---|---|"
    );
    for ((((r, t), v), e), s) in o
        .targets
        .iter()
        .zip(&o.responses)
        .zip(&o.errors)
        .zip(&o.spread)
    {
        println!(
            "| {} | {t:.3} | {v:.3} | {:+.1} % | {:.1} % |",
            r.key(),
            100.0 * e,
            100.0 * s
        );
    }
    if o.sensitivity.is_empty() {
        return;
    }
    println!(
        "\nsensitivity at the solution: % change of each response per % change of each parameter"
    );
    let head: Vec<&str> = o.parameters.iter().map(|p| p.key()).collect();
    println!(
        "| response | {} |\n|---|{}",
        head.join(" | "),
        "---|".repeat(head.len())
    );
    for ((r, _), row) in o.targets.iter().zip(&o.sensitivity) {
        println!(
            "| {} | {} |",
            r.key(),
            row.iter()
                .map(|v| format!("{v:+.2}"))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
}
