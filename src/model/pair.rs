//! The constants of an interface from its two spheres (the "Ip2" step in YADE's terms): run
//! once, when a bond is created within β (Eq. 16) or a frictional contact enters the list, so
//! the law itself never mixes sphere properties.

use super::geom::BondGeom;
use super::params::DampingReading;
use std::f64::consts::PI;

/// The parts of the model that turn two spheres into interface constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterfaceModel {
    /// E0 [Pa] (Eq. 30).
    pub young_modulus: f64,
    /// α of Eq. 21 [-].
    pub alpha: f64,
    /// ξ of Eq. 27 [-].
    pub local_damping: f64,
    pub damping_reading: DampingReading,
}

/// m_ij = m_i m_j/(m_i + m_j) (Eq. 28) [kg].
#[inline]
pub fn reduced_mass(mi: f64, mj: f64) -> f64 {
    mi * mj / (mi + mj)
}

impl InterfaceModel {
    /// C_n for a pair (Eqs. 27, 30) under the chosen reading [N·s/m].
    pub fn damping_coefficient(&self, kn: f64, m_ij: f64, r_c: f64, d: f64) -> f64 {
        let critical = 2.0 * (m_ij * kn).sqrt();
        match self.damping_reading {
            DampingReading::FractionOfCritical => self.local_damping * critical,
            DampingReading::LiteralEq30 => {
                PI * r_c * self.alpha * self.local_damping / d * critical
            }
        }
    }

    /// The constants of an interface of length `d` between spheres of radii `ri`, `rj` and
    /// masses `mi`, `mj`: Ā = α·π·r_c² with r_c the smaller radius (Eq. 21, §4.1),
    /// K_n0 = Ā·E0/d (Eq. 30) and C_n (Eqs. 27, 30). A bond takes d = d0, its initial
    /// centre distance (Eq. 17); a frictional contact d = r_i + r_j.
    pub fn interface(&self, ri: f64, rj: f64, mi: f64, mj: f64, d: f64) -> BondGeom {
        let r_c = ri.min(rj);
        let area = self.alpha * PI * r_c * r_c;
        let kn = normal_stiffness(area, self.young_modulus, d);
        let m_ij = reduced_mass(mi, mj);
        BondGeom {
            d0: d,
            area,
            kn,
            cn: self.damping_coefficient(kn, m_ij, r_c, d),
        }
    }
}

/// K_n0 = Ā·E0/d (Eq. 30). One expression for every use, so a stiffness derived again from
/// a bond's stored Ā and d0 has the bits of the one computed at its creation.
#[inline(always)]
pub fn normal_stiffness(area: f64, young_modulus: f64, d: f64) -> f64 {
    area * young_modulus / d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiffness_follows_the_smaller_sphere_and_the_length() {
        let m = InterfaceModel {
            young_modulus: 10e9,
            alpha: 1.2,
            local_damping: 0.9,
            damping_reading: DampingReading::FractionOfCritical,
        };
        let g = m.interface(1e-3, 2e-3, 1e-5, 8e-5, 3e-3);
        let area = 1.2 * PI * 1e-6;
        assert!((g.area - area).abs() < 1e-18);
        assert!((g.kn - area * 10e9 / 3e-3).abs() < 1e-6 * g.kn);
        // ξ is the damping ratio of the two-body oscillator (Eq. 27).
        let m_ij = 1e-5 * 8e-5 / 9e-5;
        assert!((g.cn / (2.0 * (m_ij * g.kn).sqrt()) - 0.9).abs() < 1e-12);
    }
}
