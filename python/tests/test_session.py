"""demlab.Session: the same run as the command line, arrays, checkpoints both ways, Ctrl-C."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import demlab
from conftest import ROOT, SPECIMENS, SPHERES


def summary_without_times(path_or_dict):
    d = path_or_dict if isinstance(path_or_dict, dict) else json.loads(path_or_dict.read_text())
    return {k: v for k, v in d.items() if k != "wall_s"}


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory, cli):
    """The command line's run of the small UCS: its CSV and summary."""
    out = tmp_path_factory.mktemp("cli")
    cli(
        "run", SPECIMENS / "cement-ucs.toml", "--spheres", SPHERES, "--seed", 1,
        "--threads", 1, "--csv", out / "run.csv", "--summary", out / "run.json",
    )
    return out / "run.csv", out / "run.json"


def test_a_run_is_the_command_lines_byte_for_byte(tmp_path, small_ucs, cli_run):
    csv, summary = cli_run
    s = demlab.Session(
        small_ucs, threads=2, csv=tmp_path / "run.csv", summary=tmp_path / "run.json"
    )
    assert s.run() is True
    s.finish()
    assert (tmp_path / "run.csv").read_bytes() == csv.read_bytes()
    assert s.csv_text() == csv.read_text()
    assert summary_without_times(tmp_path / "run.json") == summary_without_times(summary)
    assert summary_without_times(s.summary()) == summary_without_times(summary)


def test_arrays_have_the_shapes_and_dtypes(small_ucs):
    s = demlab.Session(small_ucs, threads=1)
    assert not s.advance(2000)
    n = len(s)
    assert s.positions().shape == (n, 3) and s.positions().dtype == np.float64
    assert s.velocities().shape == (n, 3)
    assert s.displacements().shape == (n, 3)
    assert s.radii().shape == (n,) and (s.radii() > 0).all()
    assert s.damage().shape == (n,)
    b = s.bonds()
    m = b["pairs"].shape[0]
    assert b["pairs"].shape == (m, 2) and b["pairs"].dtype == np.uint32
    assert (b["pairs"][:, 0] < b["pairs"][:, 1]).all() and b["pairs"].max() < n
    assert b["status"].dtype == np.uint8 and b["status"].shape == (m,)
    assert b["force"].shape == (m, 3)
    samples = s.samples()
    rows = len(samples["step"])
    assert rows == 2000 // 50
    assert all(len(v) == rows for v in samples.values())
    assert samples["step"][-1] == s.step_count == 2000
    assert samples["axial_stress_mpa"].dtype == np.float64
    assert list(samples) == s.csv_text().splitlines()[0].split(",")
    assert s.summary()["steps"] == 2000


def test_run_until_the_peak_then_to_the_end(small_ucs):
    s = demlab.Session(small_ucs, threads=1)
    s.run("peak")
    stress = s.samples()["axial_stress_mpa"]
    peak = s.summary()["peak_stress_mpa"]
    assert stress.max() == pytest.approx(peak)
    assert stress[-1] < 0.95 * peak
    assert not s.finished
    seen = []
    s.run(progress=seen.append)
    assert s.finished and seen and seen[-1]["step"] == s.step_count


def test_checkpoints_go_both_ways_with_the_command_line(tmp_path, small_ucs, cli, cli_run):
    full_csv, _ = cli_run
    # Python saves, the command line resumes.
    s = demlab.Session(small_ucs, threads=1)
    s.advance(3000)
    s.save(tmp_path / "py.ck")
    cli("resume", tmp_path / "py.ck", "--threads", 2, "--csv", tmp_path / "a.csv",
        "--summary", tmp_path / "a.json")
    assert (tmp_path / "a.csv").read_bytes() == full_csv.read_bytes()
    # The command line saves, Python resumes.
    cli("run", SPECIMENS / "cement-ucs.toml", "--spheres", SPHERES, "--seed", 1,
        "--max-steps", 3000, "--checkpoint", tmp_path / "cli.ck",
        "--csv", tmp_path / "part.csv", "--summary", tmp_path / "part.json")
    r = demlab.Session.resume(tmp_path / "cli.ck", threads=1, csv=tmp_path / "b.csv")
    r.run()
    r.finish()
    assert (tmp_path / "b.csv").read_bytes() == full_csv.read_bytes()


