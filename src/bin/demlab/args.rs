//! The command line's arguments (clap derive), turned into the library's typed options.

use clap::{Parser, Subcommand};
use demlab::output::{OutputOptions, PngOptions};
use demlab::session::RunOptions;
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "demlab",
    version,
    about = "A virtual rock- and concrete-mechanics laboratory (bonded DEM, Oñate et al.)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run one lab test from a specimen file.
    Run(Box<RunArgs>),
    /// Pack a specimen and write its spheres as CSV.
    Pack(PackArgs),
    /// Run the paper's tests and print the comparison table.
    Validate(ValidateArgs),
    /// Time the step loop of a cement UCS run.
    Bench(BenchArgs),
    /// Draw a saved frame (`demlab run --frame F.json`) as PNG, from any camera.
    Render(RenderArgs),
    /// Fit a material's micro parameters (α, σ_t, τ_f, LCS) to its measured modulus, UCS, BTS
    /// and USC plateau, and write calibrated specimen files.
    Calibrate(CalibrateArgs),
    /// The uniform-strain (affine) estimate of a USC: the specimen's bond law on an isotropic
    /// fabric with its packing's bond density, no particle relaxing.
    Affine(AffineArgs),
    /// Continue a run from its checkpoint (`demlab run --checkpoint`), as it would have gone
    /// on: the same rows, bit for bit.
    Resume(Box<ResumeArgs>),
    /// Run a UCS or triaxial file at several confinements: each run's CSV, summary and section,
    /// and one picture of the brittle–ductile transition.
    Sweep(SweepArgs),
}

#[derive(clap::Args)]
pub struct SweepArgs {
    /// A UCS or triaxial specimen file.
    pub specimen: PathBuf,
    /// The confinements in psi, comma-separated (the LCS follow the file's table).
    #[arg(long, value_delimiter = ',', conflicts_with = "confinement_mpa")]
    pub confinement_psi: Vec<f64>,
    /// The confinements in MPa, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub confinement_mpa: Vec<f64>,
    /// Sphere count of every run (default: the file's).
    #[arg(long)]
    pub spheres: Option<usize>,
    /// Packing seed (default: the file's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Under mpirun, the ranks that step each run together (a divisor of the ranks; 1: each
    /// run one rank's, the ranks making several runs at once).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=65536))]
    pub ranks_per_run: u64,
    /// Colour field of the sections: damage, broken-mode, displacement-x, -y, -z, ….
    #[arg(long, default_value = "damage", value_parser = demlab::output::render::ColorField::parse)]
    pub field: demlab::output::render::ColorField,
    /// Folder of the outputs: <name>-<confinement>.csv/.json/_section.png, sweep.csv, sweep.png.
    #[arg(long, default_value = "demlab-out/sweep")]
    pub out: PathBuf,
}

#[derive(clap::Args)]
pub struct RenderArgs {
    /// A frame saved by `demlab run --frame`.
    pub frame: PathBuf,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
    /// Colour field: damage, displacement-x/-y/-z, displacement, broken-mode, axial-stress.
    #[arg(long, default_value = "damage", value_parser = demlab::output::render::ColorField::parse)]
    pub field: demlab::output::render::ColorField,
    /// Camera: front, top or oblique (default: top for discs, front otherwise).
    #[arg(long, value_parser = demlab::output::render::View::parse)]
    pub view: Option<demlab::output::render::View>,
    /// Orbit camera instead: degrees about the axis from the front (with --pitch).
    #[arg(long)]
    pub yaw: Option<f64>,
    /// Orbit camera: degrees above the horizontal plane.
    #[arg(long, default_value_t = 20.0)]
    pub pitch: f64,
    /// Perspective with the eye this many specimen sizes away (default: orthographic).
    #[arg(long)]
    pub perspective: Option<f64>,
    /// Cut the specimen open through its axis (Fig. 18).
    #[arg(long)]
    pub section: bool,
    /// Hide the broken-bond markers.
    #[arg(long)]
    pub no_broken: bool,
    #[arg(long, default_value_t = 1024)]
    pub width: u32,
    #[arg(long, default_value_t = 1024)]
    pub height: u32,
    #[arg(long, default_value_t = 1.0)]
    pub zoom: f64,
}

