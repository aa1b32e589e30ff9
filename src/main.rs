//! The `demlab` command line.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use demlab::session::{Progress, RunOptions, Session};
use demlab::specimen::Specimen;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The specimen `cargo run` uses with no arguments: the cement UCS at a small sphere count.
const DEFAULT_SPHERES: usize = 4000;

#[derive(Parser)]
#[command(
    name = "demlab",
    version,
    about = "A virtual rock- and concrete-mechanics laboratory (bonded DEM, Oñate et al.)"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run one lab test from a specimen file.
    Run(RunArgs),
    /// Pack a specimen and write its spheres as CSV.
    Pack(PackArgs),
    /// Run the paper's tests and print the comparison table.
    Validate(ValidateArgs),
    /// Time the step loop of a cement UCS run.
    Bench(BenchArgs),
    /// Draw a saved frame (`demlab run --frame F.json`) as PNG, from any camera.
    Render(RenderArgs),
}

#[derive(clap::Args)]
struct RenderArgs {
    /// A frame saved by `demlab run --frame`.
    frame: PathBuf,
    /// Output PNG.
    #[arg(long)]
    out: PathBuf,
    /// Colour field: damage, displacement-x/-y/-z, displacement, broken-mode, axial-stress.
    #[arg(long, default_value = "damage", value_parser = demlab::render::ColorField::parse)]
    field: demlab::render::ColorField,
    /// Camera: front, top or oblique (default: top for discs, front otherwise).
    #[arg(long, value_parser = demlab::render::View::parse)]
    view: Option<demlab::render::View>,
    /// Orbit camera instead: degrees about the axis from the front (with --pitch).
    #[arg(long)]
    yaw: Option<f64>,
    /// Orbit camera: degrees above the horizontal plane.
    #[arg(long, default_value_t = 20.0)]
    pitch: f64,
    /// Perspective with the eye this many specimen sizes away (default: orthographic).
    #[arg(long)]
    perspective: Option<f64>,
    /// Cut the specimen open through its axis (Fig. 18).
    #[arg(long)]
    section: bool,
    /// Hide the broken-bond markers.
    #[arg(long)]
    no_broken: bool,
    #[arg(long, default_value_t = 1024)]
    width: u32,
    #[arg(long, default_value_t = 1024)]
    height: u32,
    #[arg(long, default_value_t = 1.0)]
    zoom: f64,
}

#[derive(clap::Args)]
struct BenchArgs {
    #[arg(long, default_value_t = 70_000)]
    spheres: usize,
    #[arg(long, default_value_t = 1000)]
    steps: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(clap::Args)]
struct ValidateArgs {
    /// Every test at a reduced sphere count (minutes instead of an hour).
    #[arg(long)]
    quick: bool,
    /// Write the rows as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Folder of the specimen files.
    #[arg(long, default_value = "specimens")]
    specimens: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// α of Eq. 21 for every test instead of the files': a number, or "from-packing".
    #[arg(long, value_parser = demlab::session::parse_alpha)]
    alpha: Option<demlab::specimen::AlphaMode>,
    /// Run only the tests whose name contains this.
    #[arg(long)]
    only: Option<String>,
    /// Run each test on this many packings (the file's seed and the next ones) and report the
    /// mean and the range: the scatter of one packing against another.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=100))]
    seeds: u64,
}

#[derive(clap::Args)]
struct RunArgs {
    /// Specimen file (TOML).
    specimen: PathBuf,
    #[command(flatten)]
    opts: CommonRun,
}

