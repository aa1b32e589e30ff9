//! What each test plots: one list per test of the curves a sample gives, used by the PNG plot,
//! the Rerun recording and the desktop lab alike (each face chooses which groups it shows).

use crate::input::TestKind;
pub use crate::lab::profile::{AXIAL_STRESS, Curve, CurveGroup, count};

/// The curves of a test, in the order they are recorded and drawn: the common ones, then the
/// test's own (its profile's).
pub fn curves(kind: TestKind) -> Vec<Curve> {
    let profile = kind.profile();
    let strain = |key, title, value: fn(&crate::lab::Sample) -> f64, plotted| Curve {
        key,
        label: title,
        title,
        group: CurveGroup::Strain,
        plotted,
        color: [0.3, 0.3, 0.3],
        value,
    };
    let mut c = vec![
        Curve {
            // A disc carries no axial stress: recorded (as 0) but not drawn.
            plotted: profile.axial,
            ..AXIAL_STRESS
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
    c.extend_from_slice(profile.curves);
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
        for &k in TestKind::ALL {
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
