//! `bpm-rotational`: LAMMPS' `bond_style bpm/rotational`, written from its documentation and
//! its source read as reference (no code taken), after the formulation it cites: Y. Wang, "A
//! new algorithm to model the dynamics of 3-D bonded rigid bodies with rotations", Acta
//! Geotechnica 4 (2009) 117–127; P. Mora & Y. Wang, Advances in Geocomputing (2009); the
//! damping of Y. Wang, F. Alonso-Marroquin & W. Guo, Granular Matter 17 (2015).
//!
//! A bond is four springs measured from its reference state, the bond vector r0 at creation
//! (not incrementally, as the paper's shear spring is):
//! - normal: F_r = K_r·(|r| − |r0|) along the bond;
//! - shear: the angle γ between r0 and the bond vector seen from sphere j's body frame,
//!   F_s = K_s·|r|·γ, with its moment;
//! - bending and twisting: the relative rotation of the two spheres, decomposed about the bond
//!   (Wang's X′Y′Z′ representation): bending angle θ (about an axis in the bond's normal
//!   plane, at φ) and twist ψ (about the bond), T_b = K_b·θ, T_t = K_t·ψ, and the shear force
//!   and moment θ adds.
//!
//! Four dashpots act on the relative normal, sliding, rolling and twisting velocities
//! (γ_norm, γ_slide, γ_roll, γ_twist). The bond breaks when
//! B = F_r/F_cr + |F_s|/F_cs + |T_b|/T_cb + |T_t|/T_ct ≥ 1 (compression lowers B), and with
//! `smooth` every load is scaled by 1 − B⁴ so it reaches zero at the break. The coefficients
//! are named as `bond_coeff` names them, in SI: K_r, K_s [N/m] (N with `normalize`, which
//! divides them by |r0|), K_t, K_b [N·m/rad], F_cr, F_cs [N], T_ct, T_cb [N·m], γ_norm,
//! γ_slide [N·s/m], γ_roll, γ_twist [N·m·s/rad].
//!
//! LAMMPS removes a broken bond and lets its pair style act between the two spheres; here a
//! broken bond stays in the list (demlab's cracks) and, with `after_break = "contact"` (the
//! default), acts as demlab's frictional contact of spheres that were never bonded (the
//! paper's Eq. 45 contact, [`crate::model::contact_law`]); with `"none"` it carries nothing.
//! Which term of B was largest names the failure: the normal term a tensile break, any other
//! a shear break.

use super::{
    LawFieldError, LawStiffness, PairBodies, PairIncrement, PairLoads, RegisteredLaw, mark_broken,
};
use crate::model::{BondGeom, BondState, BondStatus, LawParams, contact_law, rotate_onto_plane};
use glam::{DQuat, DVec3};

/// What a broken bond does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AfterBreak {
    /// The frictional contact of never-bonded spheres (compression and Coulomb friction).
    #[default]
    Contact,
    /// Nothing.
    None,
}

fn yes() -> bool {
    true
}

/// `bond_coeff` of `bpm/rotational`, SI, and its `bond_style` options.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BpmRotational {
    /// K_r, normal stiffness [N/m] (N with `normalize`).
    #[serde(rename = "Kr", default)]
    pub kr: f64,
    /// K_s, shear stiffness [N/m] (N with `normalize`).
    #[serde(rename = "Ks", default)]
    pub ks: f64,
    /// K_t, twisting stiffness [N·m/rad].
    #[serde(rename = "Kt", default)]
    pub kt: f64,
    /// K_b, bending stiffness [N·m/rad].
    #[serde(rename = "Kb", default)]
    pub kb: f64,
    /// F_cr, critical normal (tensile) force [N].
    #[serde(rename = "Fcr", default)]
    pub fcr: f64,
    /// F_cs, critical shear force [N].
    #[serde(rename = "Fcs", default)]
    pub fcs: f64,
    /// T_ct, critical twisting moment [N·m].
    #[serde(rename = "Tct", default)]
    pub tct: f64,
    /// T_cb, critical bending moment [N·m].
    #[serde(rename = "Tcb", default)]
    pub tcb: f64,
    /// γ_norm, normal damping [N·s/m].
    pub gnorm: f64,
    /// γ_slide, sliding damping [N·s/m].
    pub gslide: f64,
    /// γ_roll, rolling damping [N·m·s/rad].
    pub groll: f64,
    /// γ_twist, twisting damping [N·m·s/rad].
    pub gtwist: f64,
    /// `smooth`: loads scaled by 1 − B⁴ (LAMMPS' default: yes).
    #[serde(default = "yes")]
    pub smooth: bool,
    /// `normalize`: K_r and K_s divided by |r0| (LAMMPS' default: no).
    #[serde(default)]
    pub normalize: bool,
    /// `break`: whether bonds break at all (LAMMPS' default: yes).
    #[serde(default = "yes", rename = "break")]
    pub breaks: bool,
    /// What a broken bond does (LAMMPS: whatever the pair style does).
    #[serde(default)]
    pub after_break: AfterBreak,
    /// The springs and strengths of each bond from `[material]` and the bond's own section
    /// instead of the file's numbers, and the four dashpots read as fractions of each mode's
    /// critical damping ([`BpmRotational::for_bond`]): demlab's mapping, not a LAMMPS option
    /// (LAMMPS takes it as one bond type a bond).
    #[serde(default)]
    pub from_material: bool,
}

