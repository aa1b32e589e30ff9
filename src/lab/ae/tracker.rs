//! The acoustic-emission tracker: every bond that fails is a crack; cracks close in space and
//! time form one event (Hazzard, Young & Maxwell 2000; YADE's clustered strain-energy model,
//! Caulk 2018), each event watched step by step while it lasts for its moment tensor — the
//! changes of the forces its source spheres exert on the medium around them, taken where its
//! scalar moment peaks (Hazzard & Young 2002) — and its energy, the largest change of the
//! strain energy of the bonds around it (YADE's). It reads the world between steps through
//! [`World::probe_step`]: on every rank of a distributed run the same events follow the same
//! breaks (their cracks and times), and rank 0, which the watched bonds' probes reach alone,
//! finds the bonds each event watches (over the topology) and measures them, telling the
//! other ranks the watched list ([`World::broadcast_watched`]). Each watched bond travels as
//! what its events read of it: force and contact point for a boundary's bond (the moment
//! tensor), strain energy for a region's (the energy).
//!
//! Windows: a crack joins an open event if it lies within the space window (λ mean diameters)
//! of the event's first crack — its source area, as PFC's events have one (Hazzard, Young &
//! Maxwell 2000) — and comes within the time window of its last one; an event closes when the
//! time window has passed without a new crack. (Joining to any of an event's cracks instead
//! chains a whole band of failures into one event that never closes: measured on the
//! 4,000-sphere cement UCS, 4,029 cracks made 249 events, one of them 80 % of the energy.) The time window is the time a
//! P wave takes to cross the space window (times a factor of the file's).

use super::neighbourhood::{Neighbourhood, bonds_of};
use super::source::{
    Decomposition, MomentTensor, SourceType, add_dipole, decompose, energy_magnitude,
    moment_magnitude,
};
use crate::model::BondStatus;
use crate::solver::{BondProbe, READS_ENERGY, READS_FORCE, Reads, WatchedBond, World};
use glam::DVec3;
use std::collections::{HashMap, HashSet};

/// The clustering windows of a run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Windows {
    /// A crack joins an event within this distance of its first crack; also the radius of
    /// the bonds whose strain energy the event's energy sums [m].
    pub space: f64,
    /// ... and within this many steps of its last crack; the event closes as many steps after
    /// its last crack.
    pub steps: u64,
}

impl Windows {
    /// λ = `diameters` mean sphere diameters `mean_diameter`, and the time a P wave of speed
    /// `p_wave_speed` takes to cross λ, times `crossings`, in steps of `dt` (at least one).
    pub fn of(
        diameters: f64,
        crossings: f64,
        mean_diameter: f64,
        p_wave_speed: f64,
        dt: f64,
    ) -> Windows {
        let space = diameters * mean_diameter;
        let steps = (crossings * space / p_wave_speed / dt).ceil();
        Windows {
            space,
            steps: if steps.is_finite() && steps >= 1.0 {
                steps as u64
            } else {
                1
            },
        }
    }
}

impl Windows {
    /// Whether a crack at `point` in `step` joins an open event whose first crack is at
    /// `first` and whose last came in `last_step`.
    pub fn joins(&self, first: DVec3, last_step: u64, point: DVec3, step: u64) -> bool {
        step - last_step <= self.steps && first.distance_squared(point) <= self.space * self.space
    }
}

/// The events a sequence of cracks (step, contact point; in time order) makes by the tracker's
/// rule: each crack into the first open event it [`Windows::joins`], else a new one; an event
/// closes once the time window has passed without a crack. Returns each crack's event (in the
/// order the events began).
pub fn cluster(cracks: &[(u64, DVec3)], w: Windows) -> Vec<usize> {
    // (event, its first crack's point, its last crack's step) of the open events.
    let mut open: Vec<(usize, DVec3, u64)> = Vec::new();
    let mut events = 0;
    let mut out = Vec::with_capacity(cracks.len());
    for &(step, point) in cracks {
        open.retain(|e| step - e.2 <= w.steps);
        match open.iter_mut().find(|e| w.joins(e.1, e.2, point, step)) {
            Some(e) => {
                e.2 = step;
                out.push(e.0);
            }
            None => {
                open.push((events, point, step));
                out.push(events);
                events += 1;
            }
        }
    }
    out
}