#[derive(clap::Args)]
pub struct BenchArgs {
    #[arg(long, default_value_t = 70_000)]
    pub spheres: usize,
    #[arg(long, default_value_t = 1000)]
    pub steps: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Measure the memory bandwidth instead (a STREAM-like triad), on one thread and on all.
    #[arg(long)]
    pub bandwidth: bool,
}

#[derive(clap::Args)]
pub struct ValidateArgs {
    /// Every test at a reduced sphere count (minutes instead of an hour).
    #[arg(long)]
    pub quick: bool,
    /// Write the rows as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Folder of the specimen files.
    #[arg(long, default_value = "specimens")]
    pub specimens: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Under mpirun, the ranks that step each run together (a divisor of the ranks; 1: each
    /// run one rank's, the ranks making several runs at once).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=65536))]
    pub ranks_per_run: u64,
    /// α of Eq. 21 for every test instead of the files': a number, or "from-packing".
    #[arg(long, value_parser = demlab::session::parse_alpha)]
    pub alpha: Option<demlab::input::AlphaMode>,
    /// Run only the tests whose name contains this.
    #[arg(long)]
    pub only: Option<String>,
    /// Run each test on this many packings (the file's seed and the next ones) and report the
    /// mean and the range: the scatter of one packing against another.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub seeds: u64,
    /// Run every test at its file's sphere count times this factor (a convergence study: 2
    /// doubles each count; a row that moves is not converged at the file's count).
    #[arg(long, conflicts_with = "quick", value_parser = parse_spheres_scale)]
    pub spheres_scale: Option<f64>,
}

impl ValidateArgs {
    /// The sphere counts the options ask for.
    pub fn sphere_counts(&self) -> demlab::study::validate::SphereCounts {
        use demlab::study::validate::SphereCounts;
        match (self.quick, self.spheres_scale) {
            (_, Some(k)) => SphereCounts::Scaled(k),
            (true, None) => SphereCounts::Quick,
            (false, None) => SphereCounts::Files,
        }
    }
}

#[derive(clap::Args)]
pub struct CalibrateArgs {
    /// The material's UCS specimen file (modulus and compressive strength).
    #[arg(long)]
    pub ucs: Option<PathBuf>,
    /// The material's Brazilian specimen file (tensile strength).
    #[arg(long)]
    pub bts: Option<PathBuf>,
    /// The material's uniaxial strain (USC) specimen file (Fig. 13's plateau).
    #[arg(long)]
    pub usc: Option<PathBuf>,
    /// A target, RESPONSE=VALUE: young_modulus_gpa, ucs_mpa, bts_mpa or usc_plateau_mpa
    /// (default: the experiment values the files carry).
    #[arg(long = "target")]
    pub targets: Vec<String>,
    /// Parameters to fit, comma-separated: alpha, alpha_factor (a factor on Eq. 22's α, which
    /// carries to other sphere counts), young_modulus, tensile_strength, shear_strength,
    /// lcs_scale, compressive_scale (default: one per target: alpha for the
    /// modulus, compressive_scale for the UCS, tensile_strength for the BTS, lcs_scale for
    /// the USC plateau).
    #[arg(long, value_delimiter = ',')]
    pub fit: Vec<String>,
    /// Spheres per run: a number (at least 50), or `files` for each test at its file's count
    /// (the paper's: slow, but no size effect between calibration and use).
    #[arg(long, default_value = "4000", value_parser = parse_calibration_count)]
    pub spheres: CalibrationCount,
    /// Packings per evaluation (the files' seed and the next ones).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=50))]
    pub seeds: u64,
    /// Stop when every target is within this relative error.
    #[arg(long, default_value_t = 0.02)]
    pub tolerance: f64,
    #[arg(long, default_value_t = 12)]
    pub max_iterations: usize,
    /// Worker threads (default: all cores; each run takes one).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Under mpirun, the ranks that step each run together (a divisor of the ranks; 1: each
    /// run one rank's, the ranks making several runs at once).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=65536))]
    pub ranks_per_run: u64,
    /// Folder of the calibrated specimen files, the report and the cache of runs.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(clap::Args)]
pub struct ResumeArgs {
    /// A checkpoint written by `demlab run --checkpoint`. (Its own id: `--checkpoint`, the
    /// resumed run's own checkpoint, is another argument of the same name.)
    #[arg(id = "checkpoint_file", value_name = "CHECKPOINT")]
    pub checkpoint: PathBuf,
    /// Refuse the checkpoint unless it was made from this specimen file.
    #[arg(long)]
    pub specimen: Option<PathBuf>,
    #[command(flatten)]
    pub opts: CommonRun,
}

#[derive(clap::Args)]
pub struct RunArgs {
    /// Specimen file (TOML).
    pub specimen: PathBuf,
    #[command(flatten)]
    pub opts: CommonRun,
}

#[derive(clap::Args, Clone, Default)]
pub struct CommonRun {
    /// Sphere count (default: the file's).
    #[arg(long)]
    pub spheres: Option<usize>,
    /// Packing seed (default: the file's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Stop after this many steps.
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// Stop at this axial strain.
    #[arg(long)]
    pub max_strain: Option<f64>,
    /// Run at this confining pressure [MPa] instead of the file's (UCS and triaxial files; the
    /// LCS row follows it where the file has a `limit_compressive_stress_by_confinement` table).
    #[arg(long, conflicts_with = "confinement_psi")]
    pub confinement_mpa: Option<f64>,
    /// The same in psi (the cement files' unit).
    #[arg(long)]
    pub confinement_psi: Option<f64>,
    /// Time series CSV (default: demlab-out/<name>.csv).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// End figures as JSON (default: demlab-out/<name>.json).
    #[arg(long)]
    pub summary: Option<PathBuf>,
    /// Sample every K steps.
    #[arg(long, default_value_t = 50)]
    pub sample_every: u64,
    /// α of Eq. 21 instead of the file's: a number, "from-packing" (Eq. 22) or "calibrate-elastic".
    #[arg(long, value_parser = demlab::session::parse_alpha)]
    pub alpha: Option<demlab::input::AlphaMode>,
    /// Write renders and the stress–strain plot as PNG into this folder (the outside, the
    /// section and the curve at the end; without it a run writes the section and the curve
    /// beside its CSV, in demlab-out/).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Write no pictures (a run writes its curve and section unless told so).
    #[arg(long, conflicts_with = "png")]
    pub no_png: bool,
    /// Also render a frame every K steps (with --png).
    #[arg(long, requires = "png", value_parser = clap::value_parser!(u64).range(1..))]
    pub png_every: Option<u64>,
    /// With --png: sections at these axial strains [%], rising and comma-separated, side by
    /// side in <name>_sequence.png (Fig. 18: 1.28,1.55,1.80,2.0).
    #[arg(long, value_delimiter = ',', requires = "png", value_parser = parse_strain_pct)]
    pub sequence_strains: Vec<f64>,
    /// Colour field of the renders and the recording: damage, displacement-x, -y, -z,
    /// displacement, broken-mode, axial-stress.
    #[arg(long, default_value = "damage", value_parser = demlab::output::render::ColorField::parse)]
    pub png_field: demlab::output::render::ColorField,
    /// Record the run to a Rerun .rrd file.
    #[cfg(feature = "record")]
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Log the particles to the recording every K steps (the curves at every sample).
    #[cfg(feature = "record")]
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..))]
    pub record_every: u64,
    /// Save the end state as a frame (JSON) that `demlab render` draws again.
    #[arg(long)]
    pub frame: Option<PathBuf>,
    /// Write the bond orientation study (the paper's Fig. 11) as CSV: the mean normal and
    /// shear interface stress of the bonds by inclination to the loading axis, in 10° bins,
    /// at half the peak and at the peak.
    #[arg(long)]
    pub orientation: Option<PathBuf>,
    /// Write where the bonds sit on Fig. 10 (counts by normal stress against LCS1–3, in
    /// tension, broken, yielded) and the lateral-to-axial stress ratio, as CSV over the run.
    #[arg(long)]
    pub census: Option<PathBuf>,
    /// Write the acoustic-emission catalogue as CSV at the end: one row an event (time,
    /// strain, stress, hypocentre, cracks, energy, magnitudes, moment tensor, source type).
    #[arg(long)]
    pub ae: Option<PathBuf>,
    /// Write the fragments the intact bonds hold together at the end as CSV, largest first,
    /// with their passing curve.
    #[arg(long)]
    pub fragments: Option<PathBuf>,
    /// Write ParaView files (spheres, bonds, cracks, walls as .vtp, indexed by .pvd
    /// collections) into this folder: at step 0, every --vtk-every steps and at the end.
    #[arg(long)]
    pub vtk: Option<PathBuf>,
    /// Steps between two ParaView frames.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..))]
    pub vtk_every: u64,
    /// Write the ParaView files' arrays as text instead of appended binary.
    #[arg(long)]
    pub vtk_ascii: bool,
    /// Save the whole state (particles, bonds with their history, contacts, rig, samples) to
    /// this file at the end of the run, and every --checkpoint-every steps.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Steps between two checkpoints.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub checkpoint_every: Option<u64>,
    /// Start from a checkpoint's state instead of a fresh packing: a new loading (this file's
    /// programme, limits and confinement) on the specimen as the checkpoint left it.
    #[arg(long)]
    pub from: Option<PathBuf>,
}

