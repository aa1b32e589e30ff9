//! Rerun recordings read back with the Rerun decoder: entities, logged frames, the broken-bond
//! count of the last frame, timelines; and a recording cut short by Ctrl-C stays readable.

use demlab::input::Specimen;
use demlab::output::record::{RecordOptions, Recorder, STRAIN_TIMELINE};
use demlab::session::{Progress, RunOptions, Session};
use re_sdk::log::{Chunk, LogMsg};
use re_sdk_types::external::arrow::array::Array;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn specimen(name: &str) -> Specimen {
    Specimen::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("specimens/{name}.toml")))
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("demlab-record-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// What a recording holds: per (entity, component), the rows as (step, instance count);
/// the static entities; the timelines seen.
#[derive(Default, Debug)]
struct Contents {
    rows: BTreeMap<(String, String), Vec<(i64, usize)>>,
    statics: BTreeSet<String>,
    timelines: BTreeSet<String>,
    blueprint_messages: usize,
}

fn decode(path: &Path) -> Contents {
    let reader = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut c = Contents::default();
    for msg in re_log_encoding::DecoderApp::decode_lazy(reader) {
        let msg = msg.unwrap_or_else(|e| panic!("{}: undecodable: {e}", path.display()));
        let LogMsg::ArrowMsg(store, arrow) = &msg else {
            continue;
        };
        if store.kind() != re_sdk::StoreKind::Recording {
            c.blueprint_messages += 1;
            continue;
        }
        let chunk = Chunk::from_arrow_msg(arrow).unwrap();
        let entity = chunk.entity_path().to_string();
        if chunk.is_static() {
            c.statics.insert(entity);
            continue;
        }
        for t in chunk.timelines().keys() {
            c.timelines.insert(t.to_string());
        }
        let steps: Vec<i64> = chunk
            .timelines()
            .iter()
            .find(|(k, _)| k.as_str() == "step")
            .map(|(_, col)| col.times_raw().to_vec())
            .expect("every temporal chunk is on the step timeline");
        for column in chunk.components().0.values() {
            let list = &column.list_array;
            let key = (entity.clone(), column.descriptor.component.to_string());
            let rows = c.rows.entry(key).or_default();
            for (row, step) in steps.iter().enumerate() {
                if list.is_valid(row) {
                    rows.push((*step, list.value_length(row) as usize));
                }
            }
        }
    }
    for rows in c.rows.values_mut() {
        rows.sort();
    }
    c
}

impl Contents {
    fn rows(&self, entity: &str, component: &str) -> &[(i64, usize)] {
        self.rows
            .get(&(entity.to_string(), component.to_string()))
            .map(|v| v.as_slice())
            .unwrap_or_else(|| {
                panic!(
                    "no {entity} {component}; have {:?}",
                    self.rows.keys().collect::<Vec<_>>()
                )
            })
    }
}

#[test]
fn a_recorded_run_has_the_entities_frames_and_broken_bonds_of_the_run() {
    let dir = scratch("ucs");
    let path = dir.join("ucs.rrd");
    let spec = specimen("cement-ucs");
    let mut session = Session::new(
        spec,
        &RunOptions {
            spheres: Some(600),
            sample_every: Some(50),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let every = 500;
    let mut rec = Recorder::create(
        &path,
        &session,
        RecordOptions {
            every,
            ..RecordOptions::default()
        },
    )
    .unwrap();
    rec.update(&session).unwrap();
    // Run to the end of the test (past the peak: bonds break) or 60,000 steps.
    while session.world().step_count() < 60_000 {
        let p = session.advance(100).unwrap();
        rec.update(&session).unwrap();
        if p == Progress::Finished {
            break;
        }
    }
    rec.finish(&session).unwrap();
    let frames = rec.frames();
    drop(rec);
    let (bt, bs) = session.world().bonds().broken_counts();
    assert!(bt + bs > 0, "the run broke bonds");
    let steps = session.world().step_count();

    let c = decode(&path);
    // Static parts.
    for e in [
        "/metadata/specimen",
        "/metadata/run",
        "/specimen/outline",
        "/curves/stress/axial_stress_mpa",
    ] {
        assert!(c.statics.contains(e), "static {e}; have {:?}", c.statics);
    }
    assert!(c.blueprint_messages > 0, "a blueprint is in the file");
    for t in ["step", "sim_time", STRAIN_TIMELINE] {
        assert!(c.timelines.contains(t), "timeline {t}: {:?}", c.timelines);
    }
    // One particle row per logged frame, every one with all the spheres.
    let particles = c.rows("/specimen/particles", "Points3D:positions");
    assert_eq!(particles.len() as u64, frames);
    assert!(particles.iter().all(|(_, n)| *n == 600));
    assert!(
        particles.windows(2).all(|w| w[0].0 < w[1].0),
        "one frame per step at most"
    );
    // Frames at step 0, every `every` steps, and the last step.
    assert_eq!(particles.first().unwrap().0, 0);
    assert_eq!(particles.last().unwrap().0, steps as i64);
    assert_eq!(frames, steps.div_ceil(every) + 1);
    for field in ["damage", "displacement", "displacement_x", "broken_bonds"] {
        assert_eq!(
            c.rows("/specimen/particles", field).len() as u64,
            frames,
            "{field}"
        );
    }
    // The orientation study (Fig. 11) at every particle frame.
    for e in [
        "/orientation/normal_stress_mpa",
        "/orientation/shear_stress_mpa",
    ] {
        assert_eq!(c.rows(e, "BarChart:values").len() as u64, frames, "{e}");
    }
    // The last frame's crack pattern is the run's.
    let broken = c.rows("/specimen/broken_bonds", "Points3D:positions");
    assert_eq!(broken.last().unwrap(), &(steps as i64, bt + bs));
    // The crack grows: never fewer broken bonds in a later frame.
    assert!(broken.windows(2).all(|w| w[0].1 <= w[1].1));
    // The crack surfaces: twelve triangles a broken bond, at the last frame.
    let discs = c.rows("/specimen/crack_discs", "Mesh3D:triangle_indices");
    assert_eq!(discs.len() as u64, frames);
    assert_eq!(discs.last().unwrap(), &(steps as i64, 12 * (bt + bs)));
    // The acoustic emission: the hypocentres at every frame, all of the catalogue at the last;
    // each closed event's magnitude once; its rate, energy at every sample.
    let events = session.ae_events();
    assert!(!events.is_empty());
    let hypocentres = c.rows("/specimen/ae_events", "Points3D:positions");
    assert_eq!(hypocentres.len() as u64, frames);
    assert_eq!(hypocentres.last().unwrap().1, events.len());
    let closed = session.ae().unwrap().closed_events().len();
    assert_eq!(c.rows("/ae/magnitude", "Scalars:scalars").len(), closed);
    for e in ["/ae/rate", "/ae/cumulative_energy_j"] {
        assert_eq!(
            c.rows(e, "Scalars:scalars").len(),
            session.samples().len(),
            "{e}"
        );
    }
    // One stress value per sample.
    let stress = c.rows("/curves/stress/axial_stress_mpa", "Scalars:scalars");
    assert_eq!(stress.len(), session.samples().len());
    assert!(
        c.rows(
            "/curves/stress/reference/experiment_peak_mpa",
            "Scalars:scalars"
        )
        .len() as u64
            == frames
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_run_stopped_by_ctrl_c_leaves_a_readable_recording() {
    let dir = scratch("ctrlc");
    let rrd = dir.join("cut.rrd");
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-ucs.toml");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_demlab"))
        .arg("run")
        .arg(&spec)
        .args([
            "--spheres",
            "800",
            "--record-every",
            "100",
            "--max-steps",
            "10000000",
        ])
        .arg("--record")
        .arg(&rrd)
        .arg("--csv")
        .arg(dir.join("cut.csv"))
        .arg("--summary")
        .arg(dir.join("cut.json"))
        .env("DEMLAB_CACHE", dir.join("cache"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run is well under way (the CSV has rows), then interrupt it.
    let t0 = std::time::Instant::now();
    loop {
        let rows = std::fs::read_to_string(dir.join("cut.csv"))
            .map(|s| s.lines().count())
            .unwrap_or(0);
        if rows > 40 {
            break;
        }
        assert!(
            t0.elapsed().as_secs() < 120,
            "the run did not get going: {:?}",
            child.try_wait()
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let status = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "an interrupted run exits non-zero");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let c = decode(&rrd);
    let particles = c.rows("/specimen/particles", "Points3D:positions");
    assert!(particles.len() >= 2, "{particles:?}");
    assert!(
        particles.windows(2).all(|w| w[0].0 < w[1].0),
        "{particles:?}"
    );
    let json = std::fs::read_to_string(dir.join("cut.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&json).unwrap();
    // The last frame is at the step the run stopped.
    assert_eq!(
        particles.last().unwrap().0,
        summary["steps"].as_i64().unwrap()
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_recorder_dropped_mid_run_without_finishing_leaves_a_readable_file() {
    // What a panic or a numerical blow-up unwinding through the run loop does: the recorder
    // is dropped, never finished. Drop flushes; the frames logged so far are all there.
    let dir = scratch("drop");
    let path = dir.join("dropped.rrd");
    let mut session = Session::new(
        specimen("cement-bts"),
        &RunOptions {
            spheres: Some(400),
            ..RunOptions::default()
        },
    )
    .unwrap();
    {
        let mut rec = Recorder::create(
            &path,
            &session,
            RecordOptions {
                every: 100,
                ..RecordOptions::default()
            },
        )
        .unwrap();
        for _ in 0..5 {
            rec.update(&session).unwrap();
            session.advance(100).unwrap();
        }
        assert_eq!(rec.frames(), 5);
    }
    let c = decode(&path);
    assert_eq!(c.rows("/specimen/particles", "Points3D:positions").len(), 5);
    assert!(c.statics.contains("/metadata/specimen"));
    std::fs::remove_dir_all(&dir).ok();
}
