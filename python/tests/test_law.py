"""demlab.law against the closed forms the Rust tests check (Eqs. 42, 46, 49, 52-53)."""

import numpy as np
import pytest

import demlab
from conftest import SPECIMENS


@pytest.fixture(scope="module")
def spec():
    return demlab.Specimen.load(SPECIMENS / "cement-ucs.toml")


def test_envelope_is_fig_10(spec):
    e0 = spec["material.young_modulus_gpa"] * 1e3  # MPa
    lcs = spec["material.limit_compressive_stress_mpa"]
    yrc = spec["material.young_modulus_reduction"]
    e1 = lcs[0] / e0
    e2 = e1 + (lcs[1] - lcs[0]) * yrc[0] / e0
    e3 = e2 + (lcs[2] - lcs[1]) * yrc[1] / e0
    strain = np.array([0.5 * e1, e1, e2, e3, e3 + 1e-3])
    stress = demlab.law.envelope(spec, strain)
    assert stress.shape == strain.shape
    np.testing.assert_allclose(
        stress, [0.5 * lcs[0], lcs[0], lcs[1], lcs[2], lcs[2] + 1e-3 * e0 / yrc[2]], rtol=1e-12
    )
    tangent = demlab.law.envelope_tangent(spec, [0.5 * e1, 0.5 * (e1 + e2), 0.5 * (e2 + e3), 2 * e3])
    np.testing.assert_allclose(tangent, [1, 1 / yrc[0], 1 / yrc[1], 1 / yrc[2]], rtol=1e-12)
    # A scalar in, a float out.
    assert isinstance(demlab.law.envelope(spec, 0.5 * e1), float)


def test_softening_is_eq_49_and_the_secant_eq_46():
    x = np.array([0.5, 1.0, 1.25, 1.5, 3.0])
    np.testing.assert_allclose(demlab.law.softening_damage(x, 0.5), [0, 0, 0.5, 1, 1])
    assert demlab.law.softening_damage(1.01, 0.0) == 1.0
    d = np.linspace(0, 1, 5)
    np.testing.assert_allclose(demlab.law.secant_stiffness(d, 2.0), (1 - d) / (1 + 2 * d))


def test_shear_strength_is_eq_42(spec):
    tau, mu1 = spec["material.shear_strength_mpa"], spec["material.static_friction"]
    np.testing.assert_allclose(
        demlab.law.shear_strength_mpa(spec, [-10.0, 0.0, 1.0]), [tau + 10 * mu1, tau, tau]
    )


def test_normal_response_loads_softens_and_breaks(spec):
    e0 = spec["material.young_modulus_gpa"] * 1e3
    st = spec["material.tensile_strength_mpa"]
    delta = spec["material.softening_normal"]
    onset = st / e0
    path = np.array([0.5, 1.0, 1 + delta / 2, 1 + delta, 2 + delta]) * onset
    r = demlab.law.normal_response(spec, path)
    np.testing.assert_allclose(r["damage"], [0, 0, 0.5, 1, 1], atol=1e-12)
    np.testing.assert_allclose(r["stress_mpa"][:2], [0.5 * st, st], rtol=1e-12)
    # On the softening branch the force falls linearly to zero at u^f = u^l (1 + δ).
    assert r["stress_mpa"][2] == pytest.approx(0.5 * st, rel=1e-9)
    np.testing.assert_allclose(r["stress_mpa"][3:], [0.0, 0.0], atol=1e-12 * st)


def test_shear_response_peaks_at_the_cohesion_and_breaks(spec):
    e0 = spec["material.young_modulus_gpa"] * 1e3
    nu = spec["material.poisson_ratio"]
    tau = spec["material.shear_strength_mpa"]
    ks = e0 / (2 * (1 + nu))  # Eq. 36
    onset = tau / ks
    r = demlab.law.shear_response(spec, np.linspace(0, 5 * onset, 501))
    assert r["shear_stress_mpa"].max() == pytest.approx(tau, rel=1e-2)
    assert r["status"][-1] == 2 and r["damage_shear"][-1] == 1.0
    # Broken with no compression: Coulomb's law leaves nothing.
    assert r["shear_stress_mpa"][-1] == pytest.approx(0.0, abs=1e-12)
