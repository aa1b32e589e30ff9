//! What the rig imposes on the specimen: platens (rigid planes with a prescribed velocity), an
//! optional smooth cell wall (the USC's cylinder) and a confining pressure on the lateral skin.
//! The rig sets these between steps through [`Boundary`]'s methods; the time loop reads them.

use crate::model::wall::PlatenShape;
use glam::DVec3;

/// A rigid plane (a platen) with prescribed velocity. `normal` points into the specimen.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlaneWall {
    pub point: DVec3,
    pub normal: DVec3,
    pub velocity: DVec3,
    /// Coulomb friction between sphere and platen [-].
    pub friction: f64,
    /// Flat, a curved jaw or a bearing strip.
    pub shape: PlatenShape,
}

/// A fixed, smooth cylindrical wall around the z axis through `center` (the USC cell).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CylinderWall {
    pub center: DVec3,
    pub radius: f64,
}

/// Reactions the particles exert on the walls in the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallReactions {
    /// Force the particles push each plane with [N].
    pub plane_force: [DVec3; 2],
    /// Sum of the radial forces the particles push the cylinder with [N].
    pub cylinder_radial: f64,
}

/// The most platens a rig can place.
pub const MAX_PLATENS: usize = 2;

/// Particles per chunk of the particle pass; the platen springs are kept per chunk.
pub(crate) const PARTICLE_CHUNK: usize = 1024;

/// The tangential spring of a sphere against a platen it touches.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct PlatenSpring {
    /// The sphere's index within its chunk of [`PARTICLE_CHUNK`].
    pub index: u32,
    pub platen: u32,
    /// The spring's elongation u_s [m].
    pub shear: DVec3,
}

/// How the rig holds a sphere.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Hold {
    /// Free.
    #[default]
    Free,
    /// Its motion across the hold axis held at zero: the end of a specimen between fully rough
    /// platens.
    Lateral,
    /// Glued to the bottom platen (index 0): it moves with it and does not turn, and the
    /// platen carries every force on it (the ends of a direct tension specimen).
    GluedBottom,
    /// Glued to the top platen (index 1).
    GluedTop,
    /// Held across the hold axis as [`Hold::Lateral`], and its outward radial force (the
    /// axis through the origin) counted as the cell wall's reaction
    /// ([`WallReactions::cylinder_radial`]): a USC's shell of skin spheres.
    Shell,
}

impl Hold {
    /// The platen a glued sphere moves with.
    #[inline(always)]
    pub fn platen(self) -> Option<usize> {
        match self {
            Hold::GluedBottom => Some(0),
            Hold::GluedTop => Some(1),
            Hold::Free | Hold::Lateral | Hold::Shell => None,
        }
    }
}

/// Walls and confinement around the specimen.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Boundary {
    pub(crate) planes: Vec<PlaneWall>,
    /// Tangential springs of the spheres touching a platen: one list per chunk of
    /// [`PARTICLE_CHUNK`] particles, sorted by (index, platen). Only the spheres at the ends
    /// touch a platen; a spring per sphere and platen cost 48 bytes per sphere.
    pub(crate) platen_springs: Vec<Vec<PlatenSpring>>,
    pub(crate) cylinder: Option<CylinderWall>,
    /// Area each particle carries the confining pressure on (0 off the skin) [m²].
    pub(crate) confinement_area: Vec<f64>,
    /// Axis of the confinement (parallel to z) through this point.
    pub(crate) confinement_center: DVec3,
    /// Current confining pressure p_c [Pa].
    pub(crate) confining_pressure: f64,
    /// How each particle is held (fully rough platens, glued ends); empty when none is. A
    /// checkpoint writes a `Hold` as the byte its `Vec<bool>` of laterally held spheres was.
    pub(crate) held: Vec<Hold>,
    /// The axis of [`Hold::Lateral`].
    pub(crate) hold_axis: DVec3,
}

impl Boundary {
    /// No walls and no pressure around `n` particles.
    pub(crate) fn free(n: usize) -> Boundary {
        Boundary {
            planes: Vec::new(),
            platen_springs: vec![Vec::new(); n.div_ceil(PARTICLE_CHUNK)],
            cylinder: None,
            confinement_area: vec![0.0; n],
            confinement_center: DVec3::ZERO,
            confining_pressure: 0.0,
            held: Vec::new(),
            hold_axis: DVec3::Z,
        }
    }

    /// Hold each particle as `held` says (one entry a particle), [`Hold::Lateral`] across
    /// `axis`: the ends of a specimen between fully rough platens, or glued to them.
    pub fn set_held(&mut self, held: Vec<Hold>, axis: DVec3) {
        self.held = held;
        self.hold_axis = axis;
    }

    /// Place the platens (at most [`MAX_PLATENS`]).
    pub fn set_platens(&mut self, planes: Vec<PlaneWall>) {
        assert!(planes.len() <= MAX_PLATENS, "at most {MAX_PLATENS} platens");
        self.planes = planes;
    }

    pub fn platens(&self) -> &[PlaneWall] {
        &self.planes
    }

    /// Prescribe platen `k`'s velocity for the next steps.
    pub fn set_platen_velocity(&mut self, k: usize, velocity: DVec3) {
        self.planes[k].velocity = velocity;
    }

    pub fn set_cylinder(&mut self, wall: Option<CylinderWall>) {
        self.cylinder = wall;
    }

    pub fn cylinder(&self) -> Option<CylinderWall> {
        self.cylinder
    }

    /// The confining pressure p_c [Pa] for the next steps.
    pub fn set_confining_pressure(&mut self, pressure: f64) {
        self.confining_pressure = pressure;
    }

    pub fn confining_pressure(&self) -> f64 {
        self.confining_pressure
    }

    /// Move the platens by their velocity over `dt`.
    pub(crate) fn advance(&mut self, dt: f64) {
        for w in &mut self.planes {
            w.point += w.velocity * dt;
        }
    }

    /// Bytes held (capacity).
    pub(crate) fn memory_bytes(&self) -> usize {
        self.platen_springs
            .iter()
            .map(|c| c.capacity() * std::mem::size_of::<PlatenSpring>())
            .sum::<usize>()
            + self.platen_springs.capacity() * std::mem::size_of::<Vec<PlatenSpring>>()
            + self.confinement_area.capacity() * std::mem::size_of::<f64>()
            + self.held.capacity() * std::mem::size_of::<Hold>()
    }
}

/// The confining pressure's force on a skin sphere at `x`: p·A radially inward toward the
/// axis through `center` (§10.1.1). Zero on the axis itself.
#[inline(always)]
pub(crate) fn confining_force(x: DVec3, center: DVec3, pressure: f64, area: f64) -> DVec3 {
    let radial = DVec3::new(x.x - center.x, x.y - center.y, 0.0);
    let rho = radial.length();
    if rho > 0.0 {
        (pressure * area / rho) * radial
    } else {
        DVec3::ZERO
    }
}
