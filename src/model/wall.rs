//! Contacts of a sphere with the rigid walls of a rig: the platens (planes) and the smooth
//! cell wall of the uniaxial strain test (a cylinder). Pure functions of one sphere's motion,
//! so they are tested without particles.
//!
//! A sphere touching a wall is a half-bond of length r against a rigid half (Eq. 30 with the
//! wall as the other, rigid particle): K = E0·π r²/r = E0·π r, damped at the fraction ξ of
//! the critical damping of the sphere on that spring (Eq. 27 with m_ij = m_i).

use super::shear::coulomb_cap;
use glam::DVec3;

/// What a wall law needs of one sphere at the half step.
#[derive(Clone, Copy, Debug)]
pub struct SphereMotion {
    /// Centre x_i [m].
    pub position: DVec3,
    /// Velocity u̇^{n−1/2} [m/s].
    pub velocity: DVec3,
    /// Angular velocity ω^{n−1/2} [rad/s].
    pub spin: DVec3,
    /// r_i [m].
    pub radius: f64,
    /// m_i [kg].
    pub mass: f64,
}

/// The wall's spring and damping for one sphere.
#[derive(Clone, Copy, Debug)]
pub struct WallSpring {
    /// Normal stiffness K = E0·π r [N/m].
    pub stiffness: f64,
    /// ξ of Eq. 27 [-].
    pub damping_ratio: f64,
    /// K_s/K_n of Eq. 36 [-].
    pub shear_ratio: f64,
}

impl WallSpring {
    /// The half-bond of a sphere of radius `r` against a rigid wall (Eq. 30, length r).
    #[inline(always)]
    pub fn of_sphere(young_modulus: f64, r: f64, damping_ratio: f64, shear_ratio: f64) -> Self {
        WallSpring {
            stiffness: young_modulus * std::f64::consts::PI * r,
            damping_ratio,
            shear_ratio,
        }
    }

    /// C = 2ξ√(m K): only spheres in touch need it (a square root).
    #[inline(always)]
    fn damping(&self, mass: f64) -> f64 {
        2.0 * self.damping_ratio * (mass * self.stiffness).sqrt()
    }
}

/// A platen's plane as the sphere sees it this step.
#[derive(Clone, Copy, Debug)]
pub struct PlatenPlane {
    /// A point on the plane [m].
    pub point: DVec3,
    /// Unit normal into the specimen.
    pub normal: DVec3,
    /// Velocity of the platen [m/s].
    pub velocity: DVec3,
    /// Coulomb friction between sphere and platen [-].
    pub friction: f64,
}

/// Force and torque of a wall on a sphere, and the wall spring's new state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContact {
    /// Force on the sphere [N].
    pub force: DVec3,
    /// Torque on the sphere about its centre [N·m].
    pub torque: DVec3,
    /// The tangential spring displacement to keep for the next step [m].
    pub shear_disp: DVec3,
}

/// A sphere against a platen: compression-only normal force K·overlap with viscous damping
/// (never pulling), and Coulomb friction μ on a tangential spring K_s = K·K_s/K_n driven by
/// the slip of the contact point (the sphere's spin included). `None` when the sphere does not
/// touch the plane: its spring is then reset.
#[inline(always)]
pub fn platen_contact(
    sphere: &SphereMotion,
    plane: &PlatenPlane,
    spring: &WallSpring,
    shear_disp: DVec3,
    dt: f64,
) -> Option<WallContact> {
    let r = sphere.radius;
    let overlap = r - (sphere.position - plane.point).dot(plane.normal);
    if overlap <= 0.0 {
        return None;
    }
    let kw = spring.stiffness;
    let cw = spring.damping(sphere.mass);
    let v_rel = sphere.velocity - plane.velocity;
    let vn = v_rel.dot(plane.normal);
    let fn_ = (kw * overlap - cw * vn).max(0.0);
    let vc = v_rel + sphere.spin.cross(-r * plane.normal);
    let vt = vc - vc.dot(plane.normal) * plane.normal;
    let us = shear_disp + vt * dt;
    let us = us - us.dot(plane.normal) * plane.normal;
    let us = coulomb_cap(us, kw * spring.shear_ratio, plane.friction, fn_);
    let ft = -kw * spring.shear_ratio * us;
    Some(WallContact {
        force: fn_ * plane.normal + ft,
        torque: (-r * plane.normal).cross(ft),
        shear_disp: us,
    })
}