#[derive(clap::Args, Clone, Default)]
struct CommonRun {
    /// Sphere count (default: the file's).
    #[arg(long)]
    spheres: Option<usize>,
    /// Packing seed (default: the file's).
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Stop after this many steps.
    #[arg(long)]
    max_steps: Option<u64>,
    /// Stop at this axial strain.
    #[arg(long)]
    max_strain: Option<f64>,
    /// Run at this confining pressure [MPa] instead of the file's (UCS and triaxial files; the
    /// LCS row follows it where the file has a `limit_compressive_stress_by_confinement` table).
    #[arg(long, conflicts_with = "confinement_psi")]
    confinement_mpa: Option<f64>,
    /// The same in psi (the cement files' unit).
    #[arg(long)]
    confinement_psi: Option<f64>,
    /// Time series CSV (default: demlab-out/<name>.csv).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// End figures as JSON (default: demlab-out/<name>.json).
    #[arg(long)]
    summary: Option<PathBuf>,
    /// Sample every K steps.
    #[arg(long, default_value_t = 50)]
    sample_every: u64,
    /// α of Eq. 21 instead of the file's: a number, "from-packing" (Eq. 22) or "calibrate-elastic".
    #[arg(long, value_parser = demlab::session::parse_alpha)]
    alpha: Option<demlab::specimen::AlphaMode>,
    /// Write renders and the stress–strain plot as PNG into this folder.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Also render a frame every K steps (with --png).
    #[arg(long)]
    png_every: Option<u64>,
    /// Colour field of the renders and the recording: damage, displacement-x, -y, -z,
    /// displacement, broken-mode, axial-stress.
    #[arg(long, default_value = "damage", value_parser = demlab::render::ColorField::parse)]
    png_field: demlab::render::ColorField,
    /// Record the run to a Rerun .rrd file.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Log the particles to the recording every K steps (the curves at every sample).
    #[arg(long, default_value_t = 1000)]
    record_every: u64,
    /// Save the end state as a frame (JSON) that `demlab render` draws again.
    #[arg(long)]
    frame: Option<PathBuf>,
    /// Write the bond orientation study (the paper's Fig. 11) as CSV: the mean normal and
    /// shear interface stress of the bonds by inclination to the loading axis, in 10° bins,
    /// at half the peak and at the peak.
    #[arg(long)]
    orientation: Option<PathBuf>,
}

#[derive(clap::Args)]
struct PackArgs {
    specimen: PathBuf,
    #[arg(long)]
    spheres: Option<usize>,
    #[arg(long)]
    seed: Option<u64>,
    /// Output CSV (x,y,z,r,skin in metres).
    #[arg(long)]
    out: PathBuf,
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = dispatch(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        None => {
            println!(
                "demlab: no command given; running the default test (cement UCS, {DEFAULT_SPHERES} spheres)."
            );
            println!(
                "        `demlab --help` lists the commands; `demlab run specimens/<file>.toml` runs any test."
            );
            let spec = demlab::specimen::default_specimen();
            let opts = CommonRun {
                spheres: Some(DEFAULT_SPHERES),
                sample_every: 50,
                ..Default::default()
            };
            run(spec, &opts)
        }
        Some(Command::Run(args)) => {
            let spec = Specimen::load(&args.specimen)?;
            run(spec, &args.opts)
        }
        Some(Command::Pack(args)) => pack(args),
        Some(Command::Validate(args)) => validate(args),
        Some(Command::Bench(args)) => bench(args),
        Some(Command::Render(args)) => render_frame(args),
    }
}

fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        anyhow::ensure!(t >= 1, "--threads must be at least 1");
        b = b.num_threads(t);
    }
    Ok(b.build()?)
}

fn run(spec: Specimen, opts: &CommonRun) -> Result<()> {
    let pool = thread_pool(opts.threads)?;
    pool.install(|| run_in_pool(spec, opts))
}