/// A specimen file and which of its packings.
#[derive(clap::Args)]
pub struct PackingChoice {
    /// Specimen file (TOML).
    pub specimen: PathBuf,
    /// Sphere count (default: the file's).
    #[arg(long)]
    pub spheres: Option<usize>,
    /// Packing seed (default: the file's).
    #[arg(long)]
    pub seed: Option<u64>,
}

#[derive(clap::Args)]
pub struct AffineArgs {
    /// A USC file; the bond density is its packing's.
    #[command(flatten)]
    pub packing: PackingChoice,
    /// Strain to load to (default: the file's `max_axial_strain`).
    #[arg(long)]
    pub max_strain: Option<f64>,
    /// Strain increments.
    #[arg(long, default_value_t = 2000)]
    pub steps: usize,
    /// Bond directions of the isotropic fabric.
    #[arg(long, default_value_t = 2000)]
    pub directions: usize,
    /// Curve CSV (default: demlab-out/<name>-affine.csv).
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct PackArgs {
    #[command(flatten)]
    pub packing: PackingChoice,
    /// Output CSV (x,y,z,r,skin in metres).
    #[arg(long, required_unless_present = "lammps_data")]
    pub out: Option<PathBuf>,
    /// Also (or instead) a LAMMPS data file (atom_style bpm/sphere, SI units) of the spheres and
    /// the bonds demlab makes within beta, for LAMMPS' BPM package, LIGGGHTS or OVITO.
    #[arg(long)]
    pub lammps_data: Option<PathBuf>,
}

impl CommonRun {
    /// The session's options: overrides of the file and the stop rules.
    pub fn run_options(&self) -> RunOptions {
        RunOptions {
            spheres: self.spheres,
            seed: self.seed,
            sample_every: Some(self.sample_every),
            alpha: self.alpha,
            orientation_bins: self
                .orientation
                .as_ref()
                .map(|_| demlab::lab::ORIENTATION_BINS),
            max_steps: self.max_steps,
            max_strain: self.max_strain,
            ..RunOptions::default()
        }
    }

