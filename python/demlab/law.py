"""The bond law's pure functions on NumPy arrays (paper §7–§8).

Each function evaluates demlab's own law (the Rust functions the solver steps with) on a bond
of unit length and unit area with K_n0 = E0 (Eq. 30), so displacements read as strains and
forces as stresses [MPa]::

    import numpy as np, matplotlib.pyplot as plt, demlab
    spec = demlab.Specimen.load("specimens/cement-ucs.toml")
    e = np.linspace(0, 0.01, 500)
    plt.plot(e, demlab.law.envelope(spec, e))          # Fig. 10
"""

from ._lib import law as _law

envelope = _law.envelope
envelope_tangent = _law.envelope_tangent
softening_damage = _law.softening_damage
secant_stiffness = _law.secant_stiffness
shear_strength_mpa = _law.shear_strength_mpa
normal_response = _law.normal_response
shear_response = _law.shear_response

__all__ = [
    "envelope",
    "envelope_tangent",
    "softening_damage",
    "secant_stiffness",
    "shear_strength_mpa",
    "normal_response",
    "shear_response",
]
