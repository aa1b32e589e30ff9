//! The uniform-strain (affine, Voigt) estimate of a bonded packing: every bond follows the
//! specimen's strain exactly, `u_n = d0·n·ε·n` and `Δu_s = d0·(Δε·n − (n·Δε·n)·n)`, and the
//! packing's stress is the bonds' Love sum `σ = (1/V)·Σ (F_n·n + F_s) ⊗ d0·n`.
//!
//! Why it is useful: with Eq. 21's stiffness K_n0 = Ā·E0/d0 a bond's stress F/Ā is a function
//! of its strain u/d0 alone (every limit of the law is a stress), so the affine response of a
//! packing with an isotropic bond fabric depends on one number of the packing, the bond
//! density `c = Σ Ā·d0 / V`, and on the law. It is the bonds' response with no particle
//! relaxing to a lower energy (stiffer than any relaxed packing of that density for an elastic
//! law); the rig's platens and walls, which a small specimen leans on, are not in it. Where a
//! test's measured stress sits near it the law with the file's parameters, not demlab's
//! packing, sets the number; where it sits far below, the packing's relaxation does.
//!
//! Closed forms (elastic, isotropic fabric, λ = K_s/K_n of Eq. 36): Lamé constants
//! `λ_L = c·E0·(1 − λ)/15` and `μ = c·E0·(2 + 3λ)/30`, so `E = c·E0·(2 + 3λ)/(3·(4 + λ))`,
//! `ν = (1 − λ)/(4 + λ)` and, in uniaxial strain, `K0 = σ_lat/σ_ax = ν/(1 − ν)`. The tests pin
//! the network against them.
//!
//! Conventions: internally tension positive (the law's); the drivers report compression
//! positive (the lab's, [`crate::lab`]).

use crate::model::{BondGeom, BondKinematics, BondState, LawParams, bond_law};
use crate::solver::World;
use glam::{DMat3, DVec3};
use std::f64::consts::PI;

/// An isotropic bond fabric under a homogeneous strain, each direction a bond of unit length
/// and area (forces are then stresses, displacements strains).
#[derive(Clone, Debug)]
pub struct AffineNetwork {
    law: LawParams,
    /// Unit bond: d0 = 1, Ā = 1, K_n0 = E0 (the law's limits are stresses).
    geom: BondGeom,
    directions: Vec<DVec3>,
    states: Vec<BondState>,
    /// Scratch for a trial step (reused: no allocation per increment).
    trial: Vec<BondState>,
    /// The specimen's strain, tension positive.
    strain: DMat3,
    /// c = Σ Ā·d0 / V.
    bond_density: f64,
}

/// One point of an affine test, compression positive.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct AffinePoint {
    pub axial_strain: f64,
    /// Radial strain, −Δρ/ρ0 (negative when the specimen widens).
    pub radial_strain: f64,
    pub axial_stress_mpa: f64,
    pub lateral_stress_mpa: f64,
    /// Fraction of the bonds that have yielded (left Fig. 10's elastic line).
    pub yielded: f64,
    /// Fraction of the bonds broken.
    pub broken: f64,
}

impl AffinePoint {
    /// Axial minus lateral stress (Fig. 13's "differential stress") [MPa].
    pub fn differential_stress_mpa(&self) -> f64 {
        self.axial_stress_mpa - self.lateral_stress_mpa
    }
}

/// `n` directions spread evenly over the unit sphere (a Fibonacci lattice): an isotropic
/// fabric to within O(1/n) in its second and fourth moments.
pub fn fibonacci_directions(n: usize) -> Vec<DVec3> {
    let golden = PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
            let rho = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * k as f64;
            DVec3::new(rho * phi.cos(), rho * phi.sin(), z)
        })
        .collect()
}

/// The bond density c = Σ Ā·d0 / V of a world's bonds in a specimen of volume `volume` [m³]:
/// the one number of the packing the affine estimate needs.
pub fn bond_density(world: &World, volume: f64) -> f64 {
    let b = world.bonds();
    (0..b.len())
        .map(|k| {
            let g = b.geom(k);
            g.area * g.d0
        })
        .sum::<f64>()
        / volume
}

impl AffineNetwork {
    /// An unstrained isotropic network of `directions` bonds with density `bond_density`.
    pub fn isotropic(law: LawParams, bond_density: f64, directions: usize) -> AffineNetwork {
        let directions = fibonacci_directions(directions.max(1));
        let n = directions.len();
        AffineNetwork {
            geom: BondGeom {
                d0: 1.0,
                area: 1.0,
                kn: law.young_modulus,
                cn: 0.0,
            },
            law,
            directions,
            states: vec![BondState::default(); n],
            trial: vec![BondState::default(); n],
            strain: DMat3::ZERO,
            bond_density,
        }
    }

    /// The strain now, tension positive.
    pub fn strain(&self) -> DMat3 {
        self.strain
    }

