//! The fragments at the end of a test: the pieces the intact bonds still hold together
//! (connected components of the bond graph, by union–find with path halving and union by
//! rank), their masses and the passing curve a crushing study plots.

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

/// The fragments of `n` spheres of masses `mass` held by the intact bonds `intact` (their
/// pairs). Fragments of equal mass keep the order of their first sphere.
pub fn fragments(mass: &[f64], intact: impl IntoIterator<Item = [u32; 2]>) -> Fragments {
    let n = mass.len();
    assert!(
        n < MARK as usize,
        "{n} spheres: the fragments mark roots in a u32's top bit"
    );
    let mut parent: Vec<u32> = (0..n as u32).collect();
    // Union by rank (a tree's height bound, at most log₂ n: a byte): the components, and so
    // every figure below, do not depend on which sphere becomes a root.
    let mut rank = vec![0u8; n];
    let find = |parent: &mut Vec<u32>, mut x: u32| {
        while parent[x as usize] != x {
            let up = parent[parent[x as usize] as usize];
            parent[x as usize] = up;
            x = up;
        }
        x
    };
    for [i, j] in intact {
        let (a, c) = (find(&mut parent, i), find(&mut parent, j));
        if a == c {
            continue;
        }
        let (high, low) = if rank[a as usize] >= rank[c as usize] {
            (a, c)
        } else {
            (c, a)
        };
        parent[low as usize] = high;
        if rank[high as usize] == rank[low as usize] {
            rank[high as usize] += 1;
        }
    }
    drop(rank);
    // Roots in the order of their first sphere, then by mass (stable: ties keep that order).
    // Every sphere's root first (a root's entry is itself, so the entries set stay set); then,
    // in sphere order, a root met for the first time takes the next fragment number, marked,
    // in its own entry, and every sphere's entry becomes its fragment's marked number (a
    // sphere's entry is read at its own turn alone, a root's by the spheres after it until
    // it is marked). 5 B a sphere in all (five arrays of 4 B before: 20 MB at 10⁶ spheres,
    // rank 0's peak at the end of a distributed run).
    for s in 0..n {
        parent[s] = find(&mut parent, s as u32);
    }
    let mut roots: Vec<(f64, usize)> = Vec::new();
    for s in 0..n {
        let r = parent[s];
        let k = if r & MARK != 0 {
            // A root already numbered (met before through a sphere of its fragment).
            r & !MARK
        } else if parent[r as usize] & MARK != 0 {
            parent[r as usize] & !MARK
        } else {
            let k = roots.len() as u32;
            roots.push((0.0, 0));
            parent[r as usize] = k | MARK;
            k
        };
        roots[k as usize].0 += mass[s];
        roots[k as usize].1 += 1;
        parent[s] = k | MARK;
    }
    let mut order: Vec<usize> = (0..roots.len()).collect();
    order.sort_by(|&a, &b| roots[b].0.total_cmp(&roots[a].0));
    let mut by_mass = vec![0u32; roots.len()];
    for (k, &o) in order.iter().enumerate() {
        by_mass[o] = k as u32;
    }
    for f in &mut parent {
        *f = by_mass[(*f & !MARK) as usize];
    }
    Fragments {
        of_sphere: parent,
        mass: order.iter().map(|&o| roots[o].0).collect(),
        spheres: order.iter().map(|&o| roots[o].1).collect(),
    }
}

/// The top bit of a sphere's entry once it holds a fragment's number, not a sphere.
const MARK: u32 = 1 << 31;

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
        let intact = pairs.iter().enumerate().filter(|&(b, _)| b != 2);
        let f = fragments(&mass, intact.map(|(_, &pair)| pair));
        assert_eq!(f.count(), 3);
        // The pair 3–4 (4 kg) is the largest, then 0–1–2 (3 kg), then 5.
        assert_eq!(f.mass, vec![4.0, 3.0, 0.5]);
        assert_eq!(f.spheres, vec![2, 3, 1]);
        assert_eq!(f.of_sphere, vec![1, 1, 1, 0, 0, 2]);
        assert!((f.largest_share().unwrap() - 4.0 / 7.5).abs() < 1e-12);
        // Everything intact: one piece.
        let whole = fragments(&mass[..5], pairs.iter().copied());
        assert_eq!(whole.count(), 1);
        assert_eq!(whole.largest_share(), Some(1.0));
    }

    #[test]
    fn the_fragments_are_the_graphs_components_labelled_by_a_walk() {
        // 500 spheres, 400 bonds between pseudo-random pairs, a fifth of them broken: each
        // sphere's fragment against a walk that labels the components in order of their first
        // sphere (masses all distinct, so the order by mass is the masses').
        let n = 500;
        let mass: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 1e-3).collect();
        let mut pairs: Vec<[u32; 2]> = (0..400u64)
            .map(|k| {
                let (a, b) = ((k * 7919) % n as u64, (k * 104_729 + 13) % n as u64);
                [a.min(b) as u32, a.max(b) as u32]
            })
            .filter(|[a, b]| a != b)
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        let intact = |k: usize| !k.is_multiple_of(5);
        let kept = pairs.iter().enumerate().filter(|&(k, _)| intact(k));
        let f = fragments(&mass, kept.map(|(_, &pair)| pair));
        let mut label = vec![usize::MAX; n];
        let mut components: Vec<(f64, usize)> = Vec::new();
        for s in 0..n {
            if label[s] != usize::MAX {
                continue;
            }
            let c = components.len();
            components.push((0.0, 0));
            let mut stack = vec![s];
            label[s] = c;
            while let Some(x) = stack.pop() {
                for (k, &[a, b]) in pairs.iter().enumerate() {
                    let other = if a as usize == x {
                        b
                    } else if b as usize == x {
                        a
                    } else {
                        continue;
                    };
                    if intact(k) && label[other as usize] == usize::MAX {
                        label[other as usize] = c;
                        stack.push(other as usize);
                    }
                }
            }
        }
        for s in 0..n {
            components[label[s]].0 += mass[s];
            components[label[s]].1 += 1;
        }
        let mut order: Vec<usize> = (0..components.len()).collect();
        order.sort_by(|&a, &b| components[b].0.total_cmp(&components[a].0));
        assert_eq!(f.count(), components.len());
        for (k, &o) in order.iter().enumerate() {
            assert_eq!((f.mass[k], f.spheres[k]), components[o], "fragment {k}");
        }
        for s in 0..n {
            assert_eq!(order[f.of_sphere[s] as usize], label[s], "sphere {s}");
        }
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