    /// The confining pressure asked for [MPa], in either unit.
    pub fn confinement_mpa(&self) -> Option<f64> {
        self.confinement_mpa.or(self
            .confinement_psi
            .map(|psi| psi * demlab::input::PSI / 1e6))
    }

    /// What the run writes: the CSV and summary always (default `demlab-out/<name>.*`).
    pub fn output_options(&self, name: &str) -> OutputOptions {
        let out_dir = Path::new("demlab-out");
        OutputOptions {
            csv: Some(
                self.csv
                    .clone()
                    .unwrap_or_else(|| out_dir.join(format!("{name}.csv"))),
            ),
            summary: Some(
                self.summary
                    .clone()
                    .unwrap_or_else(|| out_dir.join(format!("{name}.json"))),
            ),
            #[cfg(feature = "record")]
            record: self.record.clone().map(|p| {
                (
                    p,
                    demlab::output::record::RecordOptions {
                        every: self.record_every,
                        field: self.png_field,
                    },
                )
            }),
            png: match (&self.png, self.no_png) {
                (Some(dir), _) => Some(PngOptions {
                    dir: dir.clone(),
                    every: self.png_every,
                    field: self.png_field,
                    sequence: {
                        let mut v: Vec<f64> =
                            self.sequence_strains.iter().map(|p| p / 100.0).collect();
                        v.sort_by(f64::total_cmp);
                        v
                    },
                    outside: true,
                }),
                (None, true) => None,
                // The first run shows something: its curve and section beside the CSV.
                (None, false) => Some(PngOptions::end_pictures(
                    self.csv
                        .as_ref()
                        .and_then(|c| c.parent())
                        .filter(|d| !d.as_os_str().is_empty())
                        .map_or_else(|| out_dir.to_path_buf(), Path::to_path_buf),
                    self.png_field,
                )),
            },
            frame: self.frame.clone(),
            orientation: self.orientation.clone(),
            census: self.census.clone(),
            ae: self.ae.clone(),
            fragments: self.fragments.clone(),
            checkpoint: self
                .checkpoint
                .clone()
                .map(|path| demlab::output::CheckpointOptions {
                    path,
                    every: self.checkpoint_every,
                }),
            vtk: self.vtk.clone().map(|dir| demlab::output::vtk::VtkOptions {
                dir,
                every: self.vtk_every,
                encoding: if self.vtk_ascii {
                    demlab::output::vtk::VtkEncoding::Ascii
                } else {
                    demlab::output::vtk::VtkEncoding::Binary
                },
            }),
        }
    }
}

/// A strain in per cent of a sequence: a number above 0 and at most 100.
fn parse_strain_pct(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v <= 100.0 => Ok(v),
        _ => Err(format!(
            "{s}: a strain in per cent, above 0 and at most 100"
        )),
    }
}

