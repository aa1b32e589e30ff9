//! The ParaView files read back by VTK's own reader (Debian's python3-vtk9): the collections
//! index every frame, each file has the points, cells and arrays the run had.
//!
//! Without VTK the test says so and passes, unless `DEMLAB_REQUIRE_VTK` is set (CI sets it).

use demlab::input::Specimen;
use demlab::output::vtk::{VtkEncoding, VtkOptions};
use demlab::output::{OutputOptions, Outputs};
use demlab::session::{Progress, RunOptions, Session};
use std::path::Path;
use std::process::Command;

/// Debian's python (VTK's package installs there), else the first `python3`.
fn python() -> &'static str {
    if Path::new("/usr/bin/python3").exists() {
        "/usr/bin/python3"
    } else {
        "python3"
    }
}

fn vtk_available() -> bool {
    let ok = Command::new(python())
        .args(["-c", "import vtk"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok && std::env::var_os("DEMLAB_REQUIRE_VTK").is_some() {
        panic!(
            "DEMLAB_REQUIRE_VTK is set but `{} -c 'import vtk'` fails",
            python()
        );
    }
    ok
}

fn read_back(dir: &Path, name: &str) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/support/read_vtk.py");
    let out = Command::new(python())
        .arg(script)
        .arg(dir)
        .arg(name)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn paraview_files_read_back_through_vtk_with_the_runs_spheres_bonds_and_cracks() {
    if !vtk_available() {
        eprintln!("VTK's python module is missing: install python3-vtk9 to run this test");
        return;
    }
    for encoding in [VtkEncoding::Binary, VtkEncoding::Ascii] {
        let dir =
            std::env::temp_dir().join(format!("demlab-vtk-{encoding:?}-{}", std::process::id()));
        let spec = Specimen::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("specimens/cement-bts.toml"),
        )
        .unwrap();
        let mut s = Session::new(
            spec,
            &RunOptions {
                spheres: Some(500),
                ..RunOptions::default()
            },
        )
        .unwrap();
        let mut out = Outputs::create(
            OutputOptions {
                vtk: Some(VtkOptions {
                    dir: dir.clone(),
                    every: 4000,
                    encoding,
                }),
                ..OutputOptions::default()
            },
            &s,
        )
        .unwrap();
        out.update(&s).unwrap();
        loop {
            let r = s.advance(out.chunk(&s, 1000)).unwrap();
            out.update(&s).unwrap();
            if r == Progress::Finished {
                break;
            }
        }
        out.finish(&s).unwrap();
        let steps = s.world().step_count();
        let frames_expected = (steps / 4000 + 1 + u64::from(!steps.is_multiple_of(4000))) as usize;
        let v = read_back(&dir, "cement-bts");
        let frames = v["frames"].as_array().unwrap();
        assert_eq!(frames.len(), 6 * frames_expected, "six parts per frame");
        let by_strain = v["collections"]["cement-bts_by_strain.pvd"]
            .as_array()
            .unwrap();
        assert_eq!(by_strain.len(), frames.len());
        let last = |group: &str| {
            frames
                .iter()
                .rev()
                .find(|f| f["group"] == group)
                .unwrap()
                .clone()
        };
        let w = s.world();
        let n = w.particles().len() as u64;
        let spheres = last("spheres");
        assert_eq!(spheres["points"], n);
        assert_eq!(spheres["verts"], n);
        for a in [
            "radius",
            "damage",
            "displacement",
            "velocity",
            "axial_stress_mpa",
            "broken_bonds",
            "fragment",
            "id",
        ] {
            assert_eq!(spheres["point_arrays"][a]["tuples"], n, "{a}");
        }
        assert_eq!(spheres["point_arrays"]["displacement"]["components"], 3);
        assert_eq!(
            spheres["point_arrays"]["radius"]["first"][0]
                .as_f64()
                .unwrap(),
            w.particles().radius[0]
        );
        let p0 = spheres["first_point"].as_array().unwrap();
        assert_eq!(p0[0].as_f64().unwrap(), w.particles().pos[0].x);
        // The file holds the shortest decimal that round-trips; VTK's ASCII parser is not
        // always correctly rounded (one ulp off, seen with VTK 9.1), so allow that much.
        let time = spheres["field"]["TimeValue"].as_f64().unwrap();
        assert!(
            (time - w.time()).abs() <= 2.0 * f64::EPSILON * w.time(),
            "time as field data: {time} vs {}",
            w.time()
        );
        assert_eq!(spheres["field"]["step"].as_f64().unwrap(), steps as f64);

        let bonds = last("bonds");
        assert_eq!(bonds["lines"], w.bonds().len() as u64);
        let (t, sh) = w.bonds().broken_counts();
        assert!(t + sh > 0, "the disc split");
        let cracks = last("cracks");
        assert_eq!(cracks["points"], (t + sh) as u64);
        assert_eq!(cracks["point_arrays"]["normal"]["components"], 3);
        // Each broken bond counted once per sphere: twice in all.
        assert_eq!(
            spheres["point_arrays"]["broken_bonds"]["sum"]
                .as_f64()
                .unwrap(),
            2.0 * (t + sh) as f64
        );
        // State 2 and 3 are the broken bonds; modes 1 and 2 the same split.
        let modes = cracks["point_arrays"]["mode"]["sum"].as_f64().unwrap();
        assert_eq!(modes, (t + 2 * sh) as f64);
        // The crack surfaces: a 12-sided disc a broken bond, its mode per disc.
        let discs = last("crack_discs");
        assert_eq!(discs["polys"], (t + sh) as u64);
        assert_eq!(discs["points"], 12 * (t + sh) as u64);
        assert_eq!(
            discs["cell_arrays"]["mode"]["sum"].as_f64().unwrap(),
            (t + 2 * sh) as f64
        );
        // The acoustic emission: a vertex an event, as the catalogue has them.
        let events = last("events");
        let catalogue = s.ae_events();
        assert!(!catalogue.is_empty(), "the split made events");
        assert_eq!(events["verts"], catalogue.len() as u64);
        assert_eq!(
            events["point_arrays"]["cracks"]["sum"].as_f64().unwrap(),
            catalogue.iter().map(|e| e.cracks as f64).sum::<f64>()
        );
        // The split disc: two halves (and perhaps loose spheres), fragment 0 the largest.
        assert!(spheres["point_arrays"]["fragment"]["max"].as_f64().unwrap() >= 1.0);
        let walls = last("walls");
        assert_eq!(walls["polys"], 2, "two platens");
        std::fs::remove_dir_all(&dir).ok();
    }
}