/// The P-wave speed of an isotropic elastic solid, √(M/ρ) with the constrained modulus
/// M = E(1 − ν)/((1 + ν)(1 − 2ν)) [m/s].
pub fn p_wave_speed(young_modulus: f64, poisson_ratio: f64, density: f64) -> f64 {
    let nu = poisson_ratio;
    (young_modulus * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu)) / density).sqrt()
}

/// One acoustic-emission event, as the catalogue lists it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AeEvent {
    /// The step and time of its first crack.
    pub step: u64,
    pub time_s: f64,
    /// The test's strain and stress then (its profile's: the axial ones of a compression),
    /// interpolated between the samples around it.
    pub strain: f64,
    pub stress_mpa: f64,
    /// The centroid of its cracks' contact points [m].
    pub position: DVec3,
    pub cracks: u32,
    pub tensile_cracks: u32,
    pub shear_cracks: u32,
    /// Steps from its first crack to its last.
    pub duration_steps: u64,
    /// The largest change of the strain energy of the bonds within the space window of its
    /// cracks while it lasted [J] (YADE's, after Hazzard & Young).
    pub energy_j: f64,
    /// Energy magnitude (2/3)·log10 E − 3.2.
    pub magnitude: f64,
    /// Moment tensor (xx, yy, zz, xy, xz, yz) where its scalar moment peaked [N·m].
    pub moment_tensor: [f64; 6],
    pub scalar_moment: f64,
    /// Mw = (2/3)·log10 M0 − 6.
    pub moment_magnitude: f64,
    pub decomposition: Decomposition,
    pub source_type: SourceType,
}

/// A bond whose force change the moment tensor sums: it joins a source sphere to the medium.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
struct Watched {
    bond: u32,
    /// The source sphere is the pair's first (the force buffer's force is on it).
    source_first: bool,
    /// Its force on the source sphere when it was first watched (`None` until probed).
    baseline: Option<DVec3>,
}

/// An event still growing or ringing.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
struct OpenEvent {
    first_step: u64,
    first_time: f64,
    last_crack_step: u64,
    /// Its cracks' bonds and contact points.
    cracks: Vec<(u32, DVec3)>,
    tensile: u32,
    shear: u32,
    /// The source spheres (the failed bonds' spheres), sorted.
    sources: Vec<u32>,
    /// The bonds from the sources to the medium, sorted by bond.
    boundary: Vec<Watched>,
    /// The bonds whose strain energy the event watches, sorted by bond, with the energy each
    /// had when first watched (NaN until probed).
    region: Vec<(u32, f64)>,
    /// Cracks joined since the sets were last brought up to date.
    dirty: bool,
    /// The bonds of its boundary and of its region, each sorted, as the tracker's watch counts
    /// hold them ([`BOUNDARY`], [`REGION`]; scratch: counted again after a checkpoint is read).
    #[serde(skip)]
    counted: [Vec<u32>; 2],
    best_moment: f64,
    best_tensor: MomentTensor,
    best_energy: f64,
}

impl OpenEvent {
    fn centroid(&self) -> DVec3 {
        let sum: DVec3 = self.cracks.iter().map(|c| c.1).sum();
        sum / self.cracks.len().max(1) as f64
    }

    /// The event as the catalogue lists it (the stress and strain filled in later).
    fn close(&self) -> AeEvent {
        let m = &self.best_tensor;
        let decomposition = decompose(m);
        AeEvent {
            step: self.first_step,
            time_s: self.first_time,
            strain: 0.0,
            stress_mpa: 0.0,
            position: self.centroid(),
            cracks: self.cracks.len() as u32,
            tensile_cracks: self.tensile,
            shear_cracks: self.shear,
            duration_steps: self.last_crack_step - self.first_step,
            energy_j: self.best_energy,
            magnitude: energy_magnitude(self.best_energy),
            moment_tensor: [m[0][0], m[1][1], m[2][2], m[0][1], m[0][2], m[1][2]],
            scalar_moment: self.best_moment,
            moment_magnitude: moment_magnitude(self.best_moment),
            source_type: SourceType::of(&decomposition),
            decomposition,
        }
    }
}

