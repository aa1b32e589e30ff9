"""demlab: a virtual rock- and concrete-mechanics laboratory.

Bonded discrete elements with the local constitutive model of Oñate, Zárate, Miquel,
Santasusana, Celigueta et al., scripted from Python over the same session API as the
``demlab`` command line and the desktop lab::

    import demlab
    spec = demlab.Specimen.load("specimens/cement-ucs.toml")
    spec.spheres = 4000
    s = demlab.Session(spec)
    s.advance(20000)
    s.samples()["axial_stress_mpa"]      # a NumPy array, the CSV's column
    s.summary()["peak_stress_mpa"]

See ``help(demlab.Session)``, ``help(demlab.Specimen)`` and ``demlab.law``.
"""

from ._lib import (  # noqa: F401
    TESTS,
    InstabilityError,
    Session,
    Specimen,
    __version__,
    calibrate,
    validate,
)
from . import law  # noqa: F401
from .progress import print_progress, tqdm_progress  # noqa: F401

__all__ = [
    "Specimen",
    "Session",
    "InstabilityError",
    "validate",
    "calibrate",
    "law",
    "TESTS",
    "print_progress",
    "tqdm_progress",
    "__version__",
]
