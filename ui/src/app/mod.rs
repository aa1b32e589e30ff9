//! The desktop lab's window: controls on the left, the 3D view in the middle, the live
//! stress–strain plot on the right, a status bar below. It drives [`LiveRun`], the same
//! session API the command line uses, and never waits for the solver.

use crate::view3d::{View3d, ViewSettings};
use demlab::input::{PressureUnit, Quantity};
use demlab::input::{Specimen, TestKind};
use demlab::lab::Sample;
use demlab::lab::axial_ratio;
use demlab::output::curves::{CurveGroup, plotted};
use demlab::output::plot::curve_plot;
use demlab::output::record::RecordOptions;
use demlab::output::render::{ColorField, render};
use demlab::session::RunOptions;
use demlab::session::live::{Command, LiveRun, RunState, Snapshot};
use eframe::egui;
use egui_plot::{Bar, BarChart, HLine, Legend, Line, Plot, PlotPoints, Points, log_grid_spacer};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

mod plots;
mod screenshot;
mod sweep;

use plots::{strain_grid, strain_label};

/// How the window starts (the command line of `demlab-ui`).
#[derive(Clone, Debug, Default)]
pub struct LaunchOptions {
    /// The specimen file to open (default: `specimens/cement-ucs.toml`, or the built-in one).
    pub specimen: Option<PathBuf>,
    /// The folder whose `.toml` files the specimen list shows.
    pub specimens_dir: PathBuf,
    /// Sphere count (default: the smaller of the file's and 4000, so a first run is quick).
    pub spheres: Option<usize>,
    /// Start at once and pause after this many steps.
    pub run_steps: Option<u64>,
    /// Run the confinement sweep at once.
    pub sweep: bool,
    /// Save a screenshot of the window here once the run (or the sweep) got to `run_steps`
    /// (or its end), then close.
    pub screenshot: Option<PathBuf>,
}

/// The sphere count the window starts with when the command line gives none.
pub const DEFAULT_SPHERES: usize = 4000;