fn run_in_pool(spec: Specimen, opts: &CommonRun) -> Result<()> {
    let confinement_mpa = opts.confinement_mpa.or(opts
        .confinement_psi
        .map(|psi| psi * demlab::specimen::PSI / 1e6));
    let spec = match confinement_mpa {
        Some(mpa) => spec.with_loading(Some(mpa), None)?,
        None => spec,
    };
    let name = spec.name().to_string();
    let out_dir = Path::new("demlab-out");
    let csv_path = opts
        .csv
        .clone()
        .unwrap_or_else(|| out_dir.join(format!("{name}.csv")));
    let json_path = opts
        .summary
        .clone()
        .unwrap_or_else(|| out_dir.join(format!("{name}.json")));
    let spheres = opts.spheres.unwrap_or(spec.file.packing.spheres);
    eprintln!("packing {spheres} spheres for {name} ...");
    let t0 = Instant::now();
    let run_opts = RunOptions {
        spheres: opts.spheres,
        seed: opts.seed,
        sample_every: Some(opts.sample_every),
        alpha: opts.alpha,
        orientation_bins: opts.orientation.as_ref().map(|_| 9),
        ..RunOptions::default()
    };
    let mut session = Session::new(spec, &run_opts)?;
    let p = &session.packing;
    eprintln!(
        "packed in {:.1} s{}: porosity {:.3}, N_c {:.2}, alpha {:.3} ({}), {} bonds, dt {:.3e} s",
        t0.elapsed().as_secs_f64(),
        if session.packing_from_cache {
            " (cache)"
        } else {
            ""
        },
        p.porosity,
        p.coordination,
        session.alpha,
        session.alpha_mode.label(),
        session.world().bonds.len(),
        session.world().dt
    );
    // Every output's folder, made before the run so none fails at its end.
    let outputs = [
        Some(&csv_path),
        Some(&json_path),
        opts.record.as_ref(),
        opts.frame.as_ref(),
    ];
    for path in outputs.into_iter().flatten() {
        if let Some(dir) = path.parent()
            && !dir.as_os_str().is_empty()
        {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
    }
    let mut csv = std::io::BufWriter::new(
        std::fs::File::create(&csv_path)
            .with_context(|| format!("cannot write {}", csv_path.display()))?,
    );
    writeln!(csv, "{}", demlab::lab::Sample::CSV_HEADER)?;
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise} | left {eta}] {bar:30} {msg}")
            .unwrap(),
    );
    let max_strain = opts.max_strain.unwrap_or(f64::INFINITY);
    let kind = session.specimen.test();
    let strain_goal = session
        .specimen
        .file
        .loading
        .max_axial_strain
        .min(max_strain);
    let mut written = 0;
    if let Some(dir) = &opts.png {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut next_frame = opts.png_every.unwrap_or(u64::MAX);
    let mut recorder = match &opts.record {
        Some(path) => {
            anyhow::ensure!(opts.record_every >= 1, "--record-every must be at least 1");
            let mut r = demlab::record::Recorder::create(
                path,
                &session,
                demlab::record::RecordOptions {
                    every: opts.record_every,
                    field: opts.png_field,
                },
            )?;
            r.update(&session)?;
            Some(r)
        }
        None => None,
    };
    let interrupted = interrupt_flag();
    let outcome = loop {
        let mut chunk = opts.png_every.map_or(200, |k| k.clamp(1, 200));
        if let Some(m) = opts.max_steps {
            // Stop exactly at K steps, not at the end of the chunk that passes it.
            chunk = chunk.min(m.saturating_sub(session.world().step_count).max(1));
        }
        let r = session.advance(chunk);
        if let Some(rec) = recorder.as_mut() {
            rec.update(&session)?;
        }
        for s in &session.samples()[written..] {
            writeln!(csv, "{}", s.csv_row())?;
        }
        written = session.samples().len();
        if let Some(s) = session.latest() {
            bar.set_position((1000.0 * (s.axial_strain / strain_goal).clamp(0.0, 1.0)) as u64);
            bar.set_message(format!(
                "{} spheres | step {} | strain {:.4} | stress {:.2} MPa | broken {} | {:?}",
                session.world().particles.len(),
                s.step,
                s.axial_strain,
                s.test_stress_mpa(kind),
                s.broken_tension + s.broken_shear,
                session.rig().stage
            ));
        }
        if let (Some(dir), true) = (&opts.png, session.world().step_count >= next_frame) {
            let path = dir.join(format!("{name}_{:08}.png", session.world().step_count));
            write_render(&session, &path, opts.png_field, false)?;
            next_frame += opts.png_every.unwrap_or(u64::MAX);
        }
        match r {
            Err(e) => break Err(e.to_string()),
            Ok(Progress::Finished) => break Ok(()),
            Ok(Progress::Running) => {}
        }
        if interrupted.load(std::sync::atomic::Ordering::Relaxed) {
            session.stop("interrupted (Ctrl-C)");
            break Err("interrupted (Ctrl-C)".to_string());
        }
        if let Some(m) = opts.max_steps
            && session.world().step_count >= m
        {
            session.stop("--max-steps reached");
            break Ok(());
        }
        if session
            .latest()
            .is_some_and(|s| s.axial_strain >= max_strain)
        {
            session.stop("--max-strain reached");
            break Ok(());
        }
    };
    bar.finish_and_clear();
    csv.flush()?;
    if let Some(mut rec) = recorder.take() {
        rec.finish(&session)?;
        println!(
            "recorded {} frames to {} ({:.1} MB)",
            rec.frames(),
            rec.path().display(),
            std::fs::metadata(rec.path()).map_or(0.0, |m| m.len() as f64 / 1e6)
        );
    }
    if let Some(path) = &opts.frame {
        let frame = demlab::frame::Frame::of(&session);
        std::fs::write(path, serde_json::to_string(&frame)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("wrote the end frame to {}", path.display());
    }
    let summary = session.summary();
    std::fs::write(&json_path, serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    println!(
        "{}: peak {:.2} MPa at strain {:.4}, E {} GPa, nu {}, broken bonds {} tension / {} shear of {}, {} steps in {:.1} s",
        summary.specimen,
        summary.peak_stress_mpa,
        summary.strain_at_peak,
        summary
            .young_modulus_gpa
            .map_or("-".into(), |v| format!("{v:.2}")),
        summary
            .poisson_ratio
            .map_or("-".into(), |v| format!("{v:.3}")),
        summary.broken_bonds_tension,
        summary.broken_bonds_shear,
        summary.bonds,
        summary.steps,
        summary.wall_s
    );
    println!("wrote {} and {}", csv_path.display(), json_path.display());
    if let Some(path) = &opts.orientation {
        write_orientation(&session, path)?;
    }
    if let Some(dir) = &opts.png {
        let field = opts.png_field;
        let tag = format!("{field:?}").to_lowercase();
        let outside = dir.join(format!("{name}_{tag}.png"));
        let section = dir.join(format!("{name}_{tag}_section.png"));
        let curve = dir.join(format!("{name}_curve.png"));
        write_render(&session, &outside, field, false)?;
        write_render(&session, &section, field, true)?;
        demlab::render::session_curve(&session, 900, 600)
            .save(&curve)
            .with_context(|| format!("cannot write {}", curve.display()))?;
        println!(
            "wrote {}, {} and {}",
            outside.display(),
            section.display(),
            curve.display()
        );
    }
    if let Err(e) = outcome {
        anyhow::bail!("{e}; the samples up to here are in {}", csv_path.display());
    }
    Ok(())
}

/// The orientation study as CSV, and the ratio r of the bonds nearest the axis on stdout.
fn write_orientation(session: &Session, path: &std::path::Path) -> Result<()> {
    let Some(report) = session.orientation_report() else {
        println!("no orientation study: the run did not load the specimen");
        return Ok(());
    };
    let mut text = String::from(
        "stage,axial_stress_mpa,axial_strain,inclination_deg,bonds,normal_stress_mpa,shear_stress_mpa,normal_to_axial_ratio\n",
    );
    for (stage, sample, bins) in &report.stages {
        for b in bins {
            text += &format!(
                "{stage},{:.6},{:.6e},{:.1},{},{:.6},{:.6},{:.6}\n",
                sample.axial_stress_mpa,
                sample.axial_strain,
                b.inclination_deg,
                b.bonds,
                b.normal_stress_mpa,
                b.shear_stress_mpa,
                b.normal_stress_mpa / sample.axial_stress_mpa
            );
        }
        if let Some(top) = bins.last() {
            println!(
                "orientation at {stage} ({:.2} MPa): bonds within {:.0}° of the axis carry {:.2} MPa, r = {:.3} (Fig. 11: 0.55-0.65)",
                sample.axial_stress_mpa,
                2.0 * (90.0 - top.inclination_deg),
                top.normal_stress_mpa,
                top.normal_stress_mpa / sample.axial_stress_mpa
            );
        }
    }
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

fn pack(args: PackArgs) -> Result<()> {
    let spec = Specimen::load(&args.specimen)?;
    let req = spec.pack_request(args.spheres, args.seed);
    let t0 = Instant::now();
    let (packing, cached) = demlab::pack::pack_cached(&req)?;
    let secs = t0.elapsed().as_secs_f64();
    let s = demlab::pack::stats(&packing, &spec.envelope, spec.settings.interaction_range);
    std::fs::write(&args.out, demlab::pack::to_csv(&packing))
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!("specimen      {}", spec.name());
    println!("spheres       {}", s.spheres);
    println!(
        "packing time  {secs:.1} s{}",
        if cached { " (from cache)" } else { "" }
    );
    println!("porosity      {:.4}", s.porosity);
    println!(
        "N_c           {:.3}  (bonds within beta = {})",
        s.coordination, spec.settings.interaction_range
    );
    println!("alpha (Eq.22) {:.3}", s.alpha);
    println!("max overlap   {:.4} of r_i + r_j", s.max_overlap);
    println!("max gap       {:.4} of r_i + r_j (bonded pairs)", s.max_gap);
    println!("protrusion    {:.4} of r", s.max_protrusion);
    println!("skin spheres  {}", s.skin_spheres);
    let hist: Vec<String> = s
        .coordination_histogram
        .iter()
        .enumerate()
        .map(|(k, n)| format!("{k}:{n}"))
        .collect();
    println!("N_c histogram {}", hist.join(" "));
    println!("wrote {}", args.out.display());
    Ok(())
}

fn validate(args: ValidateArgs) -> Result<()> {
    use demlab::validate::{TABLE_HEADER, TABLE_RULE, table_row};
    let pool = thread_pool(args.threads)?;
    let t0 = Instant::now();
    println!("{TABLE_HEADER}");
    println!("{TABLE_RULE}");
    let rows = pool.install(|| {
        demlab::validate::validate(
            &args.specimens,
            args.quick,
            args.alpha,
            args.only.as_deref(),
            args.seeds as usize,
            |r| {
                println!("{}", table_row(r));
                if let Some(why) = &r.stopped {
                    eprintln!("{}: stopped early: {why}", r.specimen);
                }
            },
        )
    })?;
    println!(
        "\n{} rows in {:.0} s",
        rows.len(),
        t0.elapsed().as_secs_f64()
    );
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&rows)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// Packs (or loads the cached packing), creates the bonds, then times exactly the step loop of
/// a UCS run (platen moving, jacket pressure on, sampling off).
fn bench(args: BenchArgs) -> Result<()> {
    let pool = thread_pool(args.threads)?;
    let threads = pool.current_num_threads();
    pool.install(|| -> Result<()> {
        let spec = demlab::specimen::default_specimen();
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
        let n = w.particles.len();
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

fn write_render(
    session: &Session,
    path: &Path,
    field: demlab::render::ColorField,
    section: bool,
) -> Result<()> {
    use demlab::render::{RenderOptions, axial_section, default_view, render};
    let view = default_view(session.specimen.test());
    let frame = demlab::frame::Frame::of(session);
    let mut caption = frame.caption.clone();
    if section {
        caption.push("section through the axis".into());
    }
    let opts = RenderOptions {
        view,
        section: section.then(|| axial_section(view)),
        field,
        show_broken: true,
        caption,
        ..RenderOptions::default()
    };
    render(&frame, &opts)
        .save(path)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// A flag that Ctrl-C raises: the run loop sees it, stops the session and finishes the CSV,
/// summary and recording before exiting.
fn interrupt_flag() -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    use std::sync::atomic::{AtomicBool, Ordering};
    static FLAG: std::sync::OnceLock<std::sync::Arc<AtomicBool>> = std::sync::OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = std::sync::Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        // A second Ctrl-C while finishing exits at once.
        let _ = ctrlc::set_handler(move || {
            if f.swap(true, Ordering::Relaxed) {
                std::process::exit(130);
            }
        });
        flag
    })
    .clone()
}

fn render_frame(args: RenderArgs) -> Result<()> {
    use demlab::render::{RenderOptions, View, axial_section, render};
    let frame = demlab::frame::Frame::load(&args.frame).map_err(anyhow::Error::msg)?;
    anyhow::ensure!(
        (64..=8192).contains(&args.width) && (64..=8192).contains(&args.height),
        "--width and --height must be between 64 and 8192 pixels"
    );
    anyhow::ensure!(
        args.zoom.is_finite() && args.zoom > 0.0,
        "--zoom must be a positive number"
    );
    let view = match (args.yaw, args.view) {
        (Some(yaw), _) => View::Orbit {
            yaw_deg: yaw,
            pitch_deg: args.pitch,
        },
        (None, Some(v)) => v,
        (None, None) if frame.test == "BTS" || frame.test == "bts" => View::Top,
        (None, None) => View::Front,
    };
    let mut caption = frame.caption.clone();
    if args.section {
        caption.push("section through the axis".into());
    }
    let opts = RenderOptions {
        width: args.width,
        height: args.height,
        view,
        perspective: args.perspective,
        zoom: args.zoom,
        section: args.section.then(|| axial_section(view)),
        field: args.field,
        show_broken: !args.no_broken,
        caption,
        ..RenderOptions::default()
    };
    let t0 = Instant::now();
    let img = render(&frame, &opts);
    img.save(&args.out)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!(
        "rendered {} spheres, {} broken bonds in {:.3} s to {}",
        frame.len(),
        frame.broken.len(),
        t0.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}
