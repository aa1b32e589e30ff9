//! `demlab pack --lammps-data`: LAMMPS' own reader takes demlab's packing with its bonds
//! (atom_style bpm/sphere). Needs a LAMMPS with the BPM package: `LMP_BIN`, or the PyPI wheel in
//! the venv `../shared/bench/ratio.sh` and `.ci/run` make; skipped, saying so, where none is.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A LAMMPS binary with BPM, and the library path its wheel needs.
fn lammps() -> Option<(PathBuf, Option<PathBuf>)> {
    if let Some(bin) = std::env::var_os("LMP_BIN") {
        let bin = PathBuf::from(bin);
        let lib = bin.parent().and_then(|b| b.parent()).map(|v| v.join("lib"));
        return bin.exists().then_some((bin, lib));
    }
    let home = std::env::var_os("HOME")?;
    let venv = Path::new(&home).join(".cache/demlab-bench/lammps-bpm");
    let bin = venv.join("bin/lmp");
    bin.exists().then(|| (bin, Some(venv.join("lib"))))
}

/// [`lammps`], or `None` after saying the test is skipped.
fn lammps_or_skip() -> Option<(PathBuf, Option<PathBuf>)> {
    let found = lammps();
    if found.is_none() {
        eprintln!(
            "skipped: no LAMMPS with BPM (set LMP_BIN, or run ../shared/bench/ratio.sh once)"
        );
    }
    found
}

