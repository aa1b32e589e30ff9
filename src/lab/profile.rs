//! What a lab test shows beyond what every test shares: its stress and strain, their names
//! and axes, its default view, whether it takes a confinement, and its own curves. Each rig
//! gives the profile of its tests (`lab::rigs`); the plot, frame, render, recording, CSV,
//! summary and the window ask it instead of asking which test they show, as a LAMMPS style
//! answers through its `compute` and `single`.

use super::sample::Sample;

/// Which axis a curve belongs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveGroup {
    /// Stresses [MPa].
    Stress,
    /// Strains [-].
    Strain,
    /// Counts and forces (broken bonds, contacts, the BTS load [N]).
    Count,
}

/// One curve of a test.
#[derive(Clone, Copy, Debug)]
pub struct Curve {
    /// Entity name in recordings (under `curves/<group>/`), with its unit.
    pub key: &'static str,
    /// Legend in the PNG plot (ASCII: the bitmap font has no Greek).
    pub label: &'static str,
    /// Legend in the desktop lab.
    pub title: &'static str,
    pub group: CurveGroup,
    /// Whether the test's stress (or strain) plot shows it; every curve is recorded.
    pub plotted: bool,
    /// Line colour in the PNG plot.
    pub color: [f64; 3],
    pub value: fn(&Sample) -> f64,
}

impl Curve {
    /// `stress/axial_stress_mpa`, `strain/radial_strain`, …: the path under `curves/`.
    pub fn path(&self) -> String {
        let group = match self.group {
            CurveGroup::Stress => "stress",
            CurveGroup::Strain => "strain",
            CurveGroup::Count => "counts",
        };
        format!("{group}/{}", self.key)
    }
}

/// The axial stress, a curve of every test (plotted where the profile is `axial`).
pub const AXIAL_STRESS: Curve = Curve {
    key: "axial_stress_mpa",
    label: "axial stress",
    title: "axial stress",
    group: CurveGroup::Stress,
    plotted: true,
    color: [0.1, 0.2, 0.7],
    value: |s| s.axial_stress_mpa,
};

/// A count (or force) curve: recorded, not plotted.
pub const fn count(key: &'static str, value: fn(&Sample) -> f64) -> Curve {
    Curve {
        key,
        label: key,
        title: key,
        group: CurveGroup::Count,
        plotted: false,
        color: [0.3, 0.3, 0.3],
        value,
    }
}

/// What a test shows and measures beyond the common sample.
#[derive(Clone, Copy, Debug)]
pub struct TestProfile {
    /// The test's stress, the one its peak and its stop rules are of [MPa].
    pub stress: fn(&Sample) -> f64,
    /// The test's strain, the x axis of its curves and of its stop rules [-].
    pub strain: fn(&Sample) -> f64,
    /// The stress as a caption names it (ASCII: the bitmap font): "axial stress", "sigma_t".
    pub stress_name: &'static str,
    /// The stress in the window: "σ_axial", "σ_t".
    pub stress_symbol: &'static str,
    /// The PNG plot's axes (ASCII).
    pub x_label: &'static str,
    pub y_label: &'static str,
    /// The window's stress–strain x axis.
    pub x_title: &'static str,
    /// Whether the axial stress and the radial and volumetric strains describe the test (a
    /// cylinder's do; a disc carries no axial stress in the cylinder sense).
    pub axial: bool,
    /// Shown face-on (a disc) rather than from the side (a cylinder).
    pub face_on: bool,
    /// The test's own curves, after the common ones, in the order recorded and drawn.
    pub curves: &'static [Curve],
}

impl TestProfile {
    /// The test's stress of `s` [MPa].
    pub fn stress_mpa(&self, s: &Sample) -> f64 {
        (self.stress)(s)
    }

    /// The test's strain of `s` [-].
    pub fn strain_of(&self, s: &Sample) -> f64 {
        (self.strain)(s)
    }

    /// A cylinder loaded along its axis, compression positive: the axial stress against the
    /// axial strain, seen from the side, with `curves` of its own.
    pub const fn axial(curves: &'static [Curve]) -> TestProfile {
        TestProfile {
            stress: |s| s.axial_stress_mpa,
            strain: |s| s.axial_strain,
            stress_name: "axial stress",
            stress_symbol: "σ_axial",
            x_label: "axial strain [%]",
            y_label: "stress [MPa]",
            x_title: "axial strain [%]",
            axial: true,
            face_on: false,
            curves,
        }
    }
}