/// One test of the confinement sweep.
struct SweepRun {
    label: String,
    confinement_mpa: f64,
    run: LiveRun,
    snapshot: Option<Arc<Snapshot>>,
    /// Of the snapshot, worked out once when it arrives: the peak deviatoric stress [MPa] and
    /// the share of the broken bonds in the densest third of the height.
    peak_mpa: Option<f64>,
    localisation: Option<f64>,
    /// The acoustic emission's b-value and its largest event's share of the energy.
    b_value: Option<f64>,
    largest_event_share: Option<f64>,
    thumb: View3d,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Tab {
    /// One test, in 3D.
    Test,
    /// The brittle–ductile confinement sweep.
    Sweep,
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Shot {
    Idle,
    /// Waiting this many more frames (so the texture is on screen) before asking.
    Settling(u32),
    Requested,
    Done,
}

/// The desktop lab.
pub struct LabApp {
    specimens: Vec<PathBuf>,
    /// The specimen as read from its file (the loading controls override it per run).
    base: Specimen,
    path_text: String,
    pub spheres: usize,
    /// Confining pressure in the file's unit.
    pub confinement: f64,
    pub confinement_unit: PressureUnit,
    pub strain_rate_per_s: f64,
    /// The specimen and sphere count the current run was started with.
    run_spec: Specimen,
    run_spheres: usize,
    run: Option<LiveRun>,
    snapshot: Option<Arc<Snapshot>>,
    pub view: ViewSettings,
    view3d: View3d,
    pub tab: Tab,
    sweep: Vec<SweepRun>,
    pub sweep_text: String,
    pub sweep_spheres: usize,
    pub record_path: String,
    /// The last message for the user (errors of input, files written).
    pub message: String,
    launch: LaunchOptions,
    step_sent: bool,
    shot: Shot,
    last_frame: Option<Instant>,
    /// Frames per second of the window, smoothed.
    pub fps: f64,
    /// Frames drawn and seconds spent while a run was stepping (the `--screenshot` report).
    running_frames: (u64, f64),
}

/// Drop a run on a helper thread: joining a solver that is still packing takes a while, and
/// the window must not freeze meanwhile.
fn retire(run: LiveRun) {
    std::thread::spawn(move || drop(run));
}

fn list_specimens(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn default_sweep(base: &Specimen) -> String {
    if base.pressure_unit() == PressureUnit::Psi {
        "0, 500, 1000, 2000, 4000".into()
    } else {
        "0, 4.5, 9, 30, 60".into()
    }
}

impl LabApp {
    /// A window with the launch options' specimen ready (packing starts at once, paused).
    pub fn new(launch: LaunchOptions) -> LabApp {
        let specimens = list_specimens(&launch.specimens_dir);
        let path = launch
            .specimen
            .clone()
            .or_else(|| {
                let p = launch.specimens_dir.join("cement-ucs.toml");
                p.exists().then_some(p)
            })
            .or_else(|| specimens.first().cloned());
        let (base, message) = match &path {
            Some(p) => match Specimen::load(p) {
                Ok(s) => (s, String::new()),
                Err(e) => (demlab::input::default_specimen(), e.to_string()),
            },
            None => (demlab::input::default_specimen(), String::new()),
        };
        let spheres = launch
            .spheres
            .unwrap_or(base.file().packing.spheres.min(DEFAULT_SPHERES));
        let (confinement, confinement_unit) = base.confinement_in_file_unit();
        let mut app = LabApp {
            specimens,
            path_text: path.map(|p| p.display().to_string()).unwrap_or_default(),
            spheres,
            confinement,
            confinement_unit,
            strain_rate_per_s: base.file().loading.axial_strain_rate_per_s,
            run_spec: base.clone(),
            run_spheres: spheres,
            view: ViewSettings::facing(base.test().profile().face_on),
            sweep_text: default_sweep(&base),
            sweep_spheres: 1000,
            record_path: format!("demlab-out/{}.rrd", base.name()),
            base,
            run: None,
            snapshot: None,
            view3d: View3d::default(),
            tab: if launch.sweep { Tab::Sweep } else { Tab::Test },
            sweep: Vec::new(),
            message,
            shot: if launch.screenshot.is_some() {
                Shot::Settling(u32::MAX)
            } else {
                Shot::Idle
            },
            launch,
            step_sent: false,
            last_frame: None,
            fps: 0.0,
            running_frames: (0, 0.0),
        };
        if app.launch.sweep {
            app.start_sweep();
        } else {
            app.reset();
        }
        app
    }

    /// A confining pressure in the file's unit (the controls' unit), in MPa.
    fn to_mpa(&self, value: f64) -> f64 {
        match self.confinement_unit {
            PressureUnit::Psi => value * demlab::input::PSI * 1e-6,
            PressureUnit::Mpa => value,
        }
    }

    /// The specimen with the loading controls applied, or why not.
    fn configured(&self) -> Result<Specimen, String> {
        let mpa = self.to_mpa(self.confinement);
        // Only what the user changed is overridden, so an untouched specimen runs as its file.
        let conf = ((mpa - self.base.confinement() * 1e-6).abs() > 1e-12).then_some(mpa);
        let rate = (self.strain_rate_per_s != self.base.file().loading.axial_strain_rate_per_s)
            .then_some(self.strain_rate_per_s);
        self.base
            .with_loading(conf, rate)
            .map_err(|e| e.to_string())
    }

    /// Start a new run with the current settings, paused once the specimen is prepared.
    pub fn reset(&mut self) {
        match self.configured() {
            Ok(spec) => {
                if let Some(old) = self.run.take() {
                    retire(old);
                }
                self.snapshot = None;
                self.run_spheres = self.spheres;
                self.run_spec = spec.clone();
                self.step_sent = false;
                self.run = Some(LiveRun::spawn(
                    spec,
                    RunOptions {
                        spheres: Some(self.spheres),
                        sample_every: Some(50),
                        ..RunOptions::default()
                    },
                    true,
                ));
            }
            Err(e) => self.message = e,
        }
    }

    /// Open another specimen file, or a checkpoint (`.ck`) to continue its run.
    pub fn open(&mut self, path: &Path) {
        if path.extension().is_some_and(|x| x == "ck") {
            return self.open_checkpoint(path);
        }
        match Specimen::load(path) {
            Ok(s) => {
                let (c, unit) = s.confinement_in_file_unit();
                self.confinement = c;
                self.confinement_unit = unit;
                self.strain_rate_per_s = s.file().loading.axial_strain_rate_per_s;
                self.spheres = self
                    .launch
                    .spheres
                    .unwrap_or(s.file().packing.spheres.min(DEFAULT_SPHERES));
                self.view = ViewSettings::facing(s.test().profile().face_on);
                self.sweep_text = default_sweep(&s);
                self.record_path = format!("demlab-out/{}.rrd", s.name());
                self.path_text = path.display().to_string();
                self.base = s;
                self.message.clear();
                self.reset();
            }
            Err(e) => self.message = e.to_string(),
        }
    }

    /// Continue the run a checkpoint saved (paused): its specimen becomes the window's.
    pub fn open_checkpoint(&mut self, path: &Path) {
        let ck = match demlab::session::checkpoint::read(path) {
            Ok(ck) => ck,
            Err(e) => return self.message = e.to_string(),
        };
        let spec = match Specimen::parse(&ck.specimen_text, &ck.specimen_origin) {
            Ok(s) => s,
            Err(e) => return self.message = e.to_string(),
        };
        let (c, unit) = spec.confinement_in_file_unit();
        self.confinement = c;
        self.confinement_unit = unit;
        self.strain_rate_per_s = spec.file().loading.axial_strain_rate_per_s;
        self.view = ViewSettings::facing(spec.test().profile().face_on);
        self.record_path = format!("demlab-out/{}.rrd", spec.name());
        self.path_text = path.display().to_string();
        self.message = format!("continuing {} from step {}", spec.name(), ck.state.step());
        drop(ck);
        if let Some(old) = self.run.take() {
            retire(old);
        }
        self.snapshot = None;
        self.step_sent = false;
        self.base = spec.clone();
        self.run_spec = spec;
        self.run = Some(LiveRun::resume(
            path.to_path_buf(),
            RunOptions::default(),
            true,
        ));
    }

    /// Save a checkpoint of the running test into `demlab-out/`.
    pub fn save_checkpoint(&mut self) {
        if let (Some(r), Some(s)) = (&self.run, &self.snapshot) {
            let path = PathBuf::from(format!(
                "demlab-out/{}-{:08}.ck",
                self.run_spec.name(),
                s.step()
            ));
            r.send(Command::SaveCheckpoint(path));
        }
    }

    pub fn state(&self) -> Option<RunState> {
        self.run.as_ref().map(|r| r.state())
    }

    /// The newest snapshot of the current run.
    pub fn snapshot(&self) -> Option<&Arc<Snapshot>> {
        self.snapshot.as_ref()
    }

    pub fn start(&mut self) {
        if self.run.is_none() {
            self.reset();
        }
        if let Some(r) = &self.run {
            r.send(Command::Resume);
        }
    }

    pub fn pause(&mut self) {
        if let Some(r) = &self.run {
            r.send(Command::Pause);
        }
    }

    pub fn step(&mut self, steps: u64) {
        if let Some(r) = &self.run {
            r.send(Command::Step(steps));
        }
    }

    fn poll(&mut self) {
        if let Some(r) = &self.run
            && let Some(s) = r.latest()
            && !self
                .snapshot
                .as_ref()
                .is_some_and(|old| Arc::ptr_eq(old, &s))
        {
            self.snapshot = Some(s);
        }
        for s in &mut self.sweep {
            if let Some(x) = s.run.latest()
                && !s.snapshot.as_ref().is_some_and(|old| Arc::ptr_eq(old, &x))
            {
                s.peak_mpa = x
                    .samples
                    .iter()
                    .map(|v| v.axial_stress_mpa - s.confinement_mpa)
                    .max_by(f64::total_cmp);
                s.localisation = x.frame.damage_profile().map(|d| d.localisation);
                let mw: Vec<f64> = x.ae_events.iter().map(|e| e.moment_magnitude).collect();
                s.b_value = demlab::lab::ae::stats::b_value(&mw).map(|b| b.b);
                let energy: f64 = x.ae_events.iter().map(|e| e.energy_j).sum();
                s.largest_event_share = (energy > 0.0)
                    .then(|| x.ae_events.iter().map(|e| e.energy_j).fold(0.0, f64::max) / energy);
                s.snapshot = Some(x);
            }
        }
        // `--run-steps`: once prepared, run that many steps.
        if let (Some(k), false, Some(run)) = (self.launch.run_steps, self.step_sent, &self.run)
            && self.tab == Tab::Test
            && run.state() == RunState::Paused
        {
            run.send(Command::Step(k));
            self.step_sent = true;
        }
    }

    fn busy(&self) -> bool {
        let live = |s: RunState| matches!(s, RunState::Preparing | RunState::Running);
        self.run.as_ref().is_some_and(|r| live(r.state()))
            || self.sweep.iter().any(|s| live(s.run.state()))
    }

    fn controls(&mut self, ui: &mut egui::Ui) {
        self.specimen_controls(ui);
        ui.separator();
        self.run_controls(ui);
        ui.separator();
        self.view_controls(ui);
        ui.separator();
        self.output_controls(ui);
        ui.separator();
        self.sweep_controls(ui);
        if !self.message.is_empty() {
            ui.separator();
            ui.colored_label(egui::Color32::from_rgb(170, 30, 30), &self.message);
        }
    }

    /// The specimen: a file of the folder or any path, and what test it is.
    fn specimen_controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("Specimen");
        let current = self.path_text.clone();
        let mut chosen: Option<PathBuf> = None;
        egui::ComboBox::from_label("file")
            .selected_text(
                Path::new(&current)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| self.base.name().to_string()),
            )
            .show_ui(ui, |ui| {
                for p in &self.specimens {
                    let name = p.file_stem().unwrap_or_default().to_string_lossy();
                    if ui
                        .selectable_label(p.display().to_string() == current, name)
                        .clicked()
                    {
                        chosen = Some(p.clone());
                    }
                }
            });
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(&mut self.path_text).desired_width(150.0));
            if ui.button("Open").clicked() {
                chosen = Some(PathBuf::from(self.path_text.trim()));
            }
        });
        if let Some(p) = chosen {
            self.open(&p);
        }
        ui.label(format!(
            "{} test · {}",
            self.base.test().label(),
            self.base.file().description
        ));
    }

    /// The run's sphere count, confinement and rate, and Start, Pause, Step, Reset.
    fn run_controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("Run");
        egui::Grid::new("loading").num_columns(2).show(ui, |ui| {
            ui.label("spheres");
            ui.add(
                egui::DragValue::new(&mut self.spheres)
                    .range(100..=200_000)
                    .speed(50),
            );
            ui.end_row();
            ui.label(format!("confinement [{}]", self.confinement_unit.label()));
            let confinable = self.base.test().takes_confinement();
            ui.add_enabled(
                confinable,
                egui::DragValue::new(&mut self.confinement)
                    .range(0.0..=1e5)
                    .speed(10.0),
            );
            ui.end_row();
            ui.label("strain rate [1/s]");
            ui.add(
                egui::DragValue::new(&mut self.strain_rate_per_s)
                    .range(1e-4..=1e3)
                    .speed(0.05),
            );
            ui.end_row();
        });
        let changed = self.configured().ok().is_none_or(|s| {
            s.confinement() != self.run_spec.confinement()
                || s.file().loading.axial_strain_rate_per_s
                    != self.run_spec.file().loading.axial_strain_rate_per_s
        }) || self.spheres != self.run_spheres;
        if changed {
            ui.colored_label(
                egui::Color32::from_rgb(180, 90, 0),
                "settings changed: Reset applies them",
            );
        }
        ui.horizontal(|ui| {
            if ui.button("Start").clicked() {
                self.start();
            }
            if ui.button("Pause").clicked() {
                self.pause();
            }
            if ui.button("Step").on_hover_text("run 100 steps").clicked() {
                self.step(100);
            }
            if ui.button("Reset").clicked() {
                self.reset();
            }
        });
    }

    /// What the 3D view shows: the colour field, the broken bonds, the AE events, the platens, a section, the camera.
    fn view_controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("View");
        egui::ComboBox::from_label("colour")
            .selected_text(self.view.field.title())
            .show_ui(ui, |ui| {
                for f in ColorField::ALL {
                    ui.selectable_value(&mut self.view.field, f, f.title());
                }
            });
        ui.checkbox(&mut self.view.show_broken, "broken bonds");
        ui.checkbox(&mut self.view.show_events, "AE events")
            .on_hover_text(
                "the acoustic-emission hypocentres, sized by magnitude, dark early to bright late",
            );
        ui.checkbox(&mut self.view.show_platens, "platens");
        ui.checkbox(&mut self.view.section, "section plane");
        ui.add_enabled(
            self.view.section,
            egui::Slider::new(&mut self.view.section_offset, -1.0..=1.0).text("cut position"),
        );
        ui.checkbox(&mut self.view.perspective, "perspective");
        ui.horizontal(|ui| {
            if ui.button("Front").clicked() {
                self.view.yaw_deg = 0.0;
                self.view.pitch_deg = 0.0;
            }
            if ui.button("Top").clicked() {
                self.view.yaw_deg = 0.0;
                self.view.pitch_deg = 89.0;
            }
            if ui.button("Fit").clicked() {
                self.view.zoom = 1.0;
                self.view.pan = [0.0, 0.0];
            }
        });
        ui.small("drag: orbit · right-drag: pan · wheel: zoom");
    }

    /// Recording, exports and checkpoints.
    fn output_controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("Record & export");
        ui.add(egui::TextEdit::singleline(&mut self.record_path).desired_width(200.0));
        let recording = self.snapshot.as_ref().and_then(|s| s.recording.clone());
        ui.horizontal(|ui| match &recording {
            None => {
                if ui.button("Record .rrd").clicked()
                    && let Some(r) = &self.run
                {
                    let path = PathBuf::from(self.record_path.trim());
                    if let Some(dir) = path.parent() {
                        let _ = std::fs::create_dir_all(dir);
                    }
                    r.send(Command::Record(
                        path,
                        RecordOptions {
                            every: 500,
                            field: self.view.field,
                        },
                    ));
                }
            }
            Some((p, n)) => {
                ui.label(format!("● {n} frames to {}", p.display()));
                if ui.button("Stop recording").clicked()
                    && let Some(r) = &self.run
                {
                    r.send(Command::StopRecording);
                }
            }
        });
        ui.horizontal(|ui| {
            if ui.button("Save view PNG").clicked() {
                self.export_view();
            }
            if ui.button("Save plot PNG").clicked() {
                self.export_plot();
            }
        });
        if ui
            .button("Save checkpoint")
            .on_hover_text("the whole state, into demlab-out/; Open a .ck file to continue it")
            .clicked()
        {
            self.save_checkpoint();
        }
    }

    /// The brittle–ductile sweep: its confinements and sphere count, or why the test has none.
    fn sweep_controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("Brittle–ductile sweep");
        if self.base.test().takes_confinement() {
            ui.horizontal(|ui| {
                ui.label(format!("confinements [{}]", self.confinement_unit.label()));
            });
            ui.add(egui::TextEdit::singleline(&mut self.sweep_text).desired_width(200.0));
            ui.horizontal(|ui| {
                ui.label("spheres");
                ui.add(
                    egui::DragValue::new(&mut self.sweep_spheres)
                        .range(100..=50_000)
                        .speed(50),
                );
                if ui.button("Run sweep").clicked() {
                    self.start_sweep();
                }
            });
        } else {
            // A test without a cell has nothing to sweep: say so instead of offering it.
            ui.label(format!(
                "a {} test takes no confinement: open a UCS or triaxial specimen to sweep it",
                self.base.test().label()
            ));
        }
    }
}