/// Run LAMMPS on `input` (one thread, no log file); its screen output, the run having succeeded.
fn run_lammps(bin: &Path, lib: Option<PathBuf>, input: &Path) -> String {
    let mut cmd = Command::new(bin);
    cmd.arg("-in")
        .arg(input)
        .args(["-log", "none", "-nocite"])
        .env("OMP_NUM_THREADS", "1");
    if let Some(lib) = lib {
        cmd.env("LD_LIBRARY_PATH", lib);
    }
    let run = cmd.output().unwrap();
    let log = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(
        run.status.success(),
        "{log}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    log
}

#[test]
fn lammps_reads_the_packing_and_its_bonds() {
    let dir = std::env::temp_dir().join(format!("demlab-lammps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let data = dir.join("ucs.data");
    let out = Command::new(env!("CARGO_BIN_EXE_demlab"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "pack",
            "specimens/cement-ucs.toml",
            "--spheres",
            "500",
            "--lammps-data",
        ])
        .arg(&data)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bonds: usize = stdout
        .lines()
        .find_map(|l| l.split(" atoms, ").nth(1))
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("the bond count is printed");
    let text = std::fs::read_to_string(&data).unwrap();
    assert!(text.contains("500 atoms") && text.contains(&format!("{bonds} bonds")));
    let Some((bin, lib)) = lammps_or_skip() else {
        std::fs::remove_dir_all(&dir).ok();
        return;
    };
    let input = dir.join("read.lmp");
    std::fs::write(
        &input,
        format!(
            "units si\natom_style bpm/sphere\nboundary f f f\n\
             special_bonds lj 0.0 1.0 1.0 coul 1.0 1.0 1.0\nnewton on off\ncomm_modify vel yes\n\
             read_data {} extra/special/per/atom 50\n\
             bond_style bpm/rotational break no smooth no\n\
             bond_coeff 1 1e6 1e5 1e3 1e3 1e10 1e10 1e10 1e10 0 0 0 0\n\
             pair_style zero 0.01\npair_coeff * *\nfix 1 all nve/bpm/sphere\n\
             compute nb all nbond/atom\ncompute tb all reduce sum c_nb\n\
             thermo_style custom step atoms c_tb\nrun 0\n",
            data.display()
        ),
    )
    .unwrap();
    let log = run_lammps(&bin, lib, &input);
    // The thermo line of step 0: 500 atoms, each bond counted at both its atoms.
    let row: Vec<&str> = log
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("Step"))
        .nth(1)
        .expect("a thermo row")
        .split_whitespace()
        .collect();
    assert_eq!(row[1], "500", "{log}");
    assert_eq!(row[2].parse::<f64>().unwrap() as usize, 2 * bonds, "{log}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `tools/lammps-crosscheck`: demlab's `bpm-rotational` and LAMMPS' `bpm/rotational` pull the same
/// 800-sphere cylinder apart and push it together; the load before the first break within 1 %, the
/// peak within 3 %, the broken bonds where the load has halved within 5 % (measured: 0.10 %,
/// −0.02 %, −0.78 %; docs/laws.md).
#[test]
fn demlab_and_lammps_pull_the_same_bonded_cylinder_alike() {
    let Some((bin, _)) = lammps_or_skip() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("demlab-crosscheck-{}", std::process::id()));
    let run = Command::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tools/lammps-crosscheck/run.sh"
    ))
    .env("LMP_BIN", &bin)
    .env("DEMLAB", env!("CARGO_BIN_EXE_demlab"))
    .env("SPHERES", "800")
    .env("OUT", &dir)
    .output()
    .unwrap();
    let out = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let line = out
        .lines()
        .find(|l| l.starts_with("crosscheck: "))
        .expect("the crosscheck line");
    // crosscheck: elastic X % peak Y % broken Z %
    let words: Vec<&str> = line.split_whitespace().collect();
    let value = |name: &str| -> f64 {
        let k = words.iter().position(|w| *w == name).unwrap();
        words[k + 1].parse().unwrap()
    };
    assert!(value("elastic") < 1.0, "{out}");
    assert!(value("peak").abs() < 3.0, "{out}");
    assert!(value("broken").abs() < 5.0, "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The same five bonded spheres in demlab and LAMMPS, displaced and turned off their rest state and
/// let go (no loading, no breakage, every spring and dashpot of `bpm-rotational` working): after
/// 3,000 steps the positions, spins and orientations agree. The two codes start alike: demlab's
/// half-step velocities from rest are a·Δt, so LAMMPS' full-step ones are set to a·Δt/2.
#[test]
fn five_spheres_move_alike_in_demlab_and_lammps() {
    use demlab::model::BondLaw;
    use demlab::model::laws::bpm_rotational::{AfterBreak, BpmRotational};
    use demlab::solver::{Particles, SolverSettings, World};
    use glam::{DQuat, DVec3};
    let Some((bin, lib)) = lammps_or_skip() else {
        return;
    };
    let r = 1e-3;
    let rest = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(2.0 * r, 0.0, 0.0),
        DVec3::new(r, 1.7 * r, 0.0),
        DVec3::new(r, 0.6 * r, 1.65 * r),
        DVec3::new(3.0 * r, 1.7 * r, 0.3 * r),
    ];
    let radius = vec![r, 0.9 * r, 1.05 * r, r, 0.95 * r];
    let density = 1700.0;
    let law = BpmRotational {
        kr: 5.9e6,
        ks: 2.46e6,
        kt: 1.23,
        kb: 1.48,
        fcr: 1e30,
        fcs: 1e30,
        tct: 1e30,
        tcb: 1e30,
        gnorm: 0.9,
        gslide: 0.1,
        groll: 2e-7,
        gtwist: 2e-7,
        smooth: true,
        normalize: false,
        breaks: true,
        after_break: AfterBreak::None,
        from_material: false,
    };
    let settings = SolverSettings {
        global_damping_translation: 0.0,
        global_damping_rotation: 0.0,
        interaction_range: 0.2,
        ..SolverSettings::default()
    };
    let n = rest.len();
    let particles = Particles::new(rest.clone(), radius.clone(), vec![false; n], density);
    let contact = *demlab::input::default_specimen().law();
    let mut world = World::new(particles, contact, settings);
    world.set_bond_law(BondLaw::BpmRotational(law));
    let pairs: Vec<(u32, u32)> = world.bond_pairs().iter().map(|[i, j]| (i, j)).collect();
    assert!(pairs.len() >= 6, "{} bonds", pairs.len());
    // Displacements of a few per cent of the stretch to failure and turns of a few degrees.
    let shift = [
        DVec3::new(1e-6, -2e-6, 0.5e-6),
        DVec3::new(-1.5e-6, 0.5e-6, 1e-6),
        DVec3::new(0.0, 1e-6, -1e-6),
        DVec3::new(2e-6, 0.0, 1e-6),
        DVec3::new(-1e-6, -1e-6, 0.0),
    ];
    let turn: [(DVec3, f64); 5] = [
        (DVec3::new(1.0, 0.0, 0.0), 2.0),
        (DVec3::new(0.0, 1.0, 1.0), -3.0),
        (DVec3::new(1.0, 1.0, 0.0), 1.5),
        (DVec3::new(0.0, 0.0, 1.0), 4.0),
        (DVec3::new(1.0, -1.0, 1.0), -2.5),
    ];
    let dt = 2e-8;
    let steps = 3000;
    {
        let p = world.particles_mut();
        for k in 0..n {
            p.pos[k] += shift[k];
            p.orientation[k] =
                DQuat::from_axis_angle(turn[k].0.normalize(), turn[k].1.to_radians());
        }
    }
    world.set_dt(dt);
    for _ in 0..steps {
        world.step().unwrap();
    }
    // demlab keeps the spins at half steps, LAMMPS' dump holds them at the full step: ω^n is
    // the mean of ω^{n−½} and ω^{n+½} (velocity Verlet and central differences alike).
    let (pos, orientation, spin_before) = {
        let p = world.particles();
        (p.pos.clone(), p.orientation.clone(), p.omega.clone())
    };
    world.step().unwrap();
    let omega: Vec<DVec3> = spin_before
        .iter()
        .zip(&world.particles().omega)
        .map(|(a, b)| 0.5 * (*a + *b))
        .collect();

    let dir = std::env::temp_dir().join(format!("demlab-five-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let data = dir.join("five.data");
    std::fs::write(
        &data,
        demlab::output::lammps::data_file("five spheres", &rest, &radius, density, &pairs),
    )
    .unwrap();
    let mut input = format!(
        "units si\natom_style bpm/sphere\nboundary f f f\n\
         special_bonds lj 0.0 1.0 1.0 coul 1.0 1.0 1.0\nnewton on off\ncomm_modify vel yes\n\
         read_data {}\nbond_style bpm/rotational\n\
         bond_coeff 1 {} {} {} {} 1e30 1e30 1e30 1e30 {} {} {} {}\n\
         pair_style zero 0.005\npair_coeff * *\nfix 1 all nve/bpm/sphere\ntimestep {dt:e}\n\
         compute q all property/atom quatw quati quatj quatk\n\
         compute tq all property/atom tqx tqy tqz\nrun 0\n",
        data.display(),
        law.kr,
        law.ks,
        law.kt,
        law.kb,
        law.gnorm,
        law.gslide,
        law.groll,
        law.gtwist
    );
    for k in 0..n {
        let x = rest[k] + shift[k];
        let (axis, deg) = (turn[k].0.normalize(), turn[k].1);
        input += &format!(
            "set atom {} x {:e} y {:e} z {:e}\nset atom {} quat {:e} {:e} {:e} {:e}\n",
            k + 1,
            x.x,
            x.y,
            x.z,
            k + 1,
            axis.x,
            axis.y,
            axis.z,
            deg
        );
    }
    input += "run 0\n\
        variable vx atom 0.5*dt*fx/mass\nvariable vy atom 0.5*dt*fy/mass\nvariable vz atom 0.5*dt*fz/mass\n\
        variable wx atom 0.5*dt*c_tq[1]/(0.4*mass*radius*radius)\n\
        variable wy atom 0.5*dt*c_tq[2]/(0.4*mass*radius*radius)\n\
        variable wz atom 0.5*dt*c_tq[3]/(0.4*mass*radius*radius)\n\
        velocity all set v_vx v_vy v_vz\nset group all omega v_wx v_wy v_wz\n";
    input += &format!(
        "run {steps}\nwrite_dump all custom {} id x y z omegax omegay omegaz c_q[1] c_q[2] c_q[3] c_q[4] \
         modify format float %.17g sort id\n",
        dir.join("end.dump").display()
    );
    std::fs::write(dir.join("five.lmp"), input).unwrap();
    run_lammps(&bin, lib, &dir.join("five.lmp"));
    let dump = std::fs::read_to_string(dir.join("end.dump")).unwrap();
    let rows: Vec<Vec<f64>> = dump
        .lines()
        .skip_while(|l| !l.starts_with("ITEM: ATOMS"))
        .skip(1)
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), n);
    let (mut dx, mut dw, mut dq, mut moved, mut spin) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (k, row) in rows.iter().enumerate() {
        let x = DVec3::new(row[1], row[2], row[3]);
        let w = DVec3::new(row[4], row[5], row[6]);
        let q = DQuat::from_xyzw(row[8], row[9], row[10], row[7]);
        dx = dx.max((pos[k] - x).length());
        moved = moved.max((x - rest[k]).length());
        dw = dw.max((omega[k] - w).length());
        spin = spin.max(w.length());
        dq = dq.max(orientation[k].dot(q).abs().min(1.0).acos() * 2.0);
    }
    println!(
        "five spheres after {steps} steps: position {:.3e} of a displacement {:.3e} m, spin {:.3e} \
         of {:.3e} rad/s, orientation {:.3e} rad",
        dx, moved, dw, spin, dq
    );
    // Measured: 1.2e-11 m of 5.6e-6 m, 3.3e-2 of 2,045 rad/s, orientations to the dump's digits
    // (exact exponential map here, Richardson iteration there: second order apart).
    assert!(
        dx < 1e-4 * moved,
        "positions differ by {dx:e} m (moved {moved:e})"
    );
    assert!(
        dw < 1e-3 * spin,
        "spins differ by {dw:e} rad/s (largest {spin:e})"
    );
    assert!(dq < 1e-6, "orientations differ by {dq:e} rad");
    std::fs::remove_dir_all(&dir).ok();
}

/// A sudden small stretch of one end of the cross-check's 800-sphere cylinder (glued ends, the
/// bonds elastic) reaches the other end at the same step in demlab and LAMMPS: the elastic wave
/// through the same bonds, masses and time loop (measured: step 239 in both; a bar wave of E0
/// would take 344).
#[test]
fn a_sudden_stretch_reaches_the_far_end_at_the_same_step() {
    use demlab::input::Specimen;
    use demlab::model::wall::PlatenShape;
    use demlab::solver::{Hold, Particles, PlaneWall, World};
    use glam::DVec3;
    let Some((bin, lib)) = lammps_or_skip() else {
        return;
    };
    let spec = Specimen::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tools/lammps-crosscheck/tension.toml"
    )))
    .unwrap();
    let packing = demlab::packing::pack(&spec.pack_request(Some(800), None)).unwrap();
    let (pos, radius) = (packing.pos.clone(), packing.radius.clone());
    let particles = Particles::new(packing.pos, packing.radius, packing.skin, spec.density());
    let mut world = World::new(particles, *spec.law(), *spec.settings());
    let demlab::model::BondLaw::BpmRotational(law) = *spec.bond_law() else {
        panic!("tension.toml is the bpm-rotational cross-check")
    };
    // Elastic in both codes: LAMMPS takes `break no` only with `smooth no`.
    let law = demlab::model::laws::bpm_rotational::BpmRotational {
        breaks: false,
        smooth: false,
        ..law
    };
    world.set_bond_law(demlab::model::BondLaw::BpmRotational(law));
    let lo = (0..pos.len())
        .map(|i| pos[i].z - radius[i])
        .fold(f64::INFINITY, f64::min);
    let hi = (0..pos.len())
        .map(|i| pos[i].z + radius[i])
        .fold(f64::NEG_INFINITY, f64::max);
    let plane = |z: f64, normal: DVec3| PlaneWall {
        point: DVec3::new(0.0, 0.0, z),
        normal,
        velocity: DVec3::ZERO,
        friction: 0.3,
        shape: PlatenShape::Flat,
    };
    world
        .boundary_mut()
        .set_platens(vec![plane(lo, DVec3::Z), plane(hi, -DVec3::Z)]);
    let held = (0..pos.len())
        .map(|i| {
            if pos[i].z - lo <= 2.0 * radius[i] {
                Hold::GluedBottom
            } else if hi - pos[i].z <= 2.0 * radius[i] {
                Hold::GluedTop
            } else {
                Hold::Free
            }
        })
        .collect();
    world.boundary_mut().set_held(held, DVec3::Z);
    let dt = world.dt();
    // The top layer jumps by 10 nm in the first step (0.2 % of the bonds' stretch to failure).
    let jump = 1e-8;
    let steps = 600;
    let mut bottom = Vec::with_capacity(steps);
    for k in 0..steps {
        let v = if k == 0 { jump / dt } else { 0.0 };
        world
            .boundary_mut()
            .set_platen_velocity(1, DVec3::new(0.0, 0.0, v));
        world.step().unwrap();
        bottom.push(world.reactions().plane_force[0].z);
    }

    let dir = std::env::temp_dir().join(format!("demlab-wave-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let pairs: Vec<(u32, u32)> = world.bond_pairs().iter().map(|[i, j]| (i, j)).collect();
    std::fs::write(
        dir.join("wave.data"),
        demlab::output::lammps::data_file("wave", &pos, &radius, spec.density(), &pairs),
    )
    .unwrap();
    // LAMMPS: the top displaced before step 1 (demlab moves it during step 1), then both ends
    // held (`fix move` defined after the jump: it holds the atoms where it finds them); the
    // bottom's force every step. LAMMPS' forces at rest are not zero but ~1e-3 N over the end
    // (its reference vector is stored as a unit vector and a length, so acos(r0·rb/…) of a bond at
    // rest is √ε, not 0): the arrival is read at 5 % of the largest force, far above it.
    let input = format!(
        "units si\natom_style bpm/sphere\nboundary f f f\n\
         special_bonds lj 0.0 1.0 1.0 coul 1.0 1.0 1.0\nnewton on off\ncomm_modify vel yes\n\
         read_data {data}\nbond_style bpm/rotational break no smooth no\n\
         bond_coeff 1 {} {} {} {} {} {} {} {} {} {} {} {}\n\
         pair_style zero 0.005\npair_coeff * *\n\
         variable isbot atom \"z - ({lo:e}) <= 2.0*radius\"\nvariable istop atom \"({hi:e}) - z <= 2.0*radius\"\n\
         group bottom variable isbot\ngroup top variable istop\ngroup ends union bottom top\n\
         group mobile subtract all ends\nfix 1 mobile nve/bpm/sphere\ntimestep {dt:e}\nrun 0\n\
         displace_atoms top move 0.0 0.0 {jump:e} units box\n\
         fix hold ends move linear 0.0 0.0 0.0\n\
         variable fb equal fcm(bottom,z)\nthermo_style custom step v_fb\n\
         thermo_modify norm no format float %.17g\nthermo 1\nrun {}\n",
        law.kr,
        law.ks,
        law.kt,
        law.kb,
        law.fcr,
        law.fcs,
        law.tct,
        law.tcb,
        law.gnorm,
        law.gslide,
        law.groll,
        law.gtwist,
        steps - 1,
        data = dir.join("wave.data").display(),
    );
    std::fs::write(dir.join("wave.lmp"), input).unwrap();
    let log = run_lammps(&bin, lib, &dir.join("wave.lmp"));
    // The last run's thermo rows: LAMMPS' row k holds the forces after k steps from the jump,
    // demlab's sample k those of its step k + 1 (the jump made in its first step).
    let rows: Vec<f64> = log
        .split("Step")
        .last()
        .unwrap()
        .lines()
        .skip(1)
        .map_while(|l| {
            let c: Vec<&str> = l.split_whitespace().collect();
            (c.len() == 2).then(|| c[1].parse::<f64>().ok()).flatten()
        })
        .collect();
    assert!(rows.len() >= steps - 1, "{} LAMMPS rows", rows.len());
    let arrival = |f: &[f64]| {
        let largest = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        f.iter().position(|v| v.abs() > 0.05 * largest).unwrap()
    };
    let (ours, theirs) = (arrival(&bottom), arrival(&rows));
    let transit = (hi - lo) / (spec.law().young_modulus / spec.density()).sqrt() / dt;
    println!(
        "the stretch reaches the far end after {ours} steps in demlab, {theirs} in LAMMPS \
         (a bar wave of E0 would take {transit:.0})"
    );
    assert!(
        (ours as i64 - theirs as i64).abs() <= 2,
        "demlab {ours} against LAMMPS {theirs} steps"
    );
    std::fs::remove_dir_all(&dir).ok();
}
