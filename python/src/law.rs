//! `demlab.law`: the bond law's pure functions (`demlab::model`) on NumPy arrays, for plotting
//! the paper's 1-D curves (Fig. 8's softening, Fig. 10's envelope, Eq. 42's strength).
//!
//! The law works in forces and displacements of one bond; these functions call it on a bond of
//! unit length d0 and unit area Ā with K_n0 = E0 (Eq. 30), so a displacement reads as a strain
//! and a force as a stress: the curves are the paper's stress–strain figures, in MPa.

use crate::specimen::PySpecimen;
use demlab::model::{
    BondGeom, BondKinematics, BondState, LawParams, bond_law, compression_envelope_and_tangent,
    linear_softening_damage, normal_law, secant_factor, shear_strength,
};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayLikeDyn, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

type ArrayIn<'py> = PyArrayLikeDyn<'py, f64, numpy::AllowTypeChange>;

/// The unit bond: d0 = 1 m, Ā = 1 m², K_n0 = E0, no damping.
fn unit_bond(p: &LawParams) -> BondGeom {
    BondGeom {
        d0: 1.0,
        area: 1.0,
        kn: p.young_modulus,
        cn: 0.0,
    }
}

/// `f` applied elementwise, the result in the input's shape (a float for a scalar).
fn map<'py>(py: Python<'py>, x: &ArrayIn<'py>, f: impl Fn(f64) -> f64) -> PyResult<Py<PyAny>> {
    let a = x.as_array();
    if a.ndim() == 0 {
        return Ok(f(a.iter().copied().next().unwrap_or(f64::NAN))
            .into_pyobject(py)?
            .into_any()
            .unbind());
    }
    let out: Bound<'py, PyArrayDyn<f64>> = a.mapv(f).into_pyarray(py);
    Ok(out.into_any().unbind())
}

fn vec_of(x: &PyReadonlyArrayDyn<'_, f64>) -> Vec<f64> {
    x.as_array().iter().copied().collect()
}

/// Fig. 10's compressive envelope (Eqs. 52a, 53): the stress [MPa] at compressive strain
/// `strain` (≥ 0) loading monotonically.
#[pyfunction]
fn envelope(py: Python<'_>, specimen: &PySpecimen, strain: ArrayIn<'_>) -> PyResult<Py<PyAny>> {
    let p = specimen.inner.law();
    let g = unit_bond(p);
    map(py, &strain, |e| {
        compression_envelope_and_tangent(p, &g, e.max(0.0)).0 * 1e-6
    })
}

/// E_T/E0 on Fig. 10's envelope at compressive strain `strain`: 1, then 1/YRC1..3 (Eq. 53).
#[pyfunction]
fn envelope_tangent(
    py: Python<'_>,
    specimen: &PySpecimen,
    strain: ArrayIn<'_>,
) -> PyResult<Py<PyAny>> {
    let p = specimen.inner.law();
    let g = unit_bond(p);
    map(py, &strain, |e| {
        compression_envelope_and_tangent(p, &g, e.max(0.0)).1
    })
}

/// Eq. 49's damage at normalised displacement `x = u/u^l` for softening δ: 0 up to 1,
/// (x − 1)/δ on the softening branch, 1 from 1 + δ on.
#[pyfunction]
fn softening_damage(py: Python<'_>, x: ArrayIn<'_>, softening: f64) -> PyResult<Py<PyAny>> {
    map(py, &x, |v| linear_softening_damage(v, softening))
}

/// Eq. 46's secant stiffness factor K^d/K = (1 − d)/(1 + δ·d) of a bond with damage d.
#[pyfunction]
fn secant_stiffness(py: Python<'_>, damage: ArrayIn<'_>, softening: f64) -> PyResult<Py<PyAny>> {
    map(py, &damage, |d| secant_factor(d, softening))
}

/// Eq. 42's shear strength [MPa] of an intact bond under normal stress `normal_stress_mpa`
/// (+ tension): τ_f + μ1·|σ_n| in compression; in tension τ_f (Fig. 7a) or
/// τ_f·(1 − σ_n/σ_t) (Fig. 7b), as the specimen's `failure_criterion` says.
#[pyfunction]
fn shear_strength_mpa(
    py: Python<'_>,
    specimen: &PySpecimen,
    normal_stress_mpa: ArrayIn<'_>,
) -> PyResult<Py<PyAny>> {
    let p = specimen.inner.law();
    let g = unit_bond(p);
    map(py, &normal_stress_mpa, |s| {
        shear_strength(p, &g, s * 1e6) * 1e-6
    })
}

