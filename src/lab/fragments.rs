//! The fragments at the end of a test: the pieces the intact bonds still hold together
//! (connected components of the bond graph, by union–find with path halving and union by
//! size), their masses and the passing curve a crushing study plots.

use crate::model::BondStatus;

/// The fragments of a specimen, largest first.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fragments {
    /// Each sphere's fragment (0 the largest by mass).
    pub of_sphere: Vec<u32>,
    /// Each fragment's mass [kg] and spheres, largest first.
    pub mass: Vec<f64>,
    pub spheres: Vec<usize>,
}

impl Fragments {
    pub fn count(&self) -> usize {
        self.mass.len()
    }

    /// The largest fragment's share of the specimen's mass.
    pub fn largest_share(&self) -> Option<f64> {
        let total: f64 = self.mass.iter().sum();
        (total > 0.0).then(|| self.mass[0] / total)
    }
}

/// The fragments of `n` spheres of masses `mass` held by the bonds `pairs` whose `status` is
/// intact. Fragments of equal mass keep the order of their first sphere.
pub fn fragments(
    mass: &[f64],
    pairs: &[[u32; 2]],
    status: impl Fn(usize) -> BondStatus,
) -> Fragments {
    let n = mass.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    let mut size = vec![1u32; n];
    let find = |parent: &mut Vec<u32>, mut x: u32| {
        while parent[x as usize] != x {
            let up = parent[parent[x as usize] as usize];
            parent[x as usize] = up;
            x = up;
        }
        x
    };
    for (b, &[i, j]) in pairs.iter().enumerate() {
        if status(b) != BondStatus::Intact {
            continue;
        }
        let (a, c) = (find(&mut parent, i), find(&mut parent, j));
        if a == c {
            continue;
        }
        let (big, small) = if size[a as usize] >= size[c as usize] {
            (a, c)
        } else {
            (c, a)
        };
        parent[small as usize] = big;
        size[big as usize] += size[small as usize];
    }
    // Roots in the order of their first sphere, then by mass (stable: ties keep that order).
    let mut root_index = vec![u32::MAX; n];
    let mut roots: Vec<(u32, f64, usize)> = Vec::new();
    let mut of_root = vec![0u32; n];
    for s in 0..n {
        let r = find(&mut parent, s as u32) as usize;
        if root_index[r] == u32::MAX {
            root_index[r] = roots.len() as u32;
            roots.push((r as u32, 0.0, 0));
        }
        let k = root_index[r] as usize;
        roots[k].1 += mass[s];
        roots[k].2 += 1;
        of_root[s] = k as u32;
    }
    let mut order: Vec<usize> = (0..roots.len()).collect();
    order.sort_by(|&a, &b| roots[b].1.total_cmp(&roots[a].1));
    let mut rank = vec![0u32; roots.len()];
    for (k, &o) in order.iter().enumerate() {
        rank[o] = k as u32;
    }
    Fragments {
        of_sphere: of_root.iter().map(|&k| rank[k as usize]).collect(),
        mass: order.iter().map(|&o| roots[o].1).collect(),
        spheres: order.iter().map(|&o| roots[o].2).collect(),
    }
}

/// The passing curve: for each fragment from the smallest, its equivalent diameter (of a
/// sphere of its mass at `density`) [m] and the share of the mass in fragments of that size or
/// smaller.
pub fn passing_curve(f: &Fragments, density: f64) -> Vec<(f64, f64)> {
    let total: f64 = f.mass.iter().sum();
    let mut passed = 0.0;
    f.mass
        .iter()
        .rev()
        .map(|&m| {
            passed += m;
            let d = (6.0 * m / (std::f64::consts::PI * density)).cbrt();
            (d, if total > 0.0 { passed / total } else { 0.0 })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_intact_bonds_hold_the_fragments_together() {
        // Spheres 0–1–2 bonded, 3–4 bonded, 5 alone; the bond 2–3 broken.
        let mass = [1.0, 1.0, 1.0, 2.0, 2.0, 0.5];
        let pairs = [[0, 1], [1, 2], [2, 3], [3, 4]];
        let status = |b: usize| {
            if b == 2 {
                BondStatus::BrokenTension
            } else {
                BondStatus::Intact
            }
        };
        let f = fragments(&mass, &pairs, status);
        assert_eq!(f.count(), 3);
        // The pair 3–4 (4 kg) is the largest, then 0–1–2 (3 kg), then 5.
        assert_eq!(f.mass, vec![4.0, 3.0, 0.5]);
        assert_eq!(f.spheres, vec![2, 3, 1]);
        assert_eq!(f.of_sphere, vec![1, 1, 1, 0, 0, 2]);
        assert!((f.largest_share().unwrap() - 4.0 / 7.5).abs() < 1e-12);
        // Everything intact: one piece.
        let whole = fragments(&mass[..5], &pairs, |_| BondStatus::Intact);
        assert_eq!(whole.count(), 1);
        assert_eq!(whole.largest_share(), Some(1.0));
    }

    #[test]
    fn the_passing_curve_rises_to_the_whole_mass() {
        let f = Fragments {
            of_sphere: vec![],
            mass: vec![3.0, 1.0],
            spheres: vec![3, 1],
        };
        let c = passing_curve(&f, 1.0);
        assert!((c[0].1 - 0.25).abs() < 1e-12 && (c[1].1 - 1.0).abs() < 1e-12);
        assert!(c[0].0 < c[1].0);
        assert!((c[0].0 - (6.0 / std::f64::consts::PI).cbrt()).abs() < 1e-12);
    }
}