/// `demlab calibrate --spheres`: one count for every run, or each file's own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CalibrationCount {
    Spheres(usize),
    Files,
}

impl CalibrationCount {
    /// The count the library takes (`None`: each file's).
    pub fn spheres(self) -> Option<usize> {
        match self {
            CalibrationCount::Spheres(n) => Some(n),
            CalibrationCount::Files => None,
        }
    }
}

impl std::fmt::Display for CalibrationCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CalibrationCount::Spheres(n) => write!(f, "{n} spheres"),
            CalibrationCount::Files => write!(f, "the files' sphere counts"),
        }
    }
}

fn parse_spheres_scale(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(k) if k.is_finite() && k > 0.0 && k <= 20.0 => Ok(k),
        _ => Err(format!(
            "{text}: a factor above 0 and at most 20 (2 doubles each test's sphere count)"
        )),
    }
}

fn parse_calibration_count(text: &str) -> Result<CalibrationCount, String> {
    if text == "files" {
        return Ok(CalibrationCount::Files);
    }
    match text.parse::<usize>() {
        Ok(n) if n >= 50 => Ok(CalibrationCount::Spheres(n)),
        _ => Err(format!(
            "{text}: a sphere count of at least 50, or `files` for each file's own count"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spheres_scale_is_a_positive_factor_up_to_20() {
        assert_eq!(parse_spheres_scale("2"), Ok(2.0));
        assert_eq!(parse_spheres_scale("0.5"), Ok(0.5));
        for bad in ["0", "-1", "21", "inf", "NaN", "two"] {
            assert!(parse_spheres_scale(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_calibration_count_is_a_number_from_50_or_files() {
        assert_eq!(
            parse_calibration_count("4000"),
            Ok(CalibrationCount::Spheres(4000))
        );
        assert_eq!(
            parse_calibration_count("files"),
            Ok(CalibrationCount::Files)
        );
        assert_eq!(CalibrationCount::Files.spheres(), None);
        for bad in ["49", "-3", "file", "4k", ""] {
            let e = parse_calibration_count(bad).unwrap_err();
            assert!(e.contains("at least 50") && e.contains("files"), "{e}");
        }
    }
}