/// Reusable buffers (scratch, not state).
#[derive(Clone, Debug, Default)]
struct Scratch {
    breaks: Vec<BondProbe>,
    probes: Vec<WatchedBond>,
    /// The bonds the open events watch, sorted, each once, and what they read of each (its
    /// force as a boundary's bond, its energy as a region's: a distributed run sends rank 0
    /// only that; the other ranks are told both); on the rank that measures alone, for each
    /// bond watched, how many open events watch it as a boundary's and as a region's bond (a
    /// map of the watched bonds alone: a count for every bond of the specimen was 4 bytes a
    /// bond, and their places in the list 4 more, 40 MB at 10^6 spheres), whether the open
    /// events are counted (not yet in a fresh tracker or one read from a checkpoint); the bonds
    /// newly watched and how many no longer are since the list was last made (it changes only
    /// when an event gains a crack or closes, and is then merged, not sorted again), and
    /// whether a count changed since.
    watched: Vec<u32>,
    reads: Vec<Reads>,
    watchers: HashMap<u32, [u16; 2]>,
    counting: bool,
    counts_changed: bool,
    added: Vec<u32>,
    dropped: usize,
    union: Vec<u32>,
    stack: Vec<u32>,
    /// A sphere's bonds where the world holds no adjacency (rank 0 of a distributed run: made
    /// at its first need), and the bonds of the sphere a walk is at.
    neighbourhood: Option<Neighbourhood>,
    bonds: Vec<usize>,
    /// The spheres the region's search has visited (a set of the few within its reach: an
    /// array over every sphere was 4 MB at 10⁶ spheres, on rank 0 of a distributed run too),
    /// and the largest sphere radius [m] once measured.
    visited: HashSet<u32>,
    largest_radius: Option<f64>,
    boundary: Vec<Watched>,
    /// Spent events, whose vectors the next ones reuse.
    spare: Vec<OpenEvent>,
    /// Whether the list was told to the other ranks since this tracker was made or read
    /// (a distributed run), and whether it may have changed since (a crack or a closing in
    /// the last step: every rank knows it alike).
    told: bool,
    may_change: bool,
}

/// The tracker of a run: its windows, the open events, the closed ones waiting for the next
/// sample's stress, and the catalogue.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Tracker {
    windows: Windows,
    open: Vec<OpenEvent>,
    /// Closed events whose stress and strain the next sample gives.
    pending: Vec<AeEvent>,
    catalogue: Vec<AeEvent>,
    /// The last sample's (step, strain, stress), for the interpolation.
    last_sample: Option<(u64, f64, f64)>,
    /// Cracks so far.
    cracks: u64,
    #[serde(skip)]
    scratch: Scratch,
}

impl Tracker {
    pub fn new(windows: Windows) -> Tracker {
        Tracker {
            windows,
            open: Vec::new(),
            pending: Vec::new(),
            catalogue: Vec::new(),
            last_sample: None,
            cracks: 0,
            scratch: Scratch::default(),
        }
    }

    pub fn windows(&self) -> Windows {
        self.windows
    }

    /// Cracks (failed bonds) so far.
    pub fn cracks(&self) -> u64 {
        self.cracks
    }

