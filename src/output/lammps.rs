//! A packing and its bonds as a LAMMPS data file (`atom_style bpm/sphere`), so LAMMPS' BPM
//! package — and LIGGGHTS or OVITO, which read LAMMPS data files — take demlab's specimens:
//! `demlab pack FILE --lammps-data OUT`. SI units (LAMMPS' `units si`): metres, kg/m³.

use glam::DVec3;
use std::fmt::Write;

/// The data file of spheres (`pos`, `radius`) of `density` [kg/m³] bonded as `pairs` (0-based
/// sphere indices; the file's atom IDs are 1-based), one atom type and one bond type, the box
/// the spheres' extent and a diameter round it. `title` is the file's first line.
pub fn data_file(
    title: &str,
    pos: &[DVec3],
    radius: &[f64],
    density: f64,
    pairs: &[(u32, u32)],
) -> String {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let mut largest: f64 = 0.0;
    for (x, r) in pos.iter().zip(radius) {
        lo = lo.min(*x - DVec3::splat(*r));
        hi = hi.max(*x + DVec3::splat(*r));
        largest = largest.max(2.0 * r);
    }
    if pos.is_empty() {
        (lo, hi) = (DVec3::ZERO, DVec3::ONE);
    }
    let (lo, hi) = (lo - DVec3::splat(largest), hi + DVec3::splat(largest));
    let mut s = String::new();
    // The title line may hold anything but a newline.
    let _ = writeln!(s, "{}", title.replace('\n', " "));
    let _ = writeln!(s);
    let _ = writeln!(s, "{} atoms", pos.len());
    let _ = writeln!(s, "{} bonds", pairs.len());
    let _ = writeln!(s, "1 atom types");
    let _ = writeln!(s, "1 bond types");
    let _ = writeln!(s);
    let _ = writeln!(s, "{:e} {:e} xlo xhi", lo.x, hi.x);
    let _ = writeln!(s, "{:e} {:e} ylo yhi", lo.y, hi.y);
    let _ = writeln!(s, "{:e} {:e} zlo zhi", lo.z, hi.z);
    let _ = writeln!(s);
    // bpm/sphere: atom-ID molecule-ID atom-type diameter density x y z (full precision: a
    // bond's reference length is its initial distance, which LAMMPS takes from these).
    let _ = writeln!(s, "Atoms # bpm/sphere");
    let _ = writeln!(s);
    for (k, (x, r)) in pos.iter().zip(radius).enumerate() {
        let _ = writeln!(
            s,
            "{} 1 1 {:e} {:e} {:e} {:e} {:e}",
            k + 1,
            2.0 * r,
            density,
            x.x,
            x.y,
            x.z
        );
    }
    if !pairs.is_empty() {
        let _ = writeln!(s);
        let _ = writeln!(s, "Bonds");
        let _ = writeln!(s);
        for (k, &(i, j)) in pairs.iter().enumerate() {
            let _ = writeln!(s, "{} 1 {} {}", k + 1, i + 1, j + 1);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_data_file_holds_the_spheres_their_bonds_and_a_box_round_them() {
        let pos = [
            DVec3::ZERO,
            DVec3::new(2e-3, 0.0, 0.0),
            DVec3::new(1e-3, 1.5e-3, 0.0),
        ];
        let radius = [1e-3, 1e-3, 0.5e-3];
        let text = data_file("demo\nline", &pos, &radius, 1700.0, &[(0, 1), (1, 2)]);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "demo line");
        assert!(lines.contains(&"3 atoms") && lines.contains(&"2 bonds"));
        let atoms = lines.iter().position(|l| l.starts_with("Atoms")).unwrap();
        let first: Vec<f64> = lines[atoms + 2]
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        // ID 1, molecule 1, type 1, diameter 2 mm, 1700 kg/m³, at the origin.
        assert_eq!(first, vec![1.0, 1.0, 1.0, 2e-3, 1700.0, 0.0, 0.0, 0.0]);
        // Positions round-trip exactly.
        let third: Vec<f64> = lines[atoms + 4]
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(third[6], 1.5e-3);
        let bonds = lines.iter().position(|l| *l == "Bonds").unwrap();
        assert_eq!(lines[bonds + 2], "1 1 1 2");
        assert_eq!(lines[bonds + 3], "2 1 2 3");
        // The box holds every sphere with a diameter to spare.
        let x: Vec<f64> = lines
            .iter()
            .find(|l| l.ends_with("xlo xhi"))
            .unwrap()
            .split_whitespace()
            .take(2)
            .map(|v| v.parse().unwrap())
            .collect();
        assert!(x[0] <= -3e-3 && x[1] >= 5e-3, "{x:?}");
    }
}