/// `v` scaled to unit length, or zero (a zero vector has no direction: the terms it would
/// carry vanish with the angle that made it).
#[inline]
fn unit_or_zero(v: DVec3) -> DVec3 {
    let l2 = v.length_squared();
    if l2 > 0.0 { v / l2.sqrt() } else { DVec3::ZERO }
}

#[inline]
fn acos_clamped(c: f64) -> f64 {
    c.clamp(-1.0, 1.0).acos()
}

/// The elastic loads of an intact bond and its breaking measure B, before damping and
/// smoothing: the force sphere i exerts on j and the torques on j and on i, in the lab frame.
#[derive(Clone, Copy, Debug)]
pub struct ElasticLoads {
    pub force_i_on_j: DVec3,
    pub torque_on_j: DVec3,
    pub torque_on_i: DVec3,
    /// B of the failure rule, ≥ 0.
    pub breaking: f64,
    /// Whether the normal term F_r/F_cr was B's largest.
    pub tensile: bool,
}

/// The rotation taking the z axis onto `rb` (Wang 2009's X′Y′Z′ frame of the bond). A bond
/// exactly along −z has no axis in the formula (LAMMPS' frame is the zero quaternion there, and
/// its bending and twisting vanish): here the half-turn about x.
fn bond_frame(rb: DVec3, r_mag: f64) -> DQuat {
    if rb.x == 0.0 && rb.y == 0.0 && rb.z < 0.0 {
        return DQuat::from_xyzw(1.0, 0.0, 0.0, 0.0);
    }
    let w = std::f64::consts::FRAC_1_SQRT_2 * ((r_mag + rb.z).max(0.0) / r_mag).sqrt();
    let rxy = (rb.x * rb.x + rb.y * rb.y).sqrt();
    let (x, y) = if rxy != 0.0 {
        let c = std::f64::consts::FRAC_1_SQRT_2 * ((r_mag - rb.z).max(0.0) / r_mag).sqrt() / rxy;
        (-c * rb.y, c * rb.x)
    } else {
        (0.0, 0.0)
    };
    DQuat::from_xyzw(x, y, 0.0, w)
}

/// Bending angle θ, its direction (cos φ, sin φ) in the bond's normal plane and the twist ψ of
/// the relative rotation `q21` expressed in the bond frame (Wang 2009, Eqs. 13–20).
fn bend_and_twist(q21: DQuat) -> (f64, f64, f64, f64) {
    let (w, x, y, z) = (q21.w, q21.x, q21.y, q21.z);
    let out_plane = w * w + z * z;
    let in_plane = x * x + y * y;
    let psi = if z == 0.0 || out_plane == 0.0 {
        0.0
    } else {
        let psi = 2.0 * acos_clamped(w / out_plane.sqrt());
        if z < 0.0 { -psi } else { psi }
    };
    let theta = acos_clamped(w * w - x * x - y * y + z * z);
    let (cos_phi, sin_phi) = if in_plane == 0.0 {
        (0.0, 0.0)
    } else if out_plane == 0.0 {
        (y / in_plane.sqrt(), -x / in_plane.sqrt())
    } else {
        let s = (out_plane * in_plane).sqrt();
        ((x * z + w * y) / s, (y * z - w * x) / s)
    };
    (theta, cos_phi, sin_phi, psi)
}