    /// The stress after a further strain `increment` (tension positive), the bonds' trial
    /// histories left in the scratch; [`Self::commit`] keeps them.
    pub fn trial_stress(&mut self, increment: DMat3) -> DMat3 {
        let strain = self.strain + increment;
        let mut sum = DMat3::ZERO;
        for ((n, s), t) in self
            .directions
            .iter()
            .zip(&self.states)
            .zip(self.trial.iter_mut())
        {
            let stretch = strain * *n;
            let inc = increment * *n;
            let normal_disp = n.dot(stretch);
            let kin = BondKinematics {
                normal_disp,
                normal_vel: 0.0,
                shear_increment: inc - inc.dot(*n) * *n,
            };
            let (f, next) = bond_law(&self.law, &self.geom, s, &kin);
            *t = next;
            // The force on i is F_n·n + F_s (F_n > 0 in tension); the branch vector is d0·n.
            let force = f.normal_elastic * *n + f.shear;
            sum += outer(force, *n);
        }
        let mean = sum * (1.0 / self.directions.len() as f64);
        let sigma = mean * self.bond_density;
        // The Love sum of a finite fabric is symmetric only on average: its symmetric part.
        (sigma + sigma.transpose()) * 0.5
    }

    /// Keep the last trial: the strain moves on by `increment`.
    pub fn commit(&mut self, increment: DMat3) {
        self.strain += increment;
        std::mem::swap(&mut self.states, &mut self.trial);
    }

    /// Fractions of the bonds yielded and broken.
    pub fn census(&self) -> (f64, f64) {
        let n = self.states.len() as f64;
        let yielded = self
            .states
            .iter()
            .filter(|s| s.plastic_compaction > 0.0)
            .count() as f64;
        let broken = self.states.iter().filter(|s| s.status.is_broken()).count() as f64;
        (yielded / n, broken / n)
    }

    fn point(&self, sigma: DMat3) -> AffinePoint {
        let (yielded, broken) = self.census();
        AffinePoint {
            axial_strain: -self.strain.z_axis.z,
            radial_strain: -0.5 * (self.strain.x_axis.x + self.strain.y_axis.y),
            axial_stress_mpa: -sigma.z_axis.z / 1e6,
            lateral_stress_mpa: -0.5 * (sigma.x_axis.x + sigma.y_axis.y) / 1e6,
            yielded,
            broken,
        }
    }

    /// Uniaxial strain compaction along z (the USC of §10.1.2) to `max_strain` (compression
    /// positive) in `steps` equal increments: the lateral strain held at zero.
    pub fn uniaxial_strain(&mut self, max_strain: f64, steps: usize) -> Vec<AffinePoint> {
        let d = max_strain / steps.max(1) as f64;
        let inc = DMat3::from_diagonal(DVec3::new(0.0, 0.0, -d));
        let mut out = Vec::with_capacity(steps + 1);
        out.push(self.point(DMat3::ZERO));
        for _ in 0..steps {
            let sigma = self.trial_stress(inc);
            self.commit(inc);
            out.push(self.point(sigma));
        }
        out
    }

    /// Axial compression along z to `max_strain` with the lateral stress held at
    /// `confinement` [Pa] (compression positive; 0 for a UCS), from the current state: each
    /// increment's lateral strain is solved for (bisection on trial steps). Stops early when
    /// no lateral strain holds the confinement any more (the network has failed laterally).
    /// Its elastic part is E and ν of the closed forms; past the first failures it is no
    /// strength: a packing localises long before uniform strain fails.
    pub fn lateral_stress_controlled(
        &mut self,
        confinement: f64,
        max_strain: f64,
        steps: usize,
    ) -> Vec<AffinePoint> {
        let d = max_strain / steps.max(1) as f64;
        let mut out = Vec::with_capacity(steps + 1);
        let sigma = self.trial_stress(DMat3::ZERO);
        out.push(self.point(sigma));
        for _ in 0..steps {
            let Some((inc, sigma)) = self.solve_lateral(d, confinement) else {
                break;
            };
            self.commit(inc);
            out.push(self.point(sigma));
        }
        out
    }

