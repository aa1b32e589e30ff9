//! What each test plots: one list per test of the curves a sample gives, used by the PNG plot,
//! the Rerun recording and the desktop lab alike (each face chooses which groups it shows).

use crate::input::TestKind;
use crate::lab::Sample;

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

const AXIAL: Curve = Curve {
    key: "axial_stress_mpa",
    label: "axial stress",
    title: "axial stress",
    group: CurveGroup::Stress,
    plotted: true,
    color: [0.1, 0.2, 0.7],
    value: |s| s.axial_stress_mpa,
};

/// The curves of a test, in the order they are recorded and drawn.
pub fn curves(kind: TestKind) -> Vec<Curve> {
    let strain = |key, title, value: fn(&Sample) -> f64, plotted| Curve {
        key,
        label: title,
        title,
        group: CurveGroup::Strain,
        plotted,
        color: [0.3, 0.3, 0.3],
        value,
    };
    let count = |key, value: fn(&Sample) -> f64| Curve {
        key,
        label: key,
        title: key,
        group: CurveGroup::Count,
        plotted: false,
        color: [0.3, 0.3, 0.3],
        value,
    };
    let mut c = vec![
        Curve {
            // A disc carries no axial stress: recorded (as 0) but not drawn.
            plotted: kind != TestKind::Bts,
            ..AXIAL
        },
        strain("radial_strain", "radial", |s| s.radial_strain, true),
        strain(
            "volumetric_strain",
            "volumetric",
            |s| s.volumetric_strain,
            true,
        ),
        // The x axis of every plot.
        strain("axial_strain", "axial", |s| s.axial_strain, false),
        count("broken_bonds_tension", |s| s.broken_tension as f64),
        count("broken_bonds_shear", |s| s.broken_shear as f64),
        count("contacts", |s| s.contacts as f64),
    ];
    match kind {
        TestKind::Triaxial => {
            c.push(Curve {
                key: "deviatoric_stress_mpa",
                label: "deviatoric stress",
                title: "deviatoric",
                color: [0.1, 0.6, 0.3],
                value: |s| s.deviatoric_stress_mpa,
                ..AXIAL
            });
            c.push(Curve {
                key: "confinement_mpa",
                label: "confinement",
                title: "confinement",
                plotted: false,
                value: |s| s.confinement_mpa,
                ..AXIAL
            });
        }
        TestKind::Usc => {
            c.push(Curve {
                key: "lateral_stress_mpa",
                label: "lateral stress (wall)",
                title: "lateral (wall)",
                color: [0.85, 0.45, 0.05],
                value: |s| s.lateral_stress_mpa,
                ..AXIAL
            });
            // Fig. 13: the differential stress, whose plateau and recovery show the compaction.
            c.push(Curve {
                key: "differential_stress_mpa",
                label: "differential (axial - lateral)",
                title: "differential",
                color: [0.1, 0.6, 0.3],
                value: |s| s.differential_stress_mpa(),
                ..AXIAL
            });
        }
        TestKind::Bts => {
            c.push(Curve {
                key: "bts_stress_mpa",
                label: "sigma_t = 2P/(pi D t)",
                title: "σ_t = 2P/(πDt)",
                color: [0.8, 0.1, 0.1],
                value: |s| s.bts_stress_mpa,
                ..AXIAL
            });
            c.push(count("bts_load_n", |s| s.bts_load_n));
        }
        TestKind::Ucs => {}
    }
    c
}

/// The curves of `kind` in `group` that its plot shows.
pub fn plotted(kind: TestKind, group: CurveGroup) -> Vec<Curve> {
    curves(kind)
        .into_iter()
        .filter(|c| c.group == group && c.plotted)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_test_plots_its_own_stress_and_records_the_counts() {
        let keys = |k, g| plotted(k, g).iter().map(|c| c.key).collect::<Vec<_>>();
        assert_eq!(
            keys(TestKind::Ucs, CurveGroup::Stress),
            ["axial_stress_mpa"]
        );
        assert_eq!(
            keys(TestKind::Triaxial, CurveGroup::Stress),
            ["axial_stress_mpa", "deviatoric_stress_mpa"]
        );
        assert_eq!(
            keys(TestKind::Usc, CurveGroup::Stress),
            [
                "axial_stress_mpa",
                "lateral_stress_mpa",
                "differential_stress_mpa"
            ]
        );
        assert_eq!(keys(TestKind::Bts, CurveGroup::Stress), ["bts_stress_mpa"]);
        for k in [
            TestKind::Ucs,
            TestKind::Triaxial,
            TestKind::Usc,
            TestKind::Bts,
        ] {
            let all = curves(k);
            assert!(
                all.iter()
                    .any(|c| c.path() == "counts/broken_bonds_tension")
            );
            // Paths are unique: each is one entity of a recording.
            let mut paths: Vec<String> = all.iter().map(|c| c.path()).collect();
            paths.sort();
            paths.dedup();
            assert_eq!(paths.len(), all.len());
        }
    }
}