impl BpmRotational {
    /// The coefficients of one bond read as a beam of its section (`from_material`): the
    /// bond's Ā (Eq. 21) and d0 (Eq. 17) with E0, ν, σ_t^f and τ_f of `[material]`:
    /// K_r = E0·Ā/d0 (the paper's K_n, Eq. 30), K_s = K_r/(2(1 + ν)) (Eq. 36), K_b = E0·I/d0,
    /// K_t = G·J/d0 with I = Ā²/(4π), J = 2I, G = E0/(2(1 + ν)) (a circular section of area
    /// Ā, radius r̃ = √(Ā/π)); F_cr = σ_t^f·Ā, F_cs = τ_f·Ā (Eq. 42 without friction),
    /// T_cb = σ_t^f·I/r̃, T_ct = τ_f·J/r̃ (the moments that bring the section's edge to the
    /// strengths). The dashpots γ_norm, γ_slide, γ_roll, γ_twist are then fractions ξ of each
    /// mode's critical damping on the pair: 2ξ·√(m_ij·K) with the reduced mass m_ij for the
    /// normal and sliding modes, 2ξ·√(I_ij·K) with the reduced inertia I_ij (I = 0.4·m·r²) for
    /// rolling and twisting — one ratio on every pair, as the paper's ξ (Eq. 27), where LAMMPS'
    /// one dashpot a bond type over-damps the smallest spheres. Otherwise `self`.
    pub fn for_bond(&self, material: &LawParams, g: &BondGeom, b: &PairBodies) -> BpmRotational {
        if !self.from_material {
            return *self;
        }
        let reduced = |x: f64, y: f64| x * y / (x + y);
        let m_ij = reduced(b.mass[0], b.mass[1]);
        let spin = |k: usize| 0.4 * b.mass[k] * b.radius[k] * b.radius[k];
        let i_ij = reduced(spin(0), spin(1));
        let young = material.young_modulus;
        let shear_modulus = young / (2.0 * (1.0 + material.poisson_ratio));
        let inertia = g.area * g.area / (4.0 * std::f64::consts::PI);
        let polar = 2.0 * inertia;
        let radius = (g.area / std::f64::consts::PI).sqrt();
        let kr = young * g.area / g.d0;
        let ks = kr * material.shear_ratio();
        let kb = young * inertia / g.d0;
        let kt = shear_modulus * polar / g.d0;
        BpmRotational {
            kr,
            ks,
            kb,
            kt,
            gnorm: 2.0 * self.gnorm * (m_ij * kr).sqrt(),
            gslide: 2.0 * self.gslide * (m_ij * ks).sqrt(),
            groll: 2.0 * self.groll * (i_ij * kb).sqrt(),
            gtwist: 2.0 * self.gtwist * (i_ij * kt).sqrt(),
            fcr: material.tensile_strength * g.area,
            fcs: material.shear_strength * g.area,
            tcb: material.tensile_strength * inertia / radius,
            tct: material.shear_strength * polar / radius,
            ..*self
        }
    }