def test_outputs_from_python(tmp_path, small_ucs):
    with demlab.Session(small_ucs, threads=1, png=tmp_path / "png") as s:
        s.advance(400)
        s.vtk(tmp_path / "vtk", every=200)
        s.advance(400)
        s.frame(tmp_path / "end.json")
        s.render(tmp_path / "now.png", section=True, field="broken-mode")
        s.plot(tmp_path / "curve.png")
    assert json.loads((tmp_path / "end.json").read_text())["step"] == 800
    assert (tmp_path / "now.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "vtk" / "cement-ucs.pvd").exists()
    assert (tmp_path / "png" / "cement-ucs_curve.png").exists()


def test_bad_arguments_raise(small_ucs):
    with pytest.raises(ValueError, match="threads"):
        demlab.Session(small_ucs, threads=0)
    with pytest.raises(ValueError, match="field"):
        demlab.Session(small_ucs, field="colourful")
    with pytest.raises(ValueError, match="alpha"):
        demlab.Session(small_ucs, alpha="sometimes")
    with pytest.raises(FileNotFoundError):
        demlab.Session.resume("no-such.ck")
    with pytest.raises(TypeError, match="csv, summary"):
        demlab.Session(small_ucs, cvs="typo.csv")
    with pytest.raises(ValueError, match="vtk_every"):
        demlab.Session(small_ucs, vtk="v", vtk_every=0)
    with pytest.raises(ValueError, match="png_sequence"):
        demlab.Session(small_ucs, png="p", png_sequence=[0.0])
    s = demlab.Session(small_ucs, threads=1)
    with pytest.raises(ValueError, match="until"):
        s.run("forever")


INTERRUPTED = """
import signal, sys, demlab
# Python's Ctrl-C handler, even where this runs under a shell's background job (which starts
# its commands with SIGINT ignored, and Python then leaves it ignored).
signal.signal(signal.SIGINT, signal.default_int_handler)
spec = demlab.Specimen.load(sys.argv[1])
spec.spheres = 2000
s = demlab.Session(spec, threads=1, csv=sys.argv[2], summary=sys.argv[3])
chunks = []


def progress(_):
    # Said once the run is well under way (five chunks stepped, samples written), so the
    # signal finds it running whatever the machine's load.
    chunks.append(True)
    if len(chunks) == 5:
        print("stepping", flush=True)


try:
    s.run(progress=progress)
except KeyboardInterrupt:
    print("interrupted at", s.step_count, flush=True)
    raise
"""


def test_ctrl_c_stops_the_run_and_keeps_its_outputs(tmp_path):
    csv, summary = tmp_path / "run.csv", tmp_path / "run.json"
    p = subprocess.Popen(
        [sys.executable, "-c", INTERRUPTED, str(SPECIMENS / "cement-ucs.toml"), csv, summary],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        env=dict(os.environ),
    )
    assert p.stdout.readline().strip() == "stepping"
    time.sleep(0.2)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode != 0, f"the run went on to its end:\n{out}\n{err}"
    assert "KeyboardInterrupt" in err
    assert "interrupted at" in out
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("step,time_s") and len(rows) > 1
    assert all(len(r.split(",")) == len(rows[0].split(",")) for r in rows)
    s = json.loads(summary.read_text())
    assert s["stopped_reason"] == "interrupted (Ctrl-C)"
    assert s["steps"] == int(rows[-1].split(",")[0])


def test_the_acoustic_emission_and_the_fragments_are_arrays(tmp_path, small_ucs, cli):
    s = demlab.Session(small_ucs, threads=1, ae=tmp_path / "ae.csv")
    assert s.run() is True
    s.finish()
    ev = s.ae_events()
    n = len(ev["step"])
    assert n > 0 and n == s.summary()["ae_events"]
    assert ev["position"].shape == (n, 3) and ev["moment_tensor"].shape == (n, 6)
    assert len(ev["source_type"]) == n
    assert set(ev["source_type"]) <= {"tensile", "shear", "implosive", "mixed"}
    assert (np.diff(ev["step"]) >= 0).all(), "in the order the events began"
    assert (ev["cracks"] >= 1).all() and ev["cracks"].sum() == s.summary()["ae_cracks"]
    # The catalogue the keyword wrote is the command line's, row for row.
    rows = (tmp_path / "ae.csv").read_text().splitlines()
    assert len(rows) == n + 1 and rows[0].startswith("event,step,time_s")
    cli(
        "run", SPECIMENS / "cement-ucs.toml", "--spheres", SPHERES, "--seed", 1, "--threads", 1,
        "--csv", tmp_path / "cli.csv", "--no-png", "--ae", tmp_path / "cli-ae.csv",
    )
    assert (tmp_path / "cli-ae.csv").read_text() == (tmp_path / "ae.csv").read_text()
    f = s.fragments()
    assert f["of_sphere"].shape == (len(s),)
    assert f["mass_kg"][0] == f["mass_kg"].max() and f["spheres"].sum() == len(s)
    assert s.summary()["fragments"] == len(f["mass_kg"])


def test_another_bond_law_runs_from_python():
    # A file whose [bond_law] is LAMMPS' bpm/rotational runs through the same Session: nothing
    # in the package names a law.
    spec = demlab.Specimen.load(SPECIMENS / "cement-direct-tension-bpm.toml")
    spec.spheres = 400
    with demlab.Session(spec, threads=1) as s:
        s.run()
        summary = s.summary()
    assert summary["finished"]
    assert summary["broken_bonds_tension"] + summary["broken_bonds_shear"] > 0
