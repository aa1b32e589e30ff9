//! Acoustic emission: the fracture as a rock lab records it — when, where and how hard a
//! specimen cracks. Not in the paper; the methods are PFC's (Hazzard, Young & Maxwell 2000;
//! Hazzard & Young 2002) and YADE's (Caulk 2018), the statistics the rock lab's (Aki 1965,
//! Martin & Chandler 1994, Kaiser 1950). ARCHITECTURE.md, *Decisions*, says which choices were
//! made and why; docs/acoustic-emission.md how to read the outputs.
//!
//! - [`source`]: a source's moment tensor, scalar moment, magnitudes and source type;
//! - [`tracker`]: cracks clustered into events, each watched while it lasts;
//! - [`neighbourhood`]: a sphere's bonds where the world holds no adjacency (rank 0 of a
//!   distributed run);
//! - [`stats`]: b-value, σ_ci, σ_cd, Felicity ratios;
//! - [`AeSummary`]: what every summary reports of the catalogue.

pub mod neighbourhood;
pub mod source;
pub mod stats;
pub mod tracker;

pub use source::{Decomposition, SourceType};
pub use stats::{BValue, Reloading};
pub use tracker::{AeEvent, Tracker, Windows, p_wave_speed};

use super::{Sample, TestProfile};

/// Windows of the test's stress (fractions of the peak) the b-value is given by, before the
/// peak; the events after the peak make one more.
pub const B_STRESS_WINDOWS: [(f64, f64); 4] = [(0.0, 0.5), (0.5, 0.7), (0.7, 0.9), (0.9, 1.0)];

/// The b-value of the events in one window of the stress.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BWindow {
    /// The window's stress as fractions of the peak (`post_peak`: the events after it).
    pub from: f64,
    pub to: f64,
    pub post_peak: bool,
    pub events: usize,
    pub b_value: Option<f64>,
}

/// Events by source type.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SourceTypes {
    pub tensile: usize,
    pub shear: usize,
    pub implosive: usize,
    pub mixed: usize,
}

/// What a summary reports of a run's acoustic emission (all `None`/0 without events).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct AeSummary {
    /// Events in the catalogue.
    pub ae_events: usize,
    /// Failed bonds (each a crack of an event).
    pub ae_cracks: u64,
    /// The events' energies summed [J].
    pub ae_energy_j: f64,
    /// The b-value (moment magnitudes) of every event, with its error and completeness.
    pub ae_b_value: Option<f64>,
    pub ae_b_value_error: Option<f64>,
    pub ae_completeness_magnitude: Option<f64>,
    /// The b-value in windows of the stress before the peak, and after it.
    pub ae_b_value_by_stress: Vec<BWindow>,
    /// The largest event's share of the energy.
    pub ae_largest_event_energy_share: Option<f64>,
    pub ae_source_types: SourceTypes,
    /// σ_ci: where the event rate rises above its early level for good [MPa], and over the
    /// peak.
    pub crack_initiation_stress_mpa: Option<f64>,
    pub crack_initiation_over_peak: Option<f64>,
    /// σ_cd: the volumetric strain's reversal before the peak [MPa], and over the peak (tests
    /// whose radial gauge describes them: UCS, triaxial).
    pub crack_damage_stress_mpa: Option<f64>,
    pub crack_damage_over_peak: Option<f64>,
    /// Each reloading of a cycled test: its Felicity ratio (in the stress above the
    /// confinement) and the events below the previous maximum (the Kaiser effect).
    pub ae_reloadings: Vec<Reloading>,
}

