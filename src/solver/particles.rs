//! Particle state as structure of arrays (paper §3.1): one `Vec` per field, indexed by a
//! stable particle id. Positions and velocities are f64: strain increments of 1e-9 per step
//! are far below f32 precision.

use glam::{DQuat, DVec3};

/// Spheres of a specimen. Velocities and angular velocities are the half-step values of the
/// central-difference scheme (Eqs. 6, 9).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    /// Centre positions x_i [m].
    pub pos: Vec<DVec3>,
    /// Positions at the start of the run [m], for displacement fields. This and `inertia` and
    /// `skin` hold every sphere's but on a rank other than rank 0 of a distributed run, which
    /// keeps its own spheres' alone while it steps ([`crate::solver::World::holds_every_sphere_constant`]).
    pub initial_pos: Vec<DVec3>,
    /// Translational velocities u̇^{n−1/2} [m/s].
    pub vel: Vec<DVec3>,
    /// Angular velocities ω^{n−1/2} [rad/s].
    pub omega: Vec<DVec3>,
    /// Radii r_i [m].
    pub radius: Vec<f64>,
    /// Masses m_i = ρ·4/3·π·r³ [kg].
    pub mass: Vec<f64>,
    /// Moments of inertia I_i = 2/5·m·r² [kg·m²].
    pub inertia: Vec<f64>,
    /// Lateral skin spheres: those that carry the confining pressure.
    pub skin: Vec<bool>,
    /// Orientations q_i (identity at the start), integrated only for a bond law that reads
    /// them ([`crate::model::laws::RegisteredLaw::READS_ORIENTATIONS`]); empty otherwise.
    pub orientation: Vec<DQuat>,
}

/// `n` zero vectors, allocated zeroed: where the allocator takes a large array zeroed from the
/// system, its pages that are never written are never made resident, so a rank of a
/// distributed run, which writes the velocities of its own spheres and their ghosts alone,
/// does not hold the others' (48 B a sphere; issue 38; a rank's world also hands their pages
/// back, as glibc zeroes a block of its heap by hand). `vec![DVec3::ZERO; n]` writes every
/// entry.
fn zero_vectors(n: usize) -> Vec<DVec3> {
    const _: () = assert!(
        std::mem::size_of::<DVec3>() == 3 * std::mem::size_of::<f64>()
            && std::mem::align_of::<DVec3>() == std::mem::align_of::<f64>()
    );
    // `vec!` of a zero f64 allocates zeroed (calloc).
    let mut flat = std::mem::ManuallyDrop::new(vec![0.0f64; 3 * n]);
    assert_eq!(flat.capacity(), 3 * n, "a zeroed array of its length");
    // SAFETY: a DVec3 is three f64s (repr(C), the alignment of f64, asserted above), so the
    // allocation of 3n f64s is that of n DVec3s, and every entry, all bits zero, is
    // DVec3::ZERO.
    unsafe { Vec::from_raw_parts(flat.as_mut_ptr().cast::<DVec3>(), n, n) }
}

impl Particles {
    /// Spheres at rest with mass and inertia from the density `density` [kg/m³].
    pub fn new(pos: Vec<DVec3>, radius: Vec<f64>, skin: Vec<bool>, density: f64) -> Self {
        assert_eq!(pos.len(), radius.len());
        assert_eq!(pos.len(), skin.len());
        let n = pos.len();
        let mass: Vec<f64> = radius
            .iter()
            .map(|r| density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .collect();
        let inertia = mass
            .iter()
            .zip(&radius)
            .map(|(m, r)| 0.4 * m * r * r)
            .collect();
        Particles {
            initial_pos: pos.clone(),
            pos,
            vel: zero_vectors(n),
            omega: zero_vectors(n),
            radius,
            mass,
            inertia,
            skin,
            orientation: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Displacement from the start of the run [m].
    pub fn displacement(&self, i: usize) -> DVec3 {
        self.pos[i] - self.initial_pos[i]
    }

    /// Turn each orientation by this step's spin: q ← exp(½·ω·Δt) ⊗ q with ω the half-step
    /// spin the integrator just computed (the exact exponential of the rotation vector ω·Δt;
    /// LAMMPS' `fix nve/bpm/sphere` takes the same rotation by Richardson iteration, equal to
    /// second order in ω·Δt), renormalised. Nothing when no orientation is kept.
    pub fn turn_orientations(&mut self, dt: f64) {
        use rayon::prelude::*;
        let Particles {
            orientation, omega, ..
        } = self;
        orientation
            .par_iter_mut()
            .zip(omega.par_iter())
            .for_each(|(q, w)| {
                if *w != DVec3::ZERO {
                    *q = (DQuat::from_scaled_axis(*w * dt) * *q).normalize();
                }
            });
    }

    /// The orientation of sphere `i` (identity where none is kept).
    #[inline]
    pub fn orientation_of(&self, i: usize) -> DQuat {
        self.orientation.get(i).copied().unwrap_or(DQuat::IDENTITY)
    }

    /// Sum of sphere volumes [m³].
    pub fn solid_volume(&self) -> f64 {
        self.radius
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum()
    }
}