/// The normal law along a path of normal strains u_n/d0 (+ opening), loading and unloading
/// as the path goes (Figs. 8 and 10, Eqs. 46–53): a dict of `stress_mpa` (+ tension),
/// `damage` (d_n) and `plastic_strain` (δ_p/d0), each the path's shape.
#[pyfunction]
fn normal_response<'py>(
    py: Python<'py>,
    specimen: &PySpecimen,
    strain: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = specimen.inner.law();
    let g = unit_bond(p);
    let path = vec_of(&strain);
    let (mut plastic, mut damage) = (0.0, 0.0);
    let mut out = [Vec::new(), Vec::new(), Vec::new()];
    for e in path {
        let r = normal_law(p, &g, plastic, damage, 0.0, e, damage < 1.0);
        plastic = r.plastic_compaction;
        damage = r.damage_normal;
        out[0].push(r.force * 1e-6);
        out[1].push(damage);
        out[2].push(plastic);
    }
    let d = PyDict::new(py);
    let shape = strain.as_array().shape().to_vec();
    for (name, v) in ["stress_mpa", "damage", "plastic_strain"].iter().zip(out) {
        let a = numpy::ndarray::ArrayD::from_shape_vec(shape.clone(), v).expect("the path's shape");
        d.set_item(*name, a.into_pyarray(py))?;
    }
    Ok(d)
}

/// The whole bond law (normal, then shear with Eq. 42's strength, softening by Eq. 49 and
/// Coulomb with μ2 once broken, Eq. 45) along a path of shear strains u_s/d0 at a fixed normal
/// strain `normal_strain` (+ opening): a dict of `shear_stress_mpa`, `normal_stress_mpa`,
/// `damage_shear` and `status` (0 intact, 1 broken in tension, 2 in shear).
#[pyfunction]
#[pyo3(signature = (specimen, shear_strain, normal_strain = 0.0))]
fn shear_response<'py>(
    py: Python<'py>,
    specimen: &PySpecimen,
    shear_strain: PyReadonlyArrayDyn<'py, f64>,
    normal_strain: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let p = specimen.inner.law();
    let g = unit_bond(p);
    let mut state = BondState::default();
    let mut last = 0.0;
    let (mut tau, mut sigma, mut ds, mut status) = (vec![], vec![], vec![], vec![]);
    for s in vec_of(&shear_strain) {
        let kin = BondKinematics {
            normal_disp: normal_strain,
            normal_vel: 0.0,
            shear_increment: glam::DVec3::new(s - last, 0.0, 0.0),
        };
        last = s;
        let (force, next) = bond_law(p, &g, &state, &kin);
        state = next;
        tau.push(force.shear.x * 1e-6);
        sigma.push(force.normal_elastic * 1e-6);
        ds.push(state.damage_shear);
        status.push(state.status as u8);
    }
    let d = PyDict::new(py);
    d.set_item("shear_stress_mpa", tau.into_pyarray(py))?;
    d.set_item("normal_stress_mpa", sigma.into_pyarray(py))?;
    d.set_item("damage_shear", ds.into_pyarray(py))?;
    d.set_item("status", status.into_pyarray(py))?;
    Ok(d)
}

/// The `demlab.law` submodule.
pub fn module(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    let m = PyModule::new(py, "law")?;
    m.add_function(wrap_pyfunction!(envelope, &m)?)?;
    m.add_function(wrap_pyfunction!(envelope_tangent, &m)?)?;
    m.add_function(wrap_pyfunction!(softening_damage, &m)?)?;
    m.add_function(wrap_pyfunction!(secant_stiffness, &m)?)?;
    m.add_function(wrap_pyfunction!(shear_strength_mpa, &m)?)?;
    m.add_function(wrap_pyfunction!(normal_response, &m)?)?;
    m.add_function(wrap_pyfunction!(shear_response, &m)?)?;
    Ok(m)
}
