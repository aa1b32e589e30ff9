"""A cement UCS from Python: its stress-strain curve, the broken bonds coloured by mode, and
a sweep over three confinements, in one matplotlib figure.

    python python/examples/ucs.py [SPHERES] [OUT.png]

(2,000 spheres by default: about a minute on two cores; the paper's mesh is 42,000.)
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import demlab  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
spheres = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
out = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else "demlab-out/python-ucs.png")
out.parent.mkdir(parents=True, exist_ok=True)

# The UCS, run past its peak to the file's stop rule.
spec = demlab.Specimen.load(ROOT / "specimens" / "cement-ucs.toml")
spec.spheres = spheres
ucs = demlab.Session(spec)
ucs.run(progress=demlab.print_progress(every=25))
samples = ucs.samples()
summary = ucs.summary()
print(f"UCS {summary['peak_stress_mpa']:.2f} MPa, E {summary['young_modulus_gpa']:.2f} GPa")

fig, (curve, cracks, sweep) = plt.subplots(1, 3, figsize=(15, 4.8))
curve.plot(100 * samples["axial_strain"], samples["axial_stress_mpa"], label="axial")
curve.plot(-100 * samples["radial_strain"], samples["axial_stress_mpa"], label="radial (−)")
curve.set(xlabel="strain [%]", ylabel="axial stress [MPa]", title=f"cement UCS, {spheres} spheres")
curve.legend()

# The broken bonds at their midpoints, seen from the side: red in tension, blue in shear.
pos = ucs.positions()
bonds = ucs.bonds()
broken = bonds["status"] > 0
pairs = bonds["pairs"][broken]
mid = 0.5 * (pos[pairs[:, 0]] + pos[pairs[:, 1]])
colour = np.where(bonds["status"][broken] == 1, "tab:red", "tab:blue")
cracks.scatter(1e3 * mid[:, 0], 1e3 * mid[:, 2], c=colour, s=3)
cracks.set(xlabel="x [mm]", ylabel="z [mm]", aspect="equal",
           title=f"{broken.sum()} broken bonds (red tension, blue shear)")

# The brittle-ductile transition: the triaxial at three confinements.
for psi in (500, 1000, 2000):
    tri = demlab.Specimen.load(ROOT / "specimens" / f"cement-triaxial-{psi}psi.toml")
    tri.spheres = spheres
    s = demlab.Session(tri)
    s.run()
    t = s.samples()
    sweep.plot(100 * t["axial_strain"], t["deviatoric_stress_mpa"], label=f"{psi} psi")
    print(f"{psi} psi: peak {s.summary()['peak_stress_mpa']:.2f} MPa")
sweep.set(xlabel="axial strain [%]", ylabel="deviatoric stress [MPa]", title="triaxial sweep")
sweep.legend()
fig.tight_layout()
fig.savefig(out, dpi=110)
print(f"wrote {out}")
