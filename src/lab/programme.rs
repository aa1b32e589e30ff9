//! The loading programme every rig follows: its stages, the peak so far and the rules that end
//! a test (strain limit, the drop after the peak) or turn it (unload–reload cycles).

use super::sample::Sample;
use crate::input::{LoadingSpec, TestKind};

/// Where in its loading programme a rig is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Stage {
    /// Stage (a) of §10.1.1: confinement raised hydrostatically, platens servo-controlled.
    Hydrostatic,
    /// Stage (b): the platens driven at constant speed, confinement held.
    Loading,
    /// An unload–reload cycle: the platen backs off until the deviatoric stress falls to the
    /// cycle's target.
    Unloading,
    Done,
}

/// The highest test stress on the loading branch so far (the test's stress and strain, as its
/// profile measures them).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Peak {
    pub stress_mpa: f64,
    /// The test's strain at the peak (the axial strain but for a test whose profile says
    /// otherwise) [-].
    pub axial_strain: f64,
}

/// One unload–reload loop: unload at this axial strain until the deviatoric stress falls to
/// the target [MPa].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cycle {
    pub unload_at_axial_strain: f64,
    pub unload_to_deviatoric_mpa: f64,
}

/// The stage machine of a test.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Programme {
    kind: TestKind,
    stage: Stage,
    max_axial_strain: f64,
    stop_fraction: f64,
    cycles: Vec<Cycle>,
    next_cycle: usize,
    peak: Peak,
    /// How far past the peak's strain a drop below `stop_fraction` must be to end the test:
    /// 1.2 by default (a compression curve's noise near its peak is not its end), 1 for a
    /// brittle test whose drop is the break ([`Programme::end_at_the_break`]).
    drop_strain_factor: f64,
}

impl Programme {
    /// The programme of a loading section, starting at `stage`.
    pub fn new(kind: TestKind, loading: &LoadingSpec, stage: Stage) -> Programme {
        Programme {
            kind,
            stage,
            max_axial_strain: loading.max_axial_strain,
            stop_fraction: loading.stop_below_peak_fraction,
            cycles: loading
                .cycles
                .iter()
                .map(|c| Cycle {
                    unload_at_axial_strain: c.unload_at_axial_strain,
                    unload_to_deviatoric_mpa: c.unload_to_deviatoric_mpa,
                })
                .collect(),
            next_cycle: 0,
            peak: Peak::default(),
            drop_strain_factor: 1.2,
        }
    }

    /// End the test at the first sample past the peak whose stress fell below the stop
    /// fraction, as a testing machine's break detection stops its crosshead when the load
    /// drops: for a test that snaps (direct tension), whose specimen, released, would ring on
    /// rigid platens afterwards (a load a real load cell does not see).
    pub fn end_at_the_break(&mut self) {
        self.drop_strain_factor = 1.0;
    }

    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// Move to `stage` (a rig's own transitions, e.g. the end of the hydrostatic stage).
    pub fn enter(&mut self, stage: Stage) {
        self.stage = stage;
    }

    pub fn peak(&self) -> Peak {
        self.peak
    }

    /// Carry a peak over (a branch continues its run's curve).
    pub fn set_peak(&mut self, peak: Peak) {
        self.peak = peak;
    }

    pub fn finished(&self) -> bool {
        self.stage == Stage::Done
    }

