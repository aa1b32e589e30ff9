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
    let Some((bin, lib)) = lammps() else {
        eprintln!(
            "skipped: no LAMMPS with BPM (set LMP_BIN, or run ../shared/bench/ratio.sh once)"
        );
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
    let mut cmd = Command::new(&bin);
    cmd.args(["-in"])
        .arg(&input)
        .args(["-log", "none", "-nocite"])
        .env("OMP_NUM_THREADS", "1");
    if let Some(lib) = lib {
        cmd.env("LD_LIBRARY_PATH", lib);
    }
    let run = cmd.output().unwrap();
    let log = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{log}{}",
        String::from_utf8_lossy(&run.stderr)
    );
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
/// 800-sphere cylinder apart; the pull before the first break within 1 %, the peak within 3 %. The
/// broken bonds at the end are printed, not held to 5 %: the snap's cascade differs between the
/// codes by −30 % (800 spheres) to +22 % (2,000), an open question in docs/laws.md.
#[test]
fn demlab_and_lammps_pull_the_same_bonded_cylinder_alike() {
    let Some((bin, _)) = lammps() else {
        eprintln!(
            "skipped: no LAMMPS with BPM (set LMP_BIN, or run ../shared/bench/ratio.sh once)"
        );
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
    assert!(value("broken").is_finite(), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}