    /// Read the step just taken: the open events measure their tensors and energies, its
    /// failed bonds join or start events, and those whose time window passed close. One probe
    /// of the world a step (none when nothing broke and no event is open): a bond an event
    /// starts watching takes its baseline at the next step's probe.
    ///
    /// Rank 0 of a distributed run (or the only process) measures, and alone knows which bonds
    /// the events watch: it walks their neighbourhoods over the bonds' topology and counts each
    /// bond's watchers. The other ranks follow the events' cracks and times only (the breaks
    /// reach every rank) and are told the watched list whenever it may have changed
    /// ([`World::broadcast_watched`]), so they hold no topology or per-bond counts for it
    /// (issue 38); the list, and so every probe, is the one rank 0 made.
    pub fn after_step(&mut self, world: &mut World) {
        let mut scratch = std::mem::take(&mut self.scratch);
        let step = world.step_count();
        let measures = world.receives_probes();
        if measures && !scratch.counting {
            // A fresh tracker or one read from a checkpoint: count every open event's bonds.
            scratch.counting = true;
            for e in &mut self.open {
                e.counted = Default::default();
                recount(e, &mut scratch);
            }
        }
        if measures {
            update_watched(&mut scratch);
        }
        if !scratch.told || scratch.may_change {
            world.broadcast_watched(&mut scratch.watched, &mut scratch.reads);
            scratch.told = true;
        }
        let mut breaks = std::mem::take(&mut scratch.breaks);
        world.probe_step(
            &scratch.watched,
            &scratch.reads,
            &mut breaks,
            &mut scratch.probes,
        );
        // The watched bonds' forces reach rank 0 alone (World::probe_step).
        if measures {
            self.watch(&scratch.probes, &scratch.watched);
        }
        for probe in &breaks {
            self.add_crack(world, probe, step, measures, &mut scratch);
        }
        scratch.may_change = !breaks.is_empty();
        scratch.breaks = breaks;
        if measures {
            for e in self.open.iter_mut().filter(|e| e.dirty) {
                update_sets(e, world, &mut scratch);
                recount(e, &mut scratch);
            }
        }
        let steps = self.windows.steps;
        let mut k = 0;
        while k < self.open.len() {
            if step - self.open[k].last_crack_step >= steps {
                scratch.may_change = true;
                let mut e = self.open.remove(k);
                for role in [BOUNDARY, REGION] {
                    for &b in &e.counted[role] {
                        unwatch(b, role, &mut scratch);
                    }
                    e.counted[role].clear();
                }
                self.pending.push(e.close());
                scratch.spare.push(e);
            } else {
                k += 1;
            }
        }
        self.scratch = scratch;
    }

    /// A failed bond: into the first open event it is near enough to in space and time, or a
    /// new event.
    fn add_crack(
        &mut self,
        world: &World,
        probe: &BondProbe,
        step: u64,
        measures: bool,
        scratch: &mut Scratch,
    ) {
        self.cracks += 1;
        let point = probe.contact;
        let w = self.windows;
        let joined = self
            .open
            .iter()
            .position(|e| w.joins(e.cracks[0].1, e.last_crack_step, point, step));
        let e = match joined {
            Some(k) => &mut self.open[k],
            None => {
                let mut e = scratch.spare.pop().unwrap_or_default();
                e.cracks.clear();
                e.sources.clear();
                e.boundary.clear();
                e.region.clear();
                e.first_step = step;
                e.first_time = world.time();
                e.tensile = 0;
                e.shear = 0;
                e.best_moment = 0.0;
                e.best_tensor = [[0.0; 3]; 3];
                e.best_energy = 0.0;
                self.open.push(e);
                self.open.last_mut().expect("pushed")
            }
        };
        e.last_crack_step = step;
        e.cracks.push((probe.bond, point));
        match probe.status {
            BondStatus::BrokenShear => e.shear += 1,
            _ => e.tensile += 1,
        }
        if !measures {
            // A rank that follows: the event's cracks and times alone.
            return;
        }
        let [i, j] = world.bond_pairs().get(probe.bond as usize);
        for s in [i, j] {
            if let Err(at) = e.sources.binary_search(&s) {
                e.sources.insert(at, s);
            }
        }
        add_region(e, world, probe.bond, self.windows.space, scratch);
        e.dirty = true;
    }

    /// Take the open events' tensors and energies from the probes of the bonds they watch
    /// (`probes` in the order of the `watched` list, which holds every bond an open event
    /// counts), each event on its own (on any thread, the same bits).
    fn watch(&mut self, probes: &[WatchedBond], watched: &[u32]) {
        let place = |b: u32| {
            watched
                .binary_search(&b)
                .expect("an open event's bonds are watched")
        };
        use rayon::prelude::*;
        self.open.par_iter_mut().for_each(|e| {
            let centroid = e.centroid();
            let mut m = [[0.0; 3]; 3];
            for w in &mut e.boundary {
                let p = &probes[place(w.bond)];
                let on_source = if w.source_first { p.force } else { -p.force };
                match w.baseline {
                    None => w.baseline = Some(on_source),
                    // The source's force on the medium changed by −(its change on the source).
                    Some(base) => add_dipole(&mut m, base - on_source, p.contact - centroid),
                }
            }
            // M0 = (Σ λ²/2)^½, and Σ λ² of a symmetric tensor is its squared Frobenius norm.
            let m0 = (0.5 * m.iter().flatten().map(|v| v * v).sum::<f64>()).sqrt();
            if m0 > e.best_moment {
                e.best_moment = m0;
                e.best_tensor = m;
            }
            let mut change = 0.0;
            for r in &mut e.region {
                let energy = probes[place(r.0)].strain_energy;
                if r.1.is_nan() {
                    r.1 = energy;
                } else {
                    change += energy - r.1;
                }
            }
            let change = f64::abs(change);
            if change > e.best_energy {
                e.best_energy = change;
            }
        });
    }

