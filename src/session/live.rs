//! A session on its own thread, for the desktop lab and the recorder.
//!
//! The solver thread runs the [`Session`] and publishes a [`Snapshot`] into a one-slot mailbox
//! where the newest snapshot wins: the solver never waits for a viewer, and a viewer never
//! waits for a step (it reads whatever snapshot is there). Commands go the other way through a
//! channel. A panic in the solver thread becomes [`RunState::Failed`] with its message.

use super::{Preparation, Progress, RunOptions, Session};
use crate::input::Specimen;
use crate::lab::{ORIENTATION_BINS, OrientationBin, Rig, Sample, orientation_study};
#[cfg(feature = "record")]
use crate::output::OutputOptions;
#[cfg(feature = "record")]
use crate::output::record::RecordOptions;
use crate::output::{Frame, Outputs};
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// What a viewer asks of the solver thread.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Pause,
    Resume,
    /// Run this many steps, then pause.
    Step(u64),
    /// Record the run from now on to an .rrd file (the same content as `demlab run --record`).
    #[cfg(feature = "record")]
    Record(PathBuf, RecordOptions),
    /// Finish the recording (flush and close the file).
    StopRecording,
    /// Save a checkpoint of the run now (`demlab resume` or [`LiveRun::resume`] continue it).
    SaveCheckpoint(PathBuf),
    /// End the run (the thread exits; a recording is finished first).
    Stop,
}

/// Where the run is.
#[derive(Clone, Debug, PartialEq)]
pub enum RunState {
    /// Packing and creating bonds.
    Preparing,
    Running,
    Paused,
    Finished,
    /// Bad input, an instability or a panic, with its message.
    Failed(String),
}

/// What a viewer draws: the state after some step and the curve so far.
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    pub frame: Frame,
    /// Every sample so far (the stress–strain curve).
    pub samples: Vec<Sample>,
    /// The recording in progress: its file and the frames logged.
    pub recording: Option<(PathBuf, u64)>,
    /// The last thing worth telling the user (a recording finished or failed).
    pub notice: Option<String>,
    /// Sphere count, bonds, N_c, α and Δt of the prepared specimen.
    pub setup: String,
    /// Interface stresses of the bonds by inclination to the loading axis now (Fig. 11).
    pub orientation: Vec<OrientationBin>,
    /// The acoustic-emission catalogue so far.
    pub ae_events: Vec<crate::lab::ae::AeEvent>,
}

impl Snapshot {
    /// Take a snapshot of a session.
    pub fn of(session: &Session) -> Snapshot {
        Snapshot {
            frame: Frame::of(session),
            samples: session.samples().to_vec(),
            orientation: orientation_study(session.world(), session.rig().axis(), ORIENTATION_BINS),
            recording: None,
            notice: None,
            setup: session.setup_line(),
            ae_events: session.ae_events(),
        }
    }

    pub fn step(&self) -> u64 {
        self.frame.step
    }
}

struct Shared {
    snapshot: Mutex<Option<Arc<Snapshot>>>,
    state: Mutex<RunState>,
}

/// A run on its own thread.
pub struct LiveRun {
    preparation: Arc<Preparation>,
    commands: Sender<Command>,
    shared: Arc<Shared>,
    handle: Option<JoinHandle<()>>,
}

/// How often the solver thread publishes a snapshot while running.
const PUBLISH_EVERY: Duration = Duration::from_millis(50);

/// What the solver thread starts from.
enum Start {
    Fresh(Box<Specimen>),
    Checkpoint(PathBuf),
}

impl LiveRun {
    /// Start preparing `spec` on a new thread; it starts paused if `paused`.
    pub fn spawn(spec: Specimen, options: RunOptions, paused: bool) -> LiveRun {
        LiveRun::start(Start::Fresh(Box::new(spec)), options, paused)
    }

    /// Continue the run a checkpoint saved, on a new thread (paused if `paused`).
    pub fn resume(checkpoint: PathBuf, options: RunOptions, paused: bool) -> LiveRun {
        LiveRun::start(Start::Checkpoint(checkpoint), options, paused)
    }