    /// Take a new sample into account: update the peak while loading, end the test past the
    /// strain limit or once the stress fell below `stop_below_peak_fraction` of the peak
    /// (beyond 1.2 × its strain, or at once past the peak for a test that ends at the break;
    /// tests without cycles), start and end the unloading cycles.
    pub fn observe(&mut self, s: &Sample) {
        let profile = self.kind.profile();
        let (stress, strain) = (profile.stress_mpa(s), profile.strain_of(s));
        if matches!(self.stage, Stage::Loading) && stress > self.peak.stress_mpa {
            self.peak = Peak {
                stress_mpa: stress,
                axial_strain: strain,
            };
        }
        match self.stage {
            Stage::Loading => {
                let past_peak = self.cycles.is_empty()
                    && self.peak.stress_mpa > 0.0
                    && stress < self.stop_fraction * self.peak.stress_mpa
                    && strain > self.drop_strain_factor * self.peak.axial_strain;
                if strain >= self.max_axial_strain || past_peak {
                    self.stage = Stage::Done;
                } else if let Some(c) = self.cycles.get(self.next_cycle)
                    && strain >= c.unload_at_axial_strain
                {
                    self.stage = Stage::Unloading;
                }
            }
            Stage::Unloading => {
                let to = self.cycles[self.next_cycle].unload_to_deviatoric_mpa;
                if s.deviatoric_stress_mpa <= to {
                    self.next_cycle += 1;
                    self.stage = Stage::Loading;
                }
            }
            Stage::Hydrostatic | Stage::Done => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::default_specimen;

    fn sample(strain: f64, stress: f64) -> Sample {
        Sample {
            axial_strain: strain,
            axial_stress_mpa: stress,
            deviatoric_stress_mpa: stress,
            ..Sample::default()
        }
    }

    fn loading() -> LoadingSpec {
        let mut l = default_specimen().file().loading.clone();
        l.max_axial_strain = 0.01;
        l.stop_below_peak_fraction = 0.6;
        l.cycles.clear();
        l
    }

    #[test]
    fn the_peak_is_kept_and_the_test_ends_after_the_drop() {
        let mut p = Programme::new(TestKind::Ucs, &loading(), Stage::Loading);
        for (e, s) in [(0.001, 5.0), (0.002, 10.0), (0.003, 8.0)] {
            p.observe(&sample(e, s));
            assert_eq!(p.stage(), Stage::Loading);
        }
        assert_eq!(
            p.peak(),
            Peak {
                stress_mpa: 10.0,
                axial_strain: 0.002
            }
        );
        // Below 0.6 of the peak but not yet past 1.2 × its strain: goes on.
        p.observe(&sample(0.0023, 5.0));
        assert_eq!(p.stage(), Stage::Loading);
        p.observe(&sample(0.0025, 5.9));
        assert!(p.finished());
    }

    #[test]
    fn a_test_that_ends_at_the_break_stops_at_the_first_drop() {
        let mut p = Programme::new(TestKind::DirectTension, &loading(), Stage::Loading);
        p.end_at_the_break();
        // Direct tension: the profile's stress and strain are the tension and extension.
        p.observe(&sample(-0.002, -10.0));
        p.observe(&sample(-0.0021, -5.0));
        assert!(
            p.finished(),
            "below 0.6 of the peak, just past its strain: the break"
        );
    }

    #[test]
    fn the_strain_limit_ends_a_test_that_keeps_hardening() {
        let mut p = Programme::new(TestKind::Triaxial, &loading(), Stage::Loading);
        p.observe(&sample(0.009, 30.0));
        assert!(!p.finished());
        p.observe(&sample(0.010, 31.0));
        assert!(p.finished());
    }

    #[test]
    fn cycles_unload_to_their_target_then_reload() {
        let mut l = loading();
        l.cycles = vec![crate::input::CycleSpec {
            unload_at_axial_strain: 0.004,
            unload_to_deviatoric_mpa: 2.0,
        }];
        let mut p = Programme::new(TestKind::Triaxial, &l, Stage::Loading);
        p.observe(&sample(0.004, 20.0));
        assert_eq!(p.stage(), Stage::Unloading);
        // The peak does not move while unloading, and no drop ends a cycled test.
        p.observe(&sample(0.0039, 25.0));
        assert_eq!(p.peak().stress_mpa, 20.0);
        p.observe(&sample(0.0035, 1.5));
        assert_eq!(p.stage(), Stage::Loading);
        p.observe(&sample(0.0036, 3.0));
        assert_eq!(p.stage(), Stage::Loading, "the cycle is used up");
    }

    #[test]
    fn the_hydrostatic_stage_waits_for_its_rig() {
        let mut p = Programme::new(TestKind::Triaxial, &loading(), Stage::Hydrostatic);
        p.observe(&sample(0.0, 3.0));
        assert_eq!(p.stage(), Stage::Hydrostatic);
        assert_eq!(p.peak(), Peak::default());
        p.enter(Stage::Loading);
        assert_eq!(p.stage(), Stage::Loading);
    }
}
