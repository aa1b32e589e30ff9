//! `demlab bench`: the step loop of a cement UCS run, timed, with the time per stage and the
//! memory per sphere and per bond.

use crate::args::BenchArgs;
use crate::ranks;
use anyhow::Result;
use demlab::session::{RunOptions, Session, peak_resident_memory, resident_memory};
use std::time::Instant;

/// Packs (or loads the cached packing), creates the bonds, then times exactly the step loop of
/// a UCS run (platen moving, jacket pressure on, sampling off).
pub fn bench(args: BenchArgs) -> Result<()> {
    if args.bandwidth {
        return bandwidth();
    }
    let pool = crate::thread_pool(ranks::default_threads(args.threads))?;
    let threads = pool.current_num_threads();
    pool.install(|| -> Result<()> {
        let spec = demlab::input::default_specimen();
        let t0 = Instant::now();
        let options = ranks::for_this_rank(RunOptions {
            spheres: Some(args.spheres),
            sample_every: Some(u64::MAX),
            ..RunOptions::default()
        });
        // Under MPI rank 0 packs, the others build the same session from its cached packing;
        // every rank steps its part.
        let prepared = if ranks::is_root() {
            Some(Session::new(spec.clone(), &options)?)
        } else {
            None
        };
        let rebuild = || Session::new(spec, &options);
        let mut session = ranks::share(prepared, rebuild)?;
        let setup = t0.elapsed().as_secs_f64();
        let before = session.world().stage_times();
        let rig_before = session.rig_seconds();
        // The world as it is stored while it steps: each rank of a distributed run holds its
        // own bonds until something reads the whole (issue 38).
        session.set_whole_after_advance(false);
        let t1 = Instant::now();
        session.advance(args.steps)?;
        let wall = t1.elapsed().as_secs_f64();
        let stored = (
            session.world().memory_bytes() as f64,
            session.world().bond_memory_bytes() as f64,
            resident_memory(),
            peak_resident_memory(),
        );
        // The largest of the other ranks' (each rank's own arrays; rank 0 alone keeps the
        // bonds' topology and measures the acoustic emission).
        let others = |v: f64| ranks::max(if ranks::is_root() { 0 } else { v as u64 }) as f64;
        let largest = (
            others(stored.0),
            others(stored.2.unwrap_or(0.0)),
            others(stored.3.unwrap_or(0.0)),
        );
        // Rank 0 prints from the whole world; the others keep their own parts.
        session.synchronise_on_root();
        // The largest subdomain surface: the ghosts of the rank that reads the most.
        let ghosts = ranks::max(session.world().traffic().map_or(0, |t| t.ghosts as u64));
        if !ranks::is_root() {
            return Ok(());
        }
        let w = session.world();
        let n = w.particles().len();
        let nb = w.bonds().len();
        let rate = n as f64 * args.steps as f64 / wall;
        let times = w.stage_times();
        let stage = |a: f64, b: f64| {
            let s = a - b;
            format!("{s:8.3} s  {:5.1} %", 100.0 * s / wall)
        };
        println!("spheres            {n}");
        println!(
            "bonds              {nb} ({:.2} per sphere)",
            w.coordination()
        );
        println!("contact candidates {}", w.contacts().candidates());
        println!("steps              {}", args.steps);
        println!("threads            {threads}");
        println!(
            "bond kernel        {} ({} bond(s) an instruction)",
            w.bond_kernel(),
            w.bond_kernel().lanes()
        );
        println!(
            "setup s            {setup:.2}{}",
            if session.packing_source().0 {
                " (cached packing)"
            } else {
                ""
            }
        );
        println!("wall s             {wall:.3}");
        println!("  bond pass        {}", stage(times.bonds, before.bonds));
        println!(
            "  contact pass     {}",
            stage(times.contacts, before.contacts)
        );
        println!(
            "  particle pass    {}",
            stage(times.particles, before.particles)
        );
        println!(
            "  contact refresh  {}",
            stage(times.refresh, before.refresh)
        );
        println!(
            "  rig              {}",
            stage(session.rig_seconds(), rig_before)
        );
        if let Some(traffic) = w.traffic() {
            let (_, ranks) = w.rank();
            println!(
                "  exchange         {}",
                stage(times.exchange, before.exchange)
            );
            println!(
                "ranks              {ranks} (rank 0 steps {} spheres with {threads} thread(s))",
                n.div_ceil(ranks)
            );
            println!(
                "exchange per step  {:.1} kB sent by rank 0 ({} values of 8 bytes); ghosts {} on \
                 rank 0, {ghosts} on the rank with the most",
                traffic.step_bytes_sent as f64 / traffic.steps.max(1) as f64 / 1e3,
                traffic.step_bytes_sent / 8 / traffic.steps.max(1),
                traffic.ghosts
            );
        }
        println!("particle-steps/s   {rate:.3e}");
        println!(
            "bond-steps/s       {:.3e}",
            nb as f64 * args.steps as f64 / wall
        );
        let (bytes, bond_bytes, resident, peak_stepping) = stored;
        println!(
            "memory (arrays)    {:.1} MB: {:.0} B per sphere, {:.0} B per bond",
            bytes / 1e6,
            bytes / n as f64,
            bond_bytes / nb.max(1) as f64
        );
        if w.rank().1 > 1 {
            println!(
                "  as stored        rank 0 {:.1} MB, the largest other rank {:.1} MB of arrays; \
                 resident after the steps rank 0 {:.1} MB, the largest other {:.1} MB; peak \
                 before the world is made whole rank 0 {:.1} MB, the largest other {:.1} MB",
                bytes / 1e6,
                largest.0 / 1e6,
                resident.unwrap_or(0.0) / 1e6,
                largest.1 / 1e6,
                peak_stepping.unwrap_or(0.0) / 1e6,
                largest.2 / 1e6
            );
        }
        if let Some(peak) = peak_resident_memory() {
            println!(
                "peak resident      {:.1} MB ({:.0} B per sphere)",
                peak / 1e6,
                peak / n as f64
            );
        }
        println!("particle_steps_per_s={rate:.0}");
        Ok(())
    })
}

/// A STREAM-like triad a[i] = b[i] + s·c[i] over arrays far larger than the caches, on one
/// thread and on all: the memory bandwidth the step loop's traffic is measured against.
fn bandwidth() -> Result<()> {
    let n = 1 << 25; // 3 × 256 MiB of f64
    let mut a = vec![0.0f64; n];
    let b = vec![1.0f64; n];
    let c = vec![2.0f64; n];
    for threads in [1, rayon::current_num_threads().max(2)] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let best = pool.install(|| {
            use rayon::prelude::*;
            (0..5)
                .map(|_| {
                    let t = Instant::now();
                    a.par_chunks_mut(1 << 16)
                        .zip(b.par_chunks(1 << 16))
                        .zip(c.par_chunks(1 << 16))
                        .for_each(|((a, b), c)| {
                            for k in 0..a.len() {
                                a[k] = b[k] + 3.0 * c[k];
                            }
                        });
                    t.elapsed().as_secs_f64()
                })
                .fold(f64::INFINITY, f64::min)
        });
        std::hint::black_box(&a);
        println!(
            "triad, {threads} thread(s): {:.1} GB/s (24 bytes an element)",
            24.0 * n as f64 / best / 1e9
        );
    }
    Ok(())
}