    /// The lateral strain increment that holds −σ_lat = `confinement` while the axial strain
    /// grows by `d`; the trial left in the scratch is that increment's.
    fn solve_lateral(&mut self, d: f64, confinement: f64) -> Option<(DMat3, DMat3)> {
        let inc = |x: f64| DMat3::from_diagonal(DVec3::new(x, x, -d));
        // The lateral stress (tension positive) rises with the lateral extension x.
        let residual = |net: &mut AffineNetwork, x: f64| {
            let s = net.trial_stress(inc(x));
            0.5 * (s.x_axis.x + s.y_axis.y) + confinement
        };
        let (mut lo, mut hi) = (-d, d);
        let mut grow = 0;
        while residual(self, lo) > 0.0 {
            lo *= 2.0;
            grow += 1;
            if grow > 40 {
                return None;
            }
        }
        grow = 0;
        while residual(self, hi) < 0.0 {
            hi *= 2.0;
            grow += 1;
            if grow > 40 {
                return None;
            }
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if residual(self, mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let x = 0.5 * (lo + hi);
        let sigma = self.trial_stress(inc(x));
        Some((inc(x), sigma))
    }
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// The closed forms of the module doc for an elastic isotropic network: (E, ν) of density c.
pub fn elastic_closed_form(law: &LawParams, bond_density: f64) -> (f64, f64) {
    let l = law.shear_ratio();
    let e = bond_density * law.young_modulus * (2.0 + 3.0 * l) / (3.0 * (4.0 + l));
    (e, (1.0 - l) / (4.0 + l))
}

/// The constrained (oedometric) modulus of an isotropic elastic solid, M = E(1 − ν)/((1 + ν)(1 − 2ν)):
/// the slope of a USC's elastic branch (Fig. 12) [the unit of `e`].
pub fn constrained_modulus(e: f64, nu: f64) -> f64 {
    e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cement() -> LawParams {
        *crate::input::default_specimen().law()
    }

    #[test]
    fn the_constrained_modulus_is_the_elastic_solids() {
        // ν = 0.2: M = E·0.8/(1.2·0.6) = 10/9·E; ν = 0: M = E.
        assert!((constrained_modulus(9.0, 0.2) - 10.0).abs() < 1e-12);
        assert_eq!(constrained_modulus(3.0, 0.0), 3.0);
    }

    #[test]
    fn the_fibonacci_fabric_is_isotropic_to_its_fourth_moment() {
        let dirs = fibonacci_directions(4000);
        let n = dirs.len() as f64;
        let zz: f64 = dirs.iter().map(|d| d.z * d.z).sum::<f64>() / n;
        let z4: f64 = dirs.iter().map(|d| d.z.powi(4)).sum::<f64>() / n;
        let x2z2: f64 = dirs.iter().map(|d| d.x * d.x * d.z * d.z).sum::<f64>() / n;
        assert!((zz - 1.0 / 3.0).abs() < 1e-4, "{zz}");
        assert!((z4 - 0.2).abs() < 1e-4, "{z4}");
        assert!((x2z2 - 1.0 / 15.0).abs() < 1e-3, "{x2z2}");
    }

    #[test]
    fn elastic_uniaxial_strain_gives_the_constrained_modulus_and_k0() {
        let law = cement().elastic();
        let c = 4.5;
        let (e, nu) = elastic_closed_form(&law, c);
        let m = constrained_modulus(e, nu);
        let mut net = AffineNetwork::isotropic(law, c, 4000);
        let curve = net.uniaxial_strain(1e-3, 10);
        let last = curve.last().unwrap();
        let modulus = last.axial_stress_mpa * 1e6 / last.axial_strain;
        assert!((modulus / m - 1.0).abs() < 2e-3, "{modulus} vs {m}");
        let k0 = last.lateral_stress_mpa / last.axial_stress_mpa;
        assert!((k0 / (nu / (1.0 - nu)) - 1.0).abs() < 5e-3, "{k0}");
    }

    #[test]
    fn elastic_uniaxial_stress_gives_e_and_nu() {
        let law = cement().elastic();
        let c = 4.5;
        let (e, nu) = elastic_closed_form(&law, c);
        let mut net = AffineNetwork::isotropic(law, c, 4000);
        let curve = net.lateral_stress_controlled(0.0, 1e-3, 5);
        let last = curve.last().unwrap();
        let modulus = last.axial_stress_mpa * 1e6 / last.axial_strain;
        assert!((modulus / e - 1.0).abs() < 2e-3, "{modulus} vs {e}");
        assert!(last.lateral_stress_mpa.abs() < 1e-6 * last.axial_stress_mpa);
        let poisson = -last.radial_strain / last.axial_strain;
        assert!((poisson / nu - 1.0).abs() < 5e-3, "{poisson} vs {nu}");
    }

    #[test]
    fn a_network_of_perfectly_plastic_bonds_carries_no_differential_stress_in_normal_force() {
        // Shear springs off, every bond on a flat envelope: each bond's stress is the same
        // limit whatever its direction, so σ = c·LCS·⟨n⊗n⟩ = c·LCS/3·I, isotropic.
        let mut law = cement();
        law.poisson_ratio = 1e12; // λ = K_s/K_n → 0
        // Stiff bonds: even those near the lateral plane reach the limit.
        law.young_modulus = 1e15;
        law.limit_compressive_stress = [5e6, 5e6 + 1.0, 5e6 + 2.0];
        law.young_reduction = [1e12, 1e12, 1e12];
        let c = 3.0;
        let mut net = AffineNetwork::isotropic(law, c, 4000);
        let curve = net.uniaxial_strain(0.2, 400);
        let last = curve.last().unwrap();
        let iso = c * 5.0 / 3.0;
        assert!((last.axial_stress_mpa / iso - 1.0).abs() < 1e-3, "{last:?}");
        assert!(
            last.differential_stress_mpa().abs() < 1e-3 * iso,
            "{last:?}"
        );
    }
}