    /// The elastic loads of an intact bond with reference `r0` (x_i − x_j at creation) at the
    /// spheres' present positions and orientations.
    pub fn elastic(&self, bodies: &PairBodies, r0: DVec3) -> ElasticLoads {
        let [q1, q2] = bodies.orientation;
        let r = bodies.pos[0] - bodies.pos[1];
        let r_mag = r.length();
        let r0_mag = r0.length();
        let (kr, ks) = if self.normalize {
            (self.kr / r0_mag, self.ks / r0_mag)
        } else {
            (self.kr, self.ks)
        };
        let q2_inv = q2.conjugate();
        // The bond seen from sphere j's body frame: its orientation since creation is what
        // turns r away from r0.
        let rb = q2_inv * r;
        let fr = kr * (r_mag - r0_mag);
        let mut force = rb * (fr / r_mag);
        let gamma = acos_clamped(r0.dot(rb) / (r_mag * r0_mag));
        let mut fs = unit_or_zero(rb.cross(rb.cross(r0))) * (ks * r_mag * gamma);
        let mut ts = unit_or_zero(r0.cross(rb)) * (0.5 * r_mag * ks * r_mag * gamma);
        let frame = bond_frame(rb, r_mag);
        let q21 = frame.conjugate() * (q2_inv * q1) * frame;
        let (theta, cos_phi, sin_phi, psi) = bend_and_twist(q21);
        let tb = frame * DVec3::new(-self.kb * theta * sin_phi, self.kb * theta * cos_phi, 0.0);
        let tt = frame * DVec3::new(0.0, 0.0, self.kt * psi);
        let half = 0.5 * ks * r_mag * theta;
        fs += frame * DVec3::new(-half * cos_phi, -half * sin_phi, 0.0);
        ts += frame
            * DVec3::new(
                0.5 * half * r_mag * sin_phi,
                -0.5 * half * r_mag * cos_phi,
                0.0,
            );
        force += fs;
        let terms = [
            fr / self.fcr,
            fs.length() / self.fcs,
            tb.length() / self.tcb,
            tt.length() / self.tct,
        ];
        let breaking = terms.iter().sum::<f64>().max(0.0);
        let tensile = terms[1..].iter().all(|&t| terms[0] >= t);
        ElasticLoads {
            force_i_on_j: q2 * force,
            torque_on_j: q2 * (ts + tt + tb),
            torque_on_i: q2 * (ts - tt - tb),
            breaking,
            tensile,
        }
    }

    /// Add the four dashpots (Wang, Alonso-Marroquin & Guo 2015) to `loads`.
    pub fn damp(&self, bodies: &PairBodies, loads: &mut ElasticLoads) {
        let r = bodies.pos[0] - bodies.pos[1];
        let rhat = r / r.length();
        let [v1, v2] = bodies.vel;
        let [w1, w2] = bodies.omega;
        let (v1n, v2n) = (v1.dot(rhat) * rhat, v2.dot(rhat) * rhat);
        loads.force_i_on_j += self.gnorm * (v1n - v2n);
        let mean_tangential = 0.5 * ((v2 - v2n) - (v1 - v1n));
        let s1 = -0.5 * w1.cross(r) - mean_tangential;
        let s2 = 0.5 * w2.cross(r) + mean_tangential;
        let slide = self.gslide * (s1 - s2);
        loads.force_i_on_j += slide;
        let t = 0.5 * r.cross(slide);
        loads.torque_on_j += t;
        loads.torque_on_i += t;
        let roll = 0.5 * self.groll * r.cross(w1.cross(rhat) - w2.cross(rhat));
        loads.torque_on_j += roll;
        loads.torque_on_i -= roll;
        let twist = 0.5 * self.gtwist * (w1.dot(rhat) * rhat - w2.dot(rhat) * rhat);
        loads.torque_on_j += twist;
        loads.torque_on_i -= twist;
    }
}

/// The paper's frictional contact for a failed bond, with the bond's K_n and C_n and its
/// spring kept in the state, compressed from the bond's rest distance d0 as the paper's broken
/// bonds are (§7: no tension, compression from d0). Not from touching: demlab's packings overlap
/// at rest (up to `max_overlap` of a radius), and from r_i + r_j a bond broken in its overlap
/// would push its spheres apart with K_n times that overlap — hundreds of bond strengths.
/// Measured: the 2,000-sphere cement UCS with these coefficients burst at 2.5 MPa so, every bond
/// broken within one transit.
fn contact_after_break(
    contact: &LawParams,
    g: &BondGeom,
    bodies: &PairBodies,
    m: &PairIncrement,
    state: &mut BondState,
) -> PairLoads {
    let [ri, rj] = bodies.radius;
    let spring = rotate_onto_plane(state.shear_disp, m.n, m.twist);
    let (f, disp) = contact_law(
        contact,
        g.kn,
        g.cn,
        g.d0 - m.d,
        m.normal_vel,
        spring,
        m.shear_increment,
    );
    state.shear_disp = disp;
    let force = f.normal_total() * m.n + f.shear;
    let unit = m.n.cross(force) * (m.d / (ri + rj));
    PairLoads {
        force_on_i: force,
        torque_on_i: ri * unit,
        torque_on_j: rj * unit,
    }
}

impl RegisteredLaw for BpmRotational {
    const READS_ORIENTATIONS: bool = true;

