"""demlab.validate and demlab.calibrate: the command line's tables as records."""

import json

import pytest

import demlab
from conftest import SPECIMENS


def test_validate_gives_the_command_lines_rows(tmp_path, cli):
    text = (SPECIMENS / "cement-bts.toml").read_text()
    spec = demlab.Specimen.parse(text, str(tmp_path / "cement-bts.toml"))
    spec.spheres = 500
    spec.save(tmp_path / "cement-bts.toml")
    rows = demlab.validate(tmp_path, only="cement-bts", threads=1)
    assert rows and rows[0]["specimen"] == "cement-bts"
    assert rows[0]["spheres"] == 500 and rows[0]["demlab"] > 0
    cli("validate", "--specimens", tmp_path, "--only", "cement-bts", "--threads", 1,
        "--json", tmp_path / "rows.json")
    theirs = json.loads((tmp_path / "rows.json").read_text())
    theirs = theirs if isinstance(theirs, list) else theirs["rows"]
    strip = lambda r: {k: v for k, v in r.items() if k != "wall_s"}  # noqa: E731
    assert [strip(r) for r in rows] == [strip(r) for r in theirs]


def test_calibrate_refuses_a_bad_setup():
    spec = demlab.Specimen.load(SPECIMENS / "cement-ucs.toml")
    with pytest.raises(ValueError, match="ucs= file"):
        demlab.calibrate()
    with pytest.raises(ValueError, match="targets"):
        demlab.calibrate(ucs=spec, targets={"colour": 1.0})
    with pytest.raises(ValueError, match="bts"):
        demlab.calibrate(ucs=spec, targets={"bts_mpa": 3.0})


def test_calibrate_writes_the_materials_files_as_the_command_line_does(tmp_path):
    # Too few spheres to resolve anything: the files are drafts, and say so.
    ucs = demlab.Specimen.load(SPECIMENS / "concrete-ucs.toml")
    bts = demlab.Specimen.load(SPECIMENS / "concrete-bts.toml")
    out = demlab.calibrate(ucs=ucs, bts=bts, spheres=300, seeds=1, threads=1, out=tmp_path)
    assert out["converged"] is False
    written = sorted(p.name for p in tmp_path.glob("*.toml"))
    assert "concrete-ucs.toml" in written and "concrete-bts.toml" in written
    assert "NOT converged" in (tmp_path / "concrete-ucs.toml").read_text()
    assert json.loads((tmp_path / "calibration.json").read_text())["converged"] is False
