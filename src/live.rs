//! A session on its own thread, for the desktop lab and the recorder.
//!
//! The solver thread runs the [`Session`] and publishes a [`Snapshot`] into a one-slot mailbox
//! where the newest snapshot wins: the solver never waits for a viewer, and a viewer never
//! waits for a step (it reads whatever snapshot is there). Commands go the other way through a
//! channel. A panic in the solver thread becomes [`RunState::Failed`] with its message.

use crate::lab::Sample;
use crate::law::BondStatus;
use crate::session::{Progress, RunOptions, Session};
use crate::specimen::Specimen;
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// What a viewer asks of the solver thread.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    Pause,
    Resume,
    /// Run this many steps, then pause.
    Step(u64),
    /// End the run (the thread exits).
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

/// A broken bond for display: the contact point and how it failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrokenBond {
    pub point: [f32; 3],
    pub tension: bool,
}

/// What a viewer draws: the state after some step, in f32 (display precision).
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    pub step: u64,
    pub time_s: f64,
    pub positions: Vec<[f32; 3]>,
    pub radii: Vec<f32>,
    /// Displacement from the start [m].
    pub displacement: Vec<[f32; 3]>,
    /// Mean bond damage per sphere, 0 to 1.
    pub damage: Vec<f32>,
    pub broken: Vec<BrokenBond>,
    /// Every sample so far (the stress–strain curve).
    pub samples: Vec<Sample>,
    /// Platen positions along the loading axis [m] and the axis.
    pub platens: Vec<([f32; 3], [f32; 3])>,
}

impl Snapshot {
    /// Take a snapshot of a session.
    pub fn of(session: &Session) -> Snapshot {
        let w = session.world();
        let p = &w.particles;
        let f = |v: glam::DVec3| [v.x as f32, v.y as f32, v.z as f32];
        let broken = w
            .bonds
            .state
            .iter()
            .enumerate()
            .filter(|(_, s)| s.status.is_broken())
            .map(|(b, s)| {
                let [i, j] = w.bonds.pairs[b];
                let (i, j) = (i as usize, j as usize);
                let (ri, rj) = (p.radius[i], p.radius[j]);
                BrokenBond {
                    point: f(p.pos[i] + (p.pos[j] - p.pos[i]) * (ri / (ri + rj))),
                    tension: s.status == BondStatus::BrokenTension,
                }
            })
            .collect();
        Snapshot {
            step: w.step_count,
            time_s: w.time,
            positions: p.pos.iter().map(|x| f(*x)).collect(),
            radii: p.radius.iter().map(|r| *r as f32).collect(),
            displacement: (0..p.len()).map(|i| f(p.displacement(i))).collect(),
            damage: w.particle_damage().into_iter().map(|d| d as f32).collect(),
            broken,
            samples: session.samples().to_vec(),
            platens: w
                .planes
                .iter()
                .map(|pl| (f(pl.point), f(pl.normal)))
                .collect(),
        }
    }
}

struct Shared {
    snapshot: Mutex<Option<Arc<Snapshot>>>,
    state: Mutex<RunState>,
}

/// A run on its own thread.
pub struct LiveRun {
    commands: Sender<Command>,
    shared: Arc<Shared>,
    handle: Option<JoinHandle<()>>,
}

/// How often the solver thread publishes a snapshot while running.
const PUBLISH_EVERY: Duration = Duration::from_millis(50);

impl LiveRun {
    /// Start preparing `spec` on a new thread; it starts paused if `paused`.
    pub fn spawn(spec: Specimen, options: RunOptions, paused: bool) -> LiveRun {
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
                    solver_loop(spec, options, paused, rx, &s)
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
            commands: tx,
            shared,
            handle: Some(handle),
        }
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
    spec: Specimen,
    options: RunOptions,
    paused: bool,
    rx: Receiver<Command>,
    shared: &Shared,
) {
    let set_state = |s: RunState| *shared.state.lock().unwrap_or_else(|e| e.into_inner()) = s;
    let publish = |session: &Session| {
        let snap = Arc::new(Snapshot::of(session));
        *shared.snapshot.lock().unwrap_or_else(|e| e.into_inner()) = Some(snap);
    };
    let mut session = match Session::new(spec, &options) {
        Ok(s) => s,
        Err(e) => return set_state(RunState::Failed(e.to_string())),
    };
    publish(&session);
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
                Err(TryRecvError::Disconnected) => return,
            }
        } else {
            match rx.recv() {
                Ok(c) => Some(c),
                Err(_) => return,
            }
        };
        match command {
            Some(Command::Stop) => return,
            Some(Command::Pause) => {
                running = false;
                budget = None;
                set_state(RunState::Paused);
                publish(&session);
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
            None => {}
        }
        if !running {
            continue;
        }
        if session.finished() {
            set_state(RunState::Finished);
            publish(&session);
            running = false;
            continue;
        }
        set_state(RunState::Running);
        let t0 = Instant::now();
        // Run in small chunks until it is time to publish or the step budget is used.
        while t0.elapsed() < PUBLISH_EVERY {
            let chunk = budget.map_or(50, |b| b.min(50));
            if chunk == 0 {
                break;
            }
            match session.advance(chunk) {
                Ok(p) => {
                    if let Some(b) = budget.as_mut() {
                        *b -= chunk;
                    }
                    if p == Progress::Finished {
                        break;
                    }
                }
                Err(e) => {
                    publish(&session);
                    return set_state(RunState::Failed(e.to_string()));
                }
            }
        }
        publish(&session);
        if budget == Some(0) {
            running = false;
            budget = None;
            set_state(RunState::Paused);
        }
        if session.finished() {
            set_state(RunState::Finished);
            running = false;
        }
    }
}