    fn check(&self) -> Result<(), LawFieldError> {
        let bad = |name: &str, v: f64, allowed: &str| {
            Err(LawFieldError {
                field: format!("bond_law.{name}"),
                value: v.to_string(),
                allowed: allowed.into(),
            })
        };
        // The springs and strengths (whether 0 may stand for "none"), then the dashpots.
        let springs = [
            ("Kr", self.kr, false),
            ("Ks", self.ks, true),
            ("Kt", self.kt, true),
            ("Kb", self.kb, true),
            ("Fcr", self.fcr, false),
            ("Fcs", self.fcs, false),
            ("Tct", self.tct, false),
            ("Tcb", self.tcb, false),
        ];
        let dashpots = [
            ("gnorm", self.gnorm),
            ("gslide", self.gslide),
            ("groll", self.groll),
            ("gtwist", self.gtwist),
        ];
        if self.from_material {
            if let Some(&(name, v, _)) = springs.iter().find(|(_, v, _)| *v != 0.0) {
                return bad(
                    name,
                    v,
                    "left out with from_material = true (each bond's comes from [material] \
                     and its section)",
                );
            }
            if self.normalize {
                return bad(
                    "normalize",
                    1.0,
                    "false with from_material = true (K_r is E0·Ā/d0 already)",
                );
            }
            if let Some(&(name, v)) = dashpots.iter().find(|(_, v)| !(0.0..=1.0).contains(v)) {
                return bad(
                    name,
                    v,
                    "a fraction of critical damping, 0 to 1, with from_material = true",
                );
            }
            return Ok(());
        }
        for (name, v, zero_allowed) in springs {
            if !(v.is_finite() && (v > 0.0 || (zero_allowed && v == 0.0))) {
                let allowed = if zero_allowed {
                    "a finite number >= 0 (SI)"
                } else {
                    "a finite number > 0 (SI; a large one, e.g. 1e30, never reached)"
                };
                return bad(name, v, allowed);
            }
        }
        if let Some(&(name, v)) = dashpots.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            return bad(name, v, "a finite number >= 0 (SI)");
        }
        Ok(())
    }

    fn history_at_creation(&self, bodies: &PairBodies) -> [f64; 4] {
        let r0 = bodies.pos[0] - bodies.pos[1];
        [r0.length(), r0.x, r0.y, r0.z]
    }

    fn evaluate(
        &self,
        contact: &LawParams,
        geom: &BondGeom,
        bodies: &PairBodies,
        increment: &PairIncrement,
        history: &[f64; 4],
        state: &mut BondState,
        _dt: f64,
    ) -> PairLoads {
        if state.status.is_broken() {
            return match self.after_break {
                AfterBreak::Contact => contact_after_break(contact, geom, bodies, increment, state),
                AfterBreak::None => PairLoads::default(),
            };
        }
        let law = self.for_bond(contact, geom, bodies);
        let r0 = DVec3::new(history[1], history[2], history[3]);
        let mut loads = law.elastic(bodies, r0);
        if law.breaks && loads.breaking >= 1.0 {
            // As LAMMPS: the breaking step applies nothing.
            let status = if loads.tensile {
                BondStatus::BrokenTension
            } else {
                BondStatus::BrokenShear
            };
            mark_broken(state, status);
            state.shear_disp = DVec3::ZERO;
            return PairLoads::default();
        }
        law.damp(bodies, &mut loads);
        let scale = if law.smooth {
            let b2 = loads.breaking * loads.breaking;
            1.0 - b2 * b2
        } else {
            1.0
        };
        PairLoads {
            force_on_i: -scale * loads.force_i_on_j,
            torque_on_i: scale * loads.torque_on_i,
            torque_on_j: scale * loads.torque_on_j,
        }
    }

    fn stiffness(&self, contact: &LawParams, geom: &BondGeom, bodies: &PairBodies) -> LawStiffness {
        let law = self.for_bond(contact, geom, bodies);
        let r0 = (bodies.pos[0] - bodies.pos[1]).length();
        let (kr, ks) = if law.normalize {
            (law.kr / r0, law.ks / r0)
        } else {
            (law.kr, law.ks)
        };
        LawStiffness {
            normal: kr,
            shear: ks,
            bending: law.kb,
            twisting: law.kt,
            dashpot: law.gnorm.max(law.gslide),
            rotational_dashpot: law.groll.max(law.gtwist) + law.gslide * 0.25 * r0 * r0,
        }
    }
}

#[cfg(test)]
mod tests;