    fn start(start: Start, mut options: RunOptions, paused: bool) -> LiveRun {
        let preparation = options.preparation.get_or_insert_default().clone();
        let (tx, rx) = channel();
        let shared = Arc::new(Shared {
            snapshot: Mutex::new(None),
            state: Mutex::new(RunState::Preparing),
        });
        let thread_shared = shared.clone();
        let handle = std::thread::Builder::new()
            .name("demlab-solver".into())
            .spawn(move || {
                let s = thread_shared.clone();
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || {
                    solver_loop(start, options, paused, rx, &s)
                }));
                if let Err(panic) = result {
                    let msg = panic
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_else(|| "the solver thread panicked".into());
                    *thread_shared
                        .state
                        .lock()
                        .unwrap_or_else(|e| e.into_inner()) =
                        RunState::Failed(format!("solver panicked: {msg}"));
                }
            })
            .expect("spawn the solver thread");
        LiveRun {
            preparation,
            commands: tx,
            shared,
            handle: Some(handle),
        }
    }

    /// While preparing: the stage (packing, creating bonds…) and the fraction done.
    pub fn preparation(&self) -> (String, f64) {
        self.preparation.get()
    }

    /// Send a command; ignored once the thread has ended.
    pub fn send(&self, c: Command) {
        let _ = self.commands.send(c);
    }

    /// The newest snapshot, if any.
    pub fn latest(&self) -> Option<Arc<Snapshot>> {
        self.shared
            .snapshot
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    pub fn state(&self) -> RunState {
        self.shared
            .state
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }
}

impl Drop for LiveRun {
    fn drop(&mut self) {
        let _ = self.commands.send(Command::Stop);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

fn solver_loop(
    start: Start,
    options: RunOptions,
    paused: bool,
    rx: Receiver<Command>,
    shared: &Shared,
) {
    let set_state = |s: RunState| *shared.state.lock().unwrap_or_else(|e| e.into_inner()) = s;
    let prepared = match start {
        Start::Fresh(spec) => Session::new(*spec, &options).map_err(|e| e.to_string()),
        Start::Checkpoint(path) => super::checkpoint::read(&path)
            .map_err(|e| e.to_string())
            .and_then(|ck| Session::resume(ck, &options).map_err(|e| e.to_string())),
    };
    let session = match prepared {
        Ok(s) => s,
        Err(e) => return set_state(RunState::Failed(e)),
    };
    let mut t = Thread {
        session,
        recorder: None,
        notice: None,
        shared,
    };
    t.publish();
    let mut running = !paused;
    let mut budget: Option<u64> = None;
    set_state(if running {
        RunState::Running
    } else {
        RunState::Paused
    });
    loop {
        // Paused: block until told otherwise. Running: look at the mailbox without waiting.
        let command = if running {
            match rx.try_recv() {
                Ok(c) => Some(c),
                Err(TryRecvError::Empty) => None,
                Err(TryRecvError::Disconnected) => return t.end(),
            }
        } else {
            match rx.recv() {
                Ok(c) => Some(c),
                Err(_) => return t.end(),
            }
        };
        match command {
            Some(Command::Stop) => return t.end(),
            Some(Command::Pause) => {
                running = false;
                budget = None;
                set_state(RunState::Paused);
                t.publish();
                continue;
            }
            Some(Command::Resume) => {
                running = true;
                budget = None;
            }
            Some(Command::Step(n)) => {
                running = true;
                budget = Some(n);
            }
            Some(c) => {
                // A request about the outputs: answered, then back to the mailbox.
                t.serve(c);
                t.publish();
                continue;
            }
            None => {}
        }
        if !running {
            continue;
        }
        if t.session.finished() {
            t.finish_recording();
            set_state(RunState::Finished);
            t.publish();
            running = false;
            continue;
        }
        set_state(RunState::Running);
        if let Err(e) = t.run_for(PUBLISH_EVERY, &mut budget) {
            t.finish_recording();
            t.publish();
            return set_state(RunState::Failed(e));
        }
        if t.session.finished() {
            t.finish_recording();
        }
        t.publish();
        if budget == Some(0) {
            running = false;
            budget = None;
            set_state(RunState::Paused);
        }
        if t.session.finished() {
            set_state(RunState::Finished);
            running = false;
        }
    }
}

/// The solver thread's session and what it says to the viewer.
struct Thread<'a> {
    session: Session,
    /// The recording in progress: the run's outputs with only a recording in them.
    recorder: Option<Outputs>,
    /// The last thing worth telling the user.
    notice: Option<String>,
    shared: &'a Shared,
}

impl Thread<'_> {
    /// A snapshot into the mailbox (the newest wins).
    fn publish(&self) {
        let mut snap = Snapshot::of(&self.session);
        snap.recording = self.recorder.as_ref().and_then(|r| r.recording());
        snap.notice = self.notice.clone();
        *self
            .shared
            .snapshot
            .lock()
            .unwrap_or_else(|e| e.into_inner()) = Some(Arc::new(snap));
    }

