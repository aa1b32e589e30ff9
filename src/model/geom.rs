//! What an interface is, apart from how it behaves (as YADE keeps its Ig2 geometry functors
//! apart from its Law2 laws): the constants of one bond, fixed when it is created. The laws
//! (`normal`, `shear`, `bond`) read them; `pair` makes them from two spheres.

/// Constants of one bond, fixed when the bond is created (Eqs. 17, 21, 30). `repr(C)`: the
/// vector bond pass loads four of them as four 32-byte rows.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[repr(C)]
pub struct BondGeom {
    /// d0: the equilibrium centre distance, the initial distance (Eq. 17) [m].
    pub d0: f64,
    /// Ā = α·π·r_c², the effective interface area (Eq. 21) [m²].
    pub area: f64,
    /// K_n0 = Ā·E0/d0, the initial normal stiffness (Eq. 30) [N/m].
    pub kn: f64,
    /// C_n, the local normal damping coefficient (Eqs. 27, 30) [N·s/m].
    pub cn: f64,
}
