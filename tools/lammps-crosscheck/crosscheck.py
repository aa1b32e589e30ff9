#!/usr/bin/env python3
"""demlab against LAMMPS on the same bonded specimen (docs/laws.md).

For each case (tension.toml: glued ends pulled apart; compression.toml: pushed together) packs the
specimen with demlab, writes it as a LAMMPS data file, runs demlab's test and LAMMPS'
(in.crosscheck.lmp) on the same spheres, bonds, law, time step and loading, and compares the load
against the top's displacement: before the first break, at the peak, and the broken bonds at the end.
Prints a line a case and ends with `crosscheck: elastic X % peak Y % broken Z %`, each the larger of
the two cases' in size. CASES=tension,compression (the default) picks them, SPEC one file instead.
REPEATS=K runs each case K times in both codes, the loading rate of run k times 1 + 1e-9 k, and
compares the broken counts' means against their scatter (ensemble()).
Standard library only.
"""
import csv, math, os, subprocess, sys, tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
COEFFS = ["Kr", "Ks", "Kt", "Kb", "Fcr", "Fcs", "Tct", "Tcb", "gnorm", "gslide", "groll", "gtwist"]


def run(cmd, log, env=None):
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, env=env)
    if r.returncode != 0:
        sys.exit(f"crosscheck: {' '.join(cmd)} failed, see {log}")
    return open(log).read()


def atoms(data):
    """(z, radius) of each atom of a bpm/sphere data file."""
    out, inside = [], False
    for line in open(data):
        if line.startswith("Atoms"):
            inside = True
            continue
        if inside and line.startswith("Bonds"):
            break
        cols = line.split()
        if inside and len(cols) >= 8:
            out.append((float(cols[7]), 0.5 * float(cols[3])))
    return out


def interpolate(xs, ys, x):
    for k in range(1, len(xs)):
        if xs[k] >= x:
            t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]) if xs[k] != xs[k - 1] else 0.0
            return ys[k - 1] + t * (ys[k] - ys[k - 1])
    return ys[-1]


def perturbed(spec_path, out, factor):
    """A copy of the specimen file in `out` with its loading rate times `factor` (1 + 1e-9 k): the
    same test to nine digits, whose last bits differ from the first step on."""
    lines = open(spec_path).read().splitlines(keepends=True)
    key = "axial_strain_rate_per_s"
    for n, line in enumerate(lines):
        if line.split("=")[0].strip() == key:
            value = float(line.split("=")[1].split("#")[0])
            lines[n] = f"{key} = {value * factor!r}\n"
    path = os.path.join(out, os.path.basename(spec_path))
    open(path, "w").write("".join(lines))
    return path