    /// Finish a recording in progress, saying how it went (in the notice).
    fn finish_recording(&mut self) {
        if let Some(n) = self.finished_recording() {
            self.notice = Some(n);
        }
    }

    /// Finish a recording in progress; how it went.
    fn finished_recording(&mut self) -> Option<String> {
        self.recorder
            .take()
            .map(|mut r| match r.finish(&self.session) {
                Ok(lines) => lines.join("; "),
                Err(e) => e.to_string(),
            })
    }

    /// The thread ends: a recording in progress is finished.
    fn end(mut self) {
        self.finished_recording();
    }

    /// A request about the outputs: a recording started or stopped, a checkpoint saved.
    fn serve(&mut self, command: Command) {
        match command {
            #[cfg(feature = "record")]
            Command::Record(path, opts) => {
                let previous = self
                    .finished_recording()
                    .map(|n| format!("{n}; "))
                    .unwrap_or_default();
                let options = OutputOptions {
                    record: Some((path.clone(), opts)),
                    ..OutputOptions::default()
                };
                self.notice = Some(match Outputs::create(options, &self.session) {
                    Ok(mut r) => match r.update(&self.session) {
                        Ok(()) => {
                            self.recorder = Some(r);
                            format!("{previous}recording to {}", path.display())
                        }
                        Err(e) => format!("{previous}{e}"),
                    },
                    Err(e) => format!("{previous}{e}"),
                });
            }
            Command::SaveCheckpoint(path) => {
                self.notice = Some(match super::checkpoint::write(&path, &self.session) {
                    Ok(bytes) => format!(
                        "saved the checkpoint {} at step {} ({:.1} MB)",
                        path.display(),
                        self.session.world().step_count(),
                        bytes as f64 / 1e6
                    ),
                    Err(e) => e.to_string(),
                });
            }
            Command::StopRecording => self.finish_recording(),
            // The run's own commands are the loop's.
            Command::Stop | Command::Pause | Command::Resume | Command::Step(_) => {}
        }
    }

    /// Step in chunks of 50 (or what is left of `budget`) for `time`, the recording updated
    /// after each; an instability's message if the run went unstable.
    fn run_for(&mut self, time: Duration, budget: &mut Option<u64>) -> Result<(), String> {
        let t0 = Instant::now();
        while t0.elapsed() < time {
            let chunk = budget.map_or(50, |b| b.min(50));
            if chunk == 0 {
                break;
            }
            let result = self.session.advance(chunk);
            if let Some(r) = self.recorder.as_mut()
                && let Err(e) = r.update(&self.session)
            {
                self.notice = Some(e.to_string());
                self.recorder = None;
            }
            match result {
                Ok(p) => {
                    if let Some(b) = budget.as_mut() {
                        *b -= chunk;
                    }
                    if p == Progress::Finished {
                        break;
                    }
                }
                Err(e) => return Err(e.to_string()),
            }
        }
        Ok(())
    }
}
