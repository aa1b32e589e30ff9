//! `demlab bench`: the step loop of a cement UCS run, timed.

use crate::args::BenchArgs;
use anyhow::Result;
use demlab::session::{RunOptions, Session};
use std::time::Instant;

/// Packs (or loads the cached packing), creates the bonds, then times exactly the step loop of
/// a UCS run (platen moving, jacket pressure on, sampling off).
pub fn bench(args: BenchArgs) -> Result<()> {
    let pool = crate::thread_pool(args.threads)?;
    let threads = pool.current_num_threads();
    pool.install(|| -> Result<()> {
        let spec = demlab::input::default_specimen();
        let t0 = Instant::now();
        let mut session = Session::new(
            spec,
            &RunOptions {
                spheres: Some(args.spheres),
                sample_every: Some(u64::MAX),
                ..RunOptions::default()
            },
        )?;
        let setup = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        session.advance(args.steps)?;
        let wall = t1.elapsed().as_secs_f64();
        let w = session.world();
        let n = w.particles().len();
        let rate = n as f64 * args.steps as f64 / wall;
        println!("spheres            {n}");
        println!("bonds per sphere   {:.2}", w.coordination());
        println!("steps              {}", args.steps);
        println!("threads            {threads}");
        println!(
            "setup s            {setup:.2}{}",
            if session.packing_from_cache {
                " (cached packing)"
            } else {
                ""
            }
        );
        println!("wall s             {wall:.3}");
        println!("particle-steps/s   {rate:.3e}");
        println!(
            "memory per sphere  {:.0} B",
            w.memory_bytes() as f64 / n as f64
        );
        println!("particle_steps_per_s={rate:.0}");
        Ok(())
    })
}