/// The shape of a platen's face.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum PlatenShape {
    /// A flat steel platen.
    #[default]
    Flat,
    /// A curved steel jaw (the ISRM Brazilian test): a concave cylinder of `radius` whose axis
    /// is `axis`, its apex at the platen's point, its arc spanning ±`half_angle` [rad] about
    /// the normal as seen from the jaw's centre of curvature.
    CurvedJaw {
        radius: f64,
        axis: DVec3,
        half_angle: f64,
    },
    /// A flat platen on a compliant bearing strip (ASTM C496) `half_width` to either side of
    /// the platen's point along `lateral`, of stiffness `stiffness_per_area` = E_strip/t_strip
    /// [Pa/m] in series with each sphere's half-bond.
    Strip {
        half_width: f64,
        lateral: DVec3,
        stiffness_per_area: f64,
    },
}

/// A sphere against a platen of any [`PlatenShape`]: the flat platen's law on the face's
/// local tangent plane. `None` out of touch (or beyond a jaw's arc or a strip's width).
#[inline(always)]
pub fn shaped_platen_contact(
    sphere: &SphereMotion,
    plane: &PlatenPlane,
    shape: &PlatenShape,
    spring: &WallSpring,
    shear_disp: DVec3,
    dt: f64,
) -> Option<WallContact> {
    match *shape {
        PlatenShape::Flat => platen_contact(sphere, plane, spring, shear_disp, dt),
        PlatenShape::CurvedJaw {
            radius,
            axis,
            half_angle,
        } => {
            // The centre of curvature lies on the specimen's side, a radius from the apex.
            let centre = plane.point + plane.normal * radius;
            let d = sphere.position - centre;
            let radial = d - d.dot(axis) * axis;
            let rho = radial.length();
            if rho <= 0.0 {
                return None;
            }
            let e = radial / rho;
            // Beyond the jaw's arc the face ends.
            if e.dot(-plane.normal) < half_angle.cos() {
                return None;
            }
            let local = PlatenPlane {
                point: centre + e * radius,
                normal: -e,
                ..*plane
            };
            platen_contact(sphere, &local, spring, shear_disp, dt)
        }
        PlatenShape::Strip {
            half_width,
            lateral,
            stiffness_per_area,
        } => {
            if (sphere.position - plane.point).dot(lateral).abs() > half_width {
                return None;
            }
            let r = sphere.radius;
            let strip = stiffness_per_area * std::f64::consts::PI * r * r;
            let series = WallSpring {
                stiffness: spring.stiffness * strip / (spring.stiffness + strip),
                ..*spring
            };
            platen_contact(sphere, plane, &series, shear_disp, dt)
        }
    }
}

/// A smooth, fixed cylindrical wall around the z axis through `center` (the USC cell, radius
/// `radius`): compression-only normal force K·overlap plus damping against the outward
/// velocity, no friction. Returns the force's magnitude and its outward radial direction
/// (the force on the sphere is −f·e), or `None` out of touch.
#[inline(always)]
pub fn cylinder_wall_contact(
    sphere: &SphereMotion,
    center: DVec3,
    radius: f64,
    spring: &WallSpring,
) -> Option<(f64, DVec3)> {
    let x = sphere.position;
    let radial = DVec3::new(x.x - center.x, x.y - center.y, 0.0);
    let rho = radial.length();
    let overlap = rho + sphere.radius - radius;
    if overlap > 0.0 && rho > 0.0 {
        let e = radial / rho;
        let fn_ = (spring.stiffness * overlap
            + spring.damping(sphere.mass) * sphere.velocity.dot(e))
        .max(0.0);
        Some((fn_, e))
    } else {
        None
    }
}