    /// A sample was taken: the events closed since the last one get their stress and strain
    /// (interpolated by step between the two samples) and join the catalogue.
    pub fn on_sample(&mut self, step: u64, strain: f64, stress_mpa: f64) {
        let previous = self.last_sample.unwrap_or((step, strain, stress_mpa));
        for mut e in self.pending.drain(..) {
            (e.strain, e.stress_mpa) = interpolate(previous, (step, strain, stress_mpa), e.step);
            self.catalogue.push(e);
        }
        self.last_sample = Some((step, strain, stress_mpa));
    }

    /// The catalogue so far, in the order the events began: the closed ones, those waiting
    /// for a sample and those still open (as they stand), the last two at the last sample's
    /// stress.
    pub fn events(&self) -> Vec<AeEvent> {
        let at = |mut e: AeEvent| {
            if let Some((_, strain, stress)) = self.last_sample {
                (e.strain, e.stress_mpa) = (strain, stress);
            }
            e
        };
        let mut all: Vec<AeEvent> = self.catalogue.clone();
        all.extend(self.pending.iter().cloned().map(at));
        all.extend(self.open.iter().map(|e| at(e.close())));
        all.sort_by_key(|e| e.step);
        all
    }

    /// The events closed and placed on the curve so far, in the order they closed (a list
    /// that only grows: a recorder logs what is new in it).
    pub fn closed_events(&self) -> &[AeEvent] {
        &self.catalogue
    }
}

/// The stress and strain at `step` between two samples (a, b: step, strain, stress).
fn interpolate(a: (u64, f64, f64), b: (u64, f64, f64), step: u64) -> (f64, f64) {
    if b.0 <= a.0 {
        return (b.1, b.2);
    }
    let t = (step.clamp(a.0, b.0) - a.0) as f64 / (b.0 - a.0) as f64;
    (a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2))
}

/// The watch counts' roles: a bond an event's moment tensor reads (its boundary's), a bond its
/// energy reads (its region's).
const BOUNDARY: usize = 0;
const REGION: usize = 1;

/// One more open event watches bond `b` in `role`.
fn watch_bond(b: u32, role: usize, s: &mut Scratch) {
    let n = s.watchers.entry(b).or_insert_with(|| {
        s.added.push(b);
        [0; 2]
    });
    n[role] += 1;
    s.counts_changed = true;
}

/// One open event fewer watches bond `b` in `role`.
fn unwatch(b: u32, role: usize, s: &mut Scratch) {
    let n = s.watchers.get_mut(&b).expect("a counted bond is watched");
    n[role] -= 1;
    if n[BOUNDARY] == 0 && n[REGION] == 0 {
        s.watchers.remove(&b);
        s.dropped += 1;
    }
    s.counts_changed = true;
}

/// `e`'s bonds (its boundary's and its region's) counted again: the ones it gained watched,
/// the ones it lost no longer.
fn recount(e: &mut OpenEvent, s: &mut Scratch) {
    for role in [BOUNDARY, REGION] {
        let mut union = std::mem::take(&mut s.union);
        union.clear();
        if role == BOUNDARY {
            union.extend(e.boundary.iter().map(|w| w.bond));
        } else {
            union.extend(e.region.iter().map(|r| r.0));
        }
        union.sort_unstable();
        union.dedup();
        // A merge of the old and new sorted lists.
        let (mut i, mut j) = (0, 0);
        let old = std::mem::take(&mut e.counted[role]);
        while i < old.len() || j < union.len() {
            match (old.get(i), union.get(j)) {
                (Some(&a), Some(&b)) if a == b => {
                    i += 1;
                    j += 1;
                }
                (Some(&a), Some(&b)) if a < b => {
                    unwatch(a, role, s);
                    i += 1;
                }
                (Some(&a), None) => {
                    unwatch(a, role, s);
                    i += 1;
                }
                (_, Some(&b)) => {
                    watch_bond(b, role, s);
                    j += 1;
                }
                (None, None) => unreachable!(),
            }
        }
        e.counted[role] = union;
        s.union = old;
    }
}

