//! The `demlab` command line: a thin face over the library's session and output pipeline.

mod args;
mod bench;
mod calibrate;
mod commands;
mod ranks;
mod run;
mod sweep;

use anyhow::Result;
use args::{Cli, Command, CommonRun};
use clap::Parser;
use demlab::input::Specimen;

/// The specimen `cargo run` uses with no arguments: the cement UCS at a small sphere count.
const DEFAULT_SPHERES: usize = 4000;

/// The error and its causes, each said once: a message that holds its cause's text already
/// (`"{path}: {source}"`) is not followed by it again.
fn message(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let said = cause.to_string();
        if text.contains(&said) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&said);
    }
    text
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = ranks::launch().and_then(|()| dispatch(cli)) {
        let (rank, ranks) = ranks::rank();
        let collective = e.downcast_ref::<ranks::Collective>().is_some();
        if ranks == 1 || collective {
            // Every rank reached a collective error alike: rank 0 says it once.
            if rank == 0 {
                eprintln!("error: {}", message(&e));
            }
        } else {
            eprintln!("error (rank {rank} of {ranks}): {}", message(&e));
        }
        if !collective {
            ranks::abort_all(1);
        }
        ranks::finish();
        std::process::exit(1);
    }
    ranks::finish();
}

fn dispatch(cli: Cli) -> Result<()> {
    choose_bond_kernel()?;
    // A run, a resumed run and the bench step one world across ranks; the studies hand their
    // runs out to them (study::farm). The others would run once per rank and write the same
    // files at once.
    let distributed = matches!(
        cli.command,
        None | Some(
            Command::Run(_)
                | Command::Resume(_)
                | Command::Bench(_)
                | Command::Validate(_)
                | Command::Sweep(_)
                | Command::Calibrate(_)
        )
    );
    let (_, ranks) = ranks::rank();
    anyhow::ensure!(
        distributed || ranks == 1,
        "this command does not run across MPI ranks (run, resume, bench, validate, sweep and \
         calibrate do): start it without mpirun, or with -np 1"
    );
    match cli.command {
        None => {
            println!(
                "demlab: no command given; running the default test (cement UCS, {DEFAULT_SPHERES} spheres)."
            );
            println!(
                "        `demlab --help` lists the commands; `demlab run specimens/<file>.toml` runs any test."
            );
            let spec = demlab::input::default_specimen();
            let opts = CommonRun {
                spheres: Some(DEFAULT_SPHERES),
                sample_every: 50,
                ..CommonRun::default()
            };
            run::run(spec, &opts)
        }
        Some(Command::Run(args)) => {
            let spec = Specimen::load(&args.specimen)?;
            run::run(spec, &args.opts)
        }
        Some(Command::Pack(args)) => commands::pack(args),
        Some(Command::Affine(args)) => commands::affine(args),
        Some(Command::Validate(args)) => commands::validate(args),
        Some(Command::Bench(args)) => bench::bench(args),
        Some(Command::Render(args)) => commands::render_frame(args),
        Some(Command::Resume(args)) => run::resume(&args),
        Some(Command::Calibrate(args)) => calibrate::calibrate(args),
        Some(Command::Sweep(args)) => sweep::sweep(args),
    }
}

/// `DEMLAB_BOND_KERNEL=scalar|avx2|avx512` chooses the bond pass (default: AVX2 where the CPU
/// has it; every kernel gives the same bits, so this is for measuring them against each other).
fn choose_bond_kernel() -> Result<()> {
    let Some(v) = std::env::var_os("DEMLAB_BOND_KERNEL") else {
        return Ok(());
    };
    let v = v.to_string_lossy();
    let kernel = demlab::solver::BondKernel::parse(v.trim())
        .map_err(|e| anyhow::anyhow!("DEMLAB_BOND_KERNEL: {e}"))?;
    demlab::solver::set_bond_kernel(kernel).map_err(|e| anyhow::anyhow!("DEMLAB_BOND_KERNEL: {e}"))
}

/// A rayon pool of `threads` workers (default: all cores).
fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        anyhow::ensure!(t >= 1, "--threads must be at least 1");
        b = b.num_threads(t);
    }
    Ok(b.build()?)
}
