//! What a bond keeps of its constants, apart from the bond pass that reads them (the scalar
//! pass of `bonds` and the lanes of `simd`), so neither imports the other for them.

use crate::model::{BondGeom, normal_stiffness};

/// What a bond stores of its constants ([`BondGeom`]): d0, Ā and C_n. K_n0 = Ā·E0/d0 is
/// derived where it is used, by the expression that made it ([`normal_stiffness`], so the
/// same bits): 24 bytes a bond instead of 32 (40 MB at a million spheres).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[repr(C)]
pub struct BondConstants {
    /// d0, the initial centre distance (Eq. 17) [m].
    pub d0: f64,
    /// Ā, the effective interface area (Eq. 21) [m²].
    pub area: f64,
    /// C_n, the local normal damping coefficient (Eqs. 27, 30) [N·s/m].
    pub cn: f64,
}

impl BondConstants {
    pub fn of(g: &BondGeom) -> BondConstants {
        BondConstants {
            d0: g.d0,
            area: g.area,
            cn: g.cn,
        }
    }

    /// The law's constants, K_n0 derived with the bonds' E0.
    #[inline(always)]
    pub fn geom(&self, young_modulus: f64) -> BondGeom {
        BondGeom {
            d0: self.d0,
            area: self.area,
            kn: normal_stiffness(self.area, young_modulus, self.d0),
            cn: self.cn,
        }
    }
}