/// The watched list after the counts changed: the bonds no event watches any more out, the
/// new ones merged in (both lists sorted), and what is read of each.
fn update_watched(s: &mut Scratch) {
    if !s.counts_changed {
        return;
    }
    s.counts_changed = false;
    // A bond is watched while an open event counts it (its entry goes at no count).
    if s.dropped > 0 {
        let watchers = &s.watchers;
        s.watched.retain(|b| watchers.contains_key(b));
        s.dropped = 0;
    }
    if !s.added.is_empty() {
        // A bond added and dropped again since the last update is not watched.
        let watchers = &s.watchers;
        s.added.retain(|b| watchers.contains_key(b));
        s.added.sort_unstable();
        s.added.dedup();
        let old = std::mem::take(&mut s.watched);
        let mut merged = std::mem::take(&mut s.union);
        merged.clear();
        let (mut i, mut j) = (0, 0);
        while i < old.len() || j < s.added.len() {
            match (old.get(i), s.added.get(j)) {
                // Dropped and watched again before this update: in both, kept once.
                (Some(&a), Some(&b)) if a == b => {
                    merged.push(a);
                    i += 1;
                    j += 1;
                }
                (Some(&a), Some(&b)) if a < b => {
                    merged.push(a);
                    i += 1;
                }
                (Some(&a), None) => {
                    merged.push(a);
                    i += 1;
                }
                (_, Some(&b)) => {
                    merged.push(b);
                    j += 1;
                }
                (None, None) => unreachable!(),
            }
        }
        s.watched = merged;
        s.union = old;
        s.added.clear();
    }
    s.reads.clear();
    for b in &s.watched {
        let n = s.watchers[b];
        let force = if n[BOUNDARY] > 0 { READS_FORCE } else { 0 };
        let energy = if n[REGION] > 0 { READS_ENERGY } else { 0 };
        s.reads.push(force | energy);
    }
}

/// The bonds whose midpoints (in the specimen as made) lie within `radius` of the failed
/// bond's into `e`'s region (unsorted; [`update_sets`] sorts it), by a search over the bonds
/// from its spheres outwards. It reaches the bonds joined to the crack through spheres within
/// the radius and the largest diameter: at each of 20,634 cracks of six specimens, every bond
/// within the radius, as a scan of every bond found (ARCHITECTURE.md, *Decisions*).
fn add_region(e: &mut OpenEvent, world: &World, bond: u32, radius: f64, s: &mut Scratch) {
    let x0 = world.initial_positions();
    let pairs = world.bond_pairs();
    let r = world.radii();
    let largest_radius = *s
        .largest_radius
        .get_or_insert_with(|| r.iter().copied().fold(0.0, f64::max));
    s.visited.clear();
    let [i, j] = pairs.get(bond as usize);
    let centre = 0.5 * (x0[i as usize] + x0[j as usize]);
    // A bond whose midpoint is within `radius` has both spheres within this.
    let reach = radius + 2.0 * largest_radius;
    s.stack.clear();
    for k in [i, j] {
        s.visited.insert(k);
        s.stack.push(k);
    }
    while let Some(k) = s.stack.pop() {
        bonds_of(world, k as usize, &mut s.neighbourhood, &mut s.bonds);
        for &b in &s.bonds {
            let [a, c] = pairs.get(b);
            let mid = 0.5 * (x0[a as usize] + x0[c as usize]);
            // Met from both its spheres: `update_sets` keeps it once.
            if mid.distance(centre) <= radius {
                e.region.push((b as u32, f64::NAN));
            }
            let other = if a == k { c } else { a };
            if !s.visited.contains(&other) && x0[other as usize].distance(centre) <= reach {
                s.visited.insert(other);
                s.stack.push(other);
            }
        }
    }
}