impl eframe::App for LabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let now = Instant::now();
        if let Some(t) = self.last_frame {
            let dt = now.duration_since(t).as_secs_f64().max(1e-4);
            let stepping = |s: RunState| s == RunState::Running;
            if self.run.as_ref().is_some_and(|r| stepping(r.state()))
                || self.sweep.iter().any(|s| stepping(s.run.state()))
            {
                self.running_frames.0 += 1;
                self.running_frames.1 += dt;
            }
            self.fps = if self.fps == 0.0 {
                1.0 / dt
            } else {
                0.9 * self.fps + 0.1 / dt
            };
        }
        self.last_frame = Some(now);
        self.poll();
        let ctx = ui.ctx().clone();
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(250.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
            });
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        if self.tab == Tab::Test {
            egui::Panel::right("plot")
                .resizable(true)
                .default_size(380.0)
                .show(ui, |ui| self.curve_plot(ui));
        }
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.selectable_value(&mut self.tab, Tab::Test, "Test");
                ui.selectable_value(&mut self.tab, Tab::Sweep, "Confinement sweep");
            });
            match self.tab {
                Tab::Test => match self.snapshot.clone() {
                    Some(s) => {
                        let mut v = self.view.clone();
                        self.view3d.show(ui, &s, &mut v);
                        self.view = v;
                    }
                    None => {
                        let (stage, done) = self
                            .run
                            .as_ref()
                            .map_or((String::new(), 0.0), |r| r.preparation());
                        ui.add_space(ui.available_height() * 0.4);
                        ui.vertical_centered(|ui| {
                            ui.label(format!("preparing {} spheres: {stage}", self.run_spheres));
                            ui.add(
                                egui::ProgressBar::new(done as f32)
                                    .desired_width(320.0)
                                    .show_percentage(),
                            );
                        });
                    }
                },
                Tab::Sweep => self.sweep_panel(ui),
            }
        });
        self.handle_screenshot(&ctx);
        if self.busy() || matches!(self.shot, Shot::Settling(_) | Shot::Requested) {
            ctx.request_repaint_after(std::time::Duration::from_millis(15));
        }
    }
}