/// §6, Eqs. 39–40: non-viscous global damping, −α|F|·v/|v|, computed as one root of a
/// quotient of squares. Zero for a sphere at rest or α = 0.
#[inline(always)]
pub fn global_damping(force: DVec3, velocity: DVec3, alpha: f64) -> DVec3 {
    let v2 = velocity.length_squared();
    if v2 > 0.0 && alpha > 0.0 {
        (alpha * (force.length_squared() / v2).sqrt()) * velocity
    } else {
        DVec3::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere_at(z: f64, v: DVec3, spin: DVec3) -> SphereMotion {
        SphereMotion {
            position: DVec3::new(0.0, 0.0, z),
            velocity: v,
            spin,
            radius: 1e-3,
            mass: 1e-5,
        }
    }

    fn floor(friction: f64) -> PlatenPlane {
        PlatenPlane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
            velocity: DVec3::ZERO,
            friction,
        }
    }

    fn spring(xi: f64) -> WallSpring {
        WallSpring::of_sphere(3.8e9, 1e-3, xi, 1.0 / 2.4)
    }

    #[test]
    fn a_platen_pushes_with_k_times_overlap_and_never_pulls() {
        let k = spring(0.0);
        let s = sphere_at(0.9e-3, DVec3::ZERO, DVec3::ZERO);
        let c = platen_contact(&s, &floor(0.3), &k, DVec3::ZERO, 1e-8).unwrap();
        let expected = 3.8e9 * std::f64::consts::PI * 1e-3 * 0.1e-3;
        assert!((c.force.z - expected).abs() < 1e-9 * expected);
        assert_eq!(c.torque, DVec3::ZERO);
        // Out of touch: nothing, and the spring is dropped.
        assert!(
            platen_contact(
                &sphere_at(1.1e-3, DVec3::ZERO, DVec3::ZERO),
                &floor(0.3),
                &k,
                DVec3::X,
                1e-8
            )
            .is_none()
        );
        // Leaving fast: the damping cannot turn the push into a pull.
        let leaving = sphere_at(0.999e-3, DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO);
        let c = platen_contact(&leaving, &floor(0.3), &spring(0.9), DVec3::ZERO, 1e-8).unwrap();
        assert_eq!(c.force.z, 0.0);
    }

    #[test]
    fn platen_friction_is_capped_at_mu_times_the_normal_force() {
        let k = spring(0.0);
        let slide = sphere_at(0.9e-3, DVec3::new(1.0, 0.0, 0.0), DVec3::ZERO);
        let mut us = DVec3::ZERO;
        let mut last = None;
        for _ in 0..100_000 {
            let c = platen_contact(&slide, &floor(0.3), &k, us, 1e-8).unwrap();
            us = c.shear_disp;
            last = Some(c);
        }
        let c = last.unwrap();
        let normal = c.force.z;
        let tangential = c.force.truncate().length();
        assert!(
            (tangential - 0.3 * normal).abs() < 1e-9 * normal,
            "{tangential} vs {normal}"
        );
        // Friction opposes the sphere's slip, and its torque turns the sphere against it.
        assert!(c.force.x < 0.0);
        assert!(c.torque.y > 0.0);
        // A sphere rolling without slip (v = ω × r at the contact) loads no spring.
        let rolling = sphere_at(0.9e-3, DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, 1e3, 0.0));
        let c = platen_contact(&rolling, &floor(0.3), &k, DVec3::ZERO, 1e-8).unwrap();
        assert!(c.shear_disp.length() < 1e-20);
    }

    #[test]
    fn the_cell_wall_pushes_inward_in_proportion_to_the_overlap() {
        let k = spring(0.0);
        let s = SphereMotion {
            position: DVec3::new(9.5e-3, 0.0, 0.0),
            ..sphere_at(0.0, DVec3::ZERO, DVec3::ZERO)
        };
        let (f, e) = cylinder_wall_contact(&s, DVec3::ZERO, 10e-3, &k).unwrap();
        assert_eq!(e, DVec3::X);
        let expected = 3.8e9 * std::f64::consts::PI * 1e-3 * 0.5e-3;
        assert!((f - expected).abs() < 1e-9 * expected);
        let inside = SphereMotion {
            position: DVec3::new(8.0e-3, 0.0, 0.0),
            ..s
        };
        assert!(cylinder_wall_contact(&inside, DVec3::ZERO, 10e-3, &k).is_none());
    }

    #[test]
    fn a_curved_jaw_pushes_toward_its_centre_of_curvature_within_its_arc() {
        let k = spring(0.0);
        // A jaw of radius 15 mm whose apex is at the origin, facing +y (a bottom jaw).
        let jaw = PlatenShape::CurvedJaw {
            radius: 15e-3,
            axis: DVec3::Z,
            half_angle: 30f64.to_radians(),
        };
        let plane = PlatenPlane {
            normal: DVec3::Y,
            ..floor(0.0)
        };
        // A sphere 20° off the apex, seen from the centre (0, 15 mm), overlapping by 0.1 mm.
        let a = 20f64.to_radians();
        let centre = DVec3::new(0.0, 15e-3, 0.0);
        let dir = DVec3::new(a.sin(), -a.cos(), 0.0);
        let s = SphereMotion {
            position: centre + dir * (15e-3 - 1e-3 + 0.1e-3),
            ..sphere_at(0.0, DVec3::ZERO, DVec3::ZERO)
        };
        let c = shaped_platen_contact(&s, &plane, &jaw, &k, DVec3::ZERO, 1e-8).unwrap();
        let expected = 3.8e9 * std::f64::consts::PI * 1e-3 * 0.1e-3;
        assert!((c.force.length() - expected).abs() < 1e-6 * expected);
        assert!(
            (c.force.normalize() + dir).length() < 1e-9,
            "toward the centre"
        );
        // 40° off the apex the 30° jaw has ended.
        let b = 40f64.to_radians();
        let beyond = SphereMotion {
            position: centre + DVec3::new(b.sin(), -b.cos(), 0.0) * (15e-3 - 0.9e-3),
            ..s
        };
        assert!(shaped_platen_contact(&beyond, &plane, &jaw, &k, DVec3::ZERO, 1e-8).is_none());
    }

    #[test]
    fn a_bearing_strip_is_a_softer_spring_in_series_and_only_as_wide_as_the_strip() {
        let k = spring(0.0);
        let strip = PlatenShape::Strip {
            half_width: 2e-3,
            lateral: DVec3::X,
            stiffness_per_area: 0.5e9 / 3.2e-3,
        };
        let s = sphere_at(0.9e-3, DVec3::ZERO, DVec3::ZERO);
        let c = shaped_platen_contact(&s, &floor(0.0), &strip, &k, DVec3::ZERO, 1e-8).unwrap();
        let k_sphere = 3.8e9 * std::f64::consts::PI * 1e-3;
        let k_strip = 0.5e9 / 3.2e-3 * std::f64::consts::PI * 1e-6;
        let series = k_sphere * k_strip / (k_sphere + k_strip);
        assert!((c.force.z - series * 0.1e-3).abs() < 1e-9 * c.force.z);
        let outside = SphereMotion {
            position: DVec3::new(3e-3, 0.0, 0.9e-3),
            ..s
        };
        assert!(
            shaped_platen_contact(&outside, &floor(0.0), &strip, &k, DVec3::ZERO, 1e-8).is_none()
        );
    }

    #[test]
    fn global_damping_opposes_the_velocity_with_alpha_times_the_force() {
        let f = DVec3::new(3.0, 4.0, 0.0);
        let v = DVec3::new(0.0, 0.0, -2.0);
        let d = global_damping(f, v, 0.1);
        assert!((d - DVec3::new(0.0, 0.0, -0.5)).length() < 1e-15);
        assert_eq!(global_damping(f, DVec3::ZERO, 0.1), DVec3::ZERO);
    }
}