/// Bring `e`'s bond sets up to date after cracks joined: its region sorted with each bond
/// once (the first entry, which holds the baseline, kept), and its boundary rebuilt from the
/// sources' bonds to spheres outside them (their baselines carried over).
fn update_sets(e: &mut OpenEvent, world: &World, s: &mut Scratch) {
    e.region.sort_by_key(|r| r.0);
    e.region.dedup_by_key(|r| r.0);
    let pairs = world.bond_pairs();
    s.boundary.clear();
    for &src in &e.sources {
        bonds_of(world, src as usize, &mut s.neighbourhood, &mut s.bonds);
        for &b in &s.bonds {
            let [a, c] = pairs.get(b);
            let other = if a == src { c } else { a };
            if e.sources.binary_search(&other).is_ok() {
                continue;
            }
            let baseline = e
                .boundary
                .binary_search_by_key(&(b as u32), |w| w.bond)
                .ok()
                .and_then(|k| e.boundary[k].baseline);
            s.boundary.push(Watched {
                bond: b as u32,
                source_first: a == src,
                baseline,
            });
        }
    }
    s.boundary.sort_by_key(|w| w.bond);
    std::mem::swap(&mut e.boundary, &mut s.boundary);
    e.dirty = false;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_window_is_a_p_wave_across_the_space_window() {
        // Cement: E0 3.8 GPa, ν 0.2, 1700 kg/m³: v_p = √(4.22e9/1700) ≈ 1576 m/s.
        let vp = p_wave_speed(3.8e9, 0.2, 1700.0);
        assert!((vp - 1576.1).abs() < 0.5, "{vp}");
        // Three 2 mm diameters at Δt = 0.3 µs: 6 mm / 1576 m/s = 3.81 µs, 13 steps.
        let w = Windows::of(3.0, 1.0, 2e-3, vp, 3e-7);
        assert!((w.space - 6e-3).abs() < 1e-15);
        assert_eq!(w.steps, 13);
        assert_eq!(Windows::of(3.0, 0.0, 2e-3, vp, 3e-7).steps, 1);
    }

    #[test]
    fn cracks_near_in_space_and_time_make_one_event() {
        let w = Windows {
            space: 3.0,
            steps: 10,
        };
        let at = |x: f64| DVec3::new(x, 0.0, 0.0);
        // A: three cracks within 3 of the first, each within 10 steps of the last (a burst
        // lasting 25 steps); B: far away at the same time; C: back at A's place after A closed.
        let cracks = [
            (100, at(0.0)),
            (100, at(50.0)),
            (108, at(2.0)),
            (116, at(-2.9)),
            (125, at(1.0)),
            (125, at(3.5)),
            (140, at(0.5)),
        ];
        assert_eq!(cluster(&cracks, w), vec![0, 1, 0, 0, 0, 2, 3]);
        // The window is measured from the first crack, not chained from crack to crack: 3.5
        // from it (1.5 from the crack at 2) starts event 2; 15 steps after A's last crack
        // (125) the crack at 0.5 is a new event.
        let chain = [(0, at(0.0)), (5, at(2.5)), (10, at(5.0)), (15, at(7.5))];
        assert_eq!(cluster(&chain, w), vec![0, 0, 1, 1]);
        // One step past the window: closed.
        assert_eq!(
            cluster(&[(0, at(0.0)), (10, at(0.0)), (21, at(0.0))], w),
            vec![0, 0, 1]
        );
    }

    #[test]
    fn an_event_takes_its_stress_between_the_samples_around_it() {
        let a = (100, 0.01, 10.0);
        let b = (150, 0.02, 20.0);
        let (e, s) = interpolate(a, b, 120);
        assert!((e - 0.014).abs() < 1e-15 && (s - 14.0).abs() < 1e-12);
        assert_eq!(interpolate(b, b, 150), (0.02, 20.0));
    }

    #[test]
    fn a_bonds_strain_energy_splits_its_force_along_and_across_it() {
        let n = DVec3::Z;
        let e = crate::model::strain_energy(DVec3::new(3.0, 0.0, 4.0), n, 2.0, 1.0);
        assert!((e - 0.5 * (16.0 / 2.0 + 9.0 / 1.0)).abs() < 1e-12);
    }
}