def run_case(spec_path, out, demlab, lmp, spheres, factor=1.0):
    """The figures of one specimen: (elastic, peak, broken) as fractions, and the two codes' broken
    counts where each load has halved past its peak."""
    os.makedirs(out, exist_ok=True)
    if factor != 1.0:
        spec_path = perturbed(spec_path, out, factor)
    spec = tomllib.load(open(spec_path, "rb"))
    # +1: the load is a pull (direct tension); -1: a push (glued compression).
    sense = -1.0 if spec["test"] == "glued-compression" else 1.0
    law = spec["bond_law"]
    if law.get("after_break") != "none" or spec["model"]["global_damping_translation"] != 0:
        sys.exit(f"crosscheck: {spec_path} must keep after_break = none and no global damping")

    data = os.path.join(out, "specimen.data")
    run([demlab, "pack", spec_path, "--spheres", spheres, "--lammps-data", data],
        os.path.join(out, "pack.log"))
    log = run([demlab, "run", spec_path, "--spheres", spheres, "--no-png", "--sample-every", "50",
               "--csv", os.path.join(out, "demlab.csv"),
               "--summary", os.path.join(out, "demlab.json")], os.path.join(out, "demlab.log"))
    import json
    dt = json.load(open(os.path.join(out, "demlab.json")))["dt_s"]
    rows = list(csv.DictReader(open(os.path.join(out, "demlab.csv"))))
    steps = int(rows[-1]["step"])

    za = atoms(data)
    zlo = min(z - r for z, r in za)
    zhi = max(z + r for z, r in za)
    length = zhi - zlo
    section = math.pi * (0.5e-3 * spec["geometry"]["diameter_mm"]) ** 2
    rate = spec["loading"]["axial_strain_rate_per_s"]
    young = spec["material"]["young_modulus_gpa"] * 1e9
    density = spec["material"]["density_g_cc"] * 1000.0
    speed = sense * rate * length
    tramp = 5.0 * length / math.sqrt(young / density)
    largest = 2.0 * max(r for _, r in za)

    env = dict(os.environ)
    lib = os.path.join(os.path.dirname(os.path.dirname(lmp)), "lib")
    if os.path.isdir(lib):
        env["LD_LIBRARY_PATH"] = lib + ":" + env.get("LD_LIBRARY_PATH", "")
    var = {"data": data, "dt": repr(dt), "zlo": repr(zlo), "zhi": repr(zhi), "speed": repr(speed),
           "tramp": repr(tramp), "steps": str(steps + steps // 5 + 1000), "every": "50", "cutoff": repr(largest)}
    var.update({k: repr(float(law[k])) for k in COEFFS})
    # bond_style's options, LAMMPS' defaults where the file gives none (as demlab's).
    for option, default in (("smooth", True), ("break", True), ("normalize", False)):
        var[option] = "yes" if law.get(option, default) else "no"
    # The numbers as an include file: a negative value after -var would read as a switch.
    vars_file = os.path.join(out, "vars.lmp")
    with open(vars_file, "w") as f:
        for k, v in var.items():
            style = "string" if k in ("data", "smooth", "break", "normalize") else "equal"
            f.write(f"variable {k} {style} {v}\n")
    cmd = [lmp, "-in", os.path.join(HERE, "in.crosscheck.lmp"), "-log", os.path.join(out, "lammps.log"),
           "-screen", "none", "-var", "vars", vars_file]
    run(cmd, os.path.join(out, "lammps.out"), env)

    # LAMMPS: step time dz ftop fbot intact; the pull is half the ends' difference, as demlab's.
    lrows, inside, version = [], False, "?"
    for line in open(os.path.join(out, "lammps.log")):
        if line.startswith("LAMMPS ("):
            version = line.strip()
        cols = line.split()
        if cols[:2] == ["Step", "v_tt"]:
            inside = True
            continue
        if inside:
            if cols and cols[0] == "Loop":
                break
            if len(cols) == 6:
                lrows.append([float(c) for c in cols])
    nbonds = next(int(l.split()[0]) for l in open(data) if l.strip().endswith(" bonds"))
    # The test's own sense: extension and pull, or shortening and push.
    l_disp = [sense * r[2] for r in lrows]
    l_force = [sense * 0.5 * (r[4] - r[3]) for r in lrows]
    l_broken = [nbonds - r[5] for r in lrows]

    d_disp = [-sense * float(r["axial_strain"]) * length for r in rows]
    d_force = [-sense * float(r["axial_stress_mpa"]) * 1e6 * section for r in rows]
    d_broken = [int(r["broken_tension"]) + int(r["broken_shear"]) for r in rows]

    def first_break(disp, broken):
        return next((d for d, b in zip(disp, broken) if b > 0), disp[-1])

    elastic_end = min(first_break(d_disp, d_broken), first_break(l_disp, l_broken))
    worst, points = 0.0, 0
    f_scale = max(abs(interpolate(l_disp, l_force, elastic_end)), 1e-30)
    for d, f in zip(d_disp, d_force):
        if 0.2 * elastic_end <= d <= elastic_end:
            fl = interpolate(l_disp, l_force, d)
            worst = max(worst, abs(f - fl) / f_scale)
            points += 1
    peak_d, peak_l = max(d_force), max(l_force)
    peak = (peak_d - peak_l) / peak_l
    # The broken bonds when each code's own load has halved past its peak: a snap's cascade runs
    # at different moments in the two codes (a sensitive instability), so the same step catches
    # them at different points of it, and after it the released halves ring and break more. LAMMPS
    # runs a fifth longer than demlab so that it gets there too.
    fraction = 0.5

    def at_the_end(force, broken):
        k = force.index(max(force))
        return next((b for f, b in zip(force[k:], broken[k:]) if f < fraction * force[k]),
                    broken[-1])

    end_d, end_l = at_the_end(d_force, d_broken), at_the_end(l_force, l_broken)
    broken = (end_d - end_l) / max(end_l, 1)
    with open(os.path.join(out, "crosscheck.txt"), "w") as f:
        f.write(f"{version}\nspheres {len(za)} bonds {nbonds} dt {dt:e} s steps {steps}\n"
                f"first break: demlab {first_break(d_disp, d_broken):e} m, "
                f"LAMMPS {first_break(l_disp, l_broken):e} m\n"
                f"elastic: {points} samples, largest difference {100 * worst:.3f} % of the pull "
                f"at the first break ({f_scale:.4g} N)\n"
                f"peak: demlab {peak_d:.5g} N, LAMMPS {peak_l:.5g} N\n"
                f"broken where the load fell below {fraction:g} of its peak: demlab {end_d}, "
                f"LAMMPS {end_l:.0f}\n")
    print(open(os.path.join(out, "crosscheck.txt")).read(), end="")
    print(f"crosscheck ({spec['test']}): elastic {100 * worst:.2f} % peak {100 * peak:+.2f} % "
          f"broken {100 * broken:+.2f} %")
    return worst, peak, broken, end_d, end_l


def spread(counts):
    """Mean and sample standard deviation."""
    mean = sum(counts) / len(counts)
    var = sum((c - mean) ** 2 for c in counts) / max(len(counts) - 1, 1)
    return mean, math.sqrt(var)


def ensemble(spec_path, out, demlab, lmp, spheres, repeats):
    """The broken count's own scatter: the case run `repeats` times in both codes, the loading rate
    of run k times 1 + 1e-9 k (a perturbation far below any measured difference). If the two codes'
    counts differ by what one code's runs differ among themselves, the count past the snap is a
    chaotic quantity and the codes agree within its scatter; the means are then what compares."""
    runs = [run_case(spec_path, os.path.join(out, f"run{k}"), demlab, lmp, spheres, 1.0 + 1e-9 * k)
            for k in range(repeats)]
    d_mean, d_sd = spread([r[3] for r in runs])
    l_mean, l_sd = spread([r[4] for r in runs])
    # The difference of the means against its standard error.
    se = math.sqrt((d_sd ** 2 + l_sd ** 2) / repeats)
    line = (f"ensemble ({os.path.basename(spec_path)[:-5]}, {repeats} runs a code): broken demlab "
            f"{d_mean:.1f} +- {d_sd:.1f}, LAMMPS {l_mean:.1f} +- {l_sd:.1f}; means "
            f"{100 * (d_mean - l_mean) / l_mean:+.2f} % apart ({(d_mean - l_mean) / max(se, 1e-30):+.2f} "
            f"standard errors); one code's scatter {100 * d_sd / d_mean:.1f} % (demlab), "
            f"{100 * l_sd / l_mean:.1f} % (LAMMPS)")
    print(line)
    return runs[0][:3], (d_mean - l_mean) / l_mean


def main():
    demlab = os.environ.get("DEMLAB", os.path.join(HERE, "../../target/release/demlab"))
    lmp = os.environ.get(
        "LMP_BIN", os.path.expanduser("~/.cache/demlab-bench/lammps-bpm/bin/lmp")
    )
    spheres = os.environ.get("SPHERES", "2000")
    out = os.environ.get("OUT", "crosscheck-out")
    if "SPEC" in os.environ:
        specs = [os.environ["SPEC"]]
    else:
        cases = os.environ.get("CASES", "tension,compression").split(",")
        specs = [os.path.join(HERE, f"{c}.toml") for c in cases]
    repeats = int(os.environ.get("REPEATS", "1"))
    if repeats > 1:
        results = [ensemble(p, os.path.join(out, os.path.basename(p)[:-5]), demlab, lmp, spheres,
                            repeats) for p in specs]
        largest = max((r[1] for r in results), key=abs)
        print(f"crosscheck ensemble: broken means {100 * largest:+.2f} % apart")
        return
    figures = [run_case(p, os.path.join(out, os.path.basename(p)[:-5]), demlab, lmp, spheres)[:3]
               for p in specs]
    largest = [max((f[k] for f in figures), key=abs) for k in range(3)]
    print(f"crosscheck: elastic {100 * largest[0]:.2f} % peak {100 * largest[1]:+.2f} % "
          f"broken {100 * largest[2]:+.2f} %")


if __name__ == "__main__":
    main()