/// The summary of `events` of a test whose samples are `samples` (its `profile` reads them)
/// and whose peak was `peak_mpa`; `volumetric`: its volumetric strain describes it (σ_cd);
/// `cycled`: it unloads and reloads (the Felicity ratios).
pub fn summarise(
    events: &[AeEvent],
    cracks: u64,
    samples: &[Sample],
    profile: &TestProfile,
    peak_mpa: f64,
    volumetric: bool,
    cycled: bool,
) -> AeSummary {
    let energy: f64 = events.iter().map(|e| e.energy_j).sum();
    let mw: Vec<f64> = events.iter().map(|e| e.moment_magnitude).collect();
    let b = stats::b_value(&mw);
    // The peak's place in time: the first sample at the peak stress.
    let peak_step = samples
        .iter()
        .find(|s| profile.stress_mpa(s) >= peak_mpa)
        .map_or(u64::MAX, |s| s.step);
    let before: Vec<&AeEvent> = events.iter().filter(|e| e.step <= peak_step).collect();
    let mut windows: Vec<BWindow> = B_STRESS_WINDOWS
        .iter()
        .map(|&(from, to)| {
            let m: Vec<f64> = before
                .iter()
                .filter(|e| {
                    let f = e.stress_mpa / peak_mpa;
                    f >= from && (f < to || (to == 1.0 && f <= 1.0 + 1e-12))
                })
                .map(|e| e.moment_magnitude)
                .collect();
            BWindow {
                from,
                to,
                post_peak: false,
                events: m.len(),
                b_value: stats::b_value(&m).map(|b| b.b),
            }
        })
        .collect();
    let after: Vec<f64> = events
        .iter()
        .filter(|e| e.step > peak_step)
        .map(|e| e.moment_magnitude)
        .collect();
    windows.push(BWindow {
        from: 1.0,
        to: 0.0,
        post_peak: true,
        events: after.len(),
        b_value: stats::b_value(&after).map(|b| b.b),
    });
    let mut types = SourceTypes::default();
    for e in events {
        match e.source_type {
            SourceType::Tensile => types.tensile += 1,
            SourceType::Shear => types.shear += 1,
            SourceType::Implosive => types.implosive += 1,
            SourceType::Mixed => types.mixed += 1,
        }
    }
    let over = |v: Option<f64>| v.filter(|_| peak_mpa > 0.0).map(|v| v / peak_mpa);
    let ci = stats::crack_initiation_stress(
        &before.iter().map(|e| e.stress_mpa).collect::<Vec<_>>(),
        peak_mpa,
    );
    let cd = volumetric
        .then(|| {
            let up_to_peak: Vec<(f64, f64)> = samples
                .iter()
                .take_while(|s| s.step <= peak_step)
                .map(|s| (s.volumetric_strain, profile.stress_mpa(s)))
                .collect();
            stats::crack_damage_stress(&up_to_peak)
        })
        .flatten();
    // The Felicity ratio in the load above the confinement (a triaxial's deviatoric stress),
    // as cycled triaxial tests report it; the confinement is the loading stage's.
    let confinement = samples.last().map_or(0.0, |s| s.confinement_mpa);
    let series: Vec<(f64, f64)> = samples
        .iter()
        .map(|s| (profile.strain_of(s), profile.stress_mpa(s) - confinement))
        .collect();
    // Each event's place among the samples: the first sample at or after it.
    let placed: Vec<(usize, f64)> = events
        .iter()
        .map(|e| {
            let k = samples.partition_point(|s| s.step < e.step);
            (k, e.stress_mpa - confinement)
        })
        .collect();
    AeSummary {
        ae_events: events.len(),
        ae_cracks: cracks,
        ae_energy_j: energy,
        ae_b_value: b.map(|b| b.b),
        ae_b_value_error: b.map(|b| b.error),
        ae_completeness_magnitude: b.map(|b| b.completeness),
        ae_b_value_by_stress: windows,
        ae_largest_event_energy_share: (energy > 0.0)
            .then(|| events.iter().map(|e| e.energy_j).fold(0.0, f64::max) / energy),
        ae_source_types: types,
        crack_initiation_stress_mpa: ci,
        crack_initiation_over_peak: over(ci),
        crack_damage_stress_mpa: cd,
        crack_damage_over_peak: over(cd),
        ae_reloadings: if cycled {
            stats::reloadings(&series, &placed)
        } else {
            Vec::new()
        },
    }
}
