//! `demlab-ui`: the desktop lab.

use clap::Parser;
use demlab_ui::{LabApp, LaunchOptions};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "demlab-ui",
    version,
    about = "The demlab desktop lab: a live bonded-DEM test in 3D with its stress–strain curve"
)]
struct Args {
    /// Specimen file to open (default: specimens/cement-ucs.toml).
    #[arg(long)]
    specimen: Option<PathBuf>,
    /// Folder of the specimen list.
    #[arg(long, default_value = "specimens")]
    specimens: PathBuf,
    /// Sphere count (default: the file's, at most 4000).
    #[arg(long)]
    spheres: Option<usize>,
    /// Start at once and pause after this many steps.
    #[arg(long)]
    run_steps: Option<u64>,
    /// Run the confinement sweep at once (the brittle–ductile demo).
    #[arg(long)]
    sweep: bool,
    /// Save a screenshot of the window once the run got to --run-steps (or ended), then exit.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Window size in points, WIDTHxHEIGHT.
    #[arg(long, default_value = "1400x860")]
    size: String,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let (w, h) = args
        .size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<f32>().ok()?, h.parse::<f32>().ok()?)))
        .filter(|(w, h)| *w >= 400.0 && *h >= 300.0)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "--size {}: must be WIDTHxHEIGHT, at least 400x300",
                args.size
            )
        })?;
    if let Some(p) = &args.specimen {
        // Fail on the command line, not in the window, when the file is bad.
        demlab::input::Specimen::load(p)?;
    }
    let launch = LaunchOptions {
        specimen: args.specimen,
        specimens_dir: args.specimens,
        spheres: args.spheres,
        run_steps: args.run_steps,
        sweep: args.sweep,
        screenshot: args.screenshot,
    };
    let options = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_inner_size([w, h])
            .with_title("demlab — virtual rock and concrete lab"),
        renderer: eframe::Renderer::Glow,
        ..Default::default()
    };
    eframe::run_native(
        "demlab",
        options,
        Box::new(move |_cc| Ok(Box::new(LabApp::new(launch)))),
    )
    .map_err(|e| anyhow::anyhow!("the window could not open: {e}"))
}
