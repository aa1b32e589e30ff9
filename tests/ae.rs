//! Acoustic emission on a breaking specimen: the catalogue is the failures' (every crack in one
//! event, each event's figures finite), the same on one and two threads, and nothing of it
//! reaches the physics (the run's samples are the same with AE off).

use demlab::input::Specimen;
use demlab::lab::ae::{AeEvent, SourceType};
use demlab::output::csv::sample_row;
use demlab::session::{RunOptions, Session};
use std::path::Path;

fn specimen(ae: bool) -> Specimen {
    let spec =
        Specimen::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-ucs.toml"))
            .unwrap();
    spec.with_fields(&[("acoustic_emission.enabled", ae.into())])
        .unwrap()
}

/// The 1,200-sphere cement UCS run to its end on `threads` threads.
fn run(ae: bool, threads: usize) -> Session {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut s = Session::new(
            specimen(ae),
            &RunOptions {
                spheres: Some(1200),
                seed: Some(1),
                ..RunOptions::default()
            },
        )
        .unwrap();
        s.run_to_end().unwrap();
        s
    })
}

#[test]
fn the_failures_make_a_catalogue_the_same_on_any_thread_count_and_apart_from_the_physics() {
    let one = run(true, 1);
    let events: Vec<AeEvent> = one.ae_events();
    let (bt, bs) = one.world().bonds().broken_counts();
    assert!(events.len() > 20, "{} events", events.len());
    // Every failed bond is a crack of exactly one event.
    let cracks: u64 = events.iter().map(|e| u64::from(e.cracks)).sum();
    assert_eq!(cracks, (bt + bs) as u64);
    assert_eq!(
        events
            .iter()
            .map(|e| e.tensile_cracks as usize)
            .sum::<usize>(),
        bt
    );
    assert!(events.windows(2).all(|w| w[0].step <= w[1].step));
    for e in &events {
        assert!(e.energy_j.is_finite() && e.energy_j >= 0.0, "{e:?}");
        assert!(
            e.scalar_moment.is_finite() && e.scalar_moment >= 0.0,
            "{e:?}"
        );
        let d = e.decomposition;
        let parts = d.isotropic.abs() + d.clvd.abs() + d.double_couple;
        assert!(
            e.scalar_moment == 0.0 || (parts - 1.0).abs() < 1e-9,
            "{e:?}"
        );
        assert!(SourceType::ALL.contains(&e.source_type));
        // Inside the specimen, at a stress the test reached.
        let r = e.position.truncate().length();
        assert!(
            r <= 0.0127 + 1e-3 && (-1e-3..=0.0518).contains(&e.position.z),
            "{e:?}"
        );
        assert!(e.stress_mpa > 0.0 && e.stress_mpa < 40.0, "{e:?}");
    }
    let summary = one.summary();
    let ae = summary.acoustic_emission.as_ref().unwrap();
    assert_eq!(ae.ae_events, events.len());
    assert!(
        ae.crack_initiation_over_peak
            .is_some_and(|f| f > 0.0 && f <= 1.0)
    );
    assert_eq!(summary.fragments, Some(one.fragments().count()));
    // Two threads: the same catalogue, bit for bit.
    let two = run(true, 2);
    assert_eq!(two.ae_events(), events);
    // AE off: the same samples (it only reads the world), and no catalogue.
    let off = run(false, 2);
    let rows = |s: &Session| s.samples().iter().map(sample_row).collect::<Vec<_>>();
    assert_eq!(rows(&off), rows(&one));
    assert!(off.ae_events().is_empty() && off.summary().acoustic_emission.is_none());
}
