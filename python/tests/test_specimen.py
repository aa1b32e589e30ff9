"""demlab.Specimen: fields read and set, and the command line's errors as exceptions."""

import pytest

import demlab
from conftest import SPECIMENS


def test_load_reads_the_file_and_its_defaults():
    spec = demlab.Specimen.load(SPECIMENS / "cement-ucs.toml")
    assert spec.name == "cement-ucs"
    assert spec.test == "ucs"
    assert spec.spheres == spec["packing.spheres"]
    assert spec["material.young_modulus_gpa"] > 0
    # A key the file leaves out reads as its default.
    assert spec["model.alpha_factor"] == 1
    assert set(spec.to_dict()) >= {"material", "model", "geometry", "packing", "loading"}
    assert "direct-tension" in demlab.TESTS


def test_set_fields_are_written_into_the_text_and_checked():
    spec = demlab.Specimen.load(SPECIMENS / "cement-ucs.toml")
    spec.spheres = 4000
    spec["material.tensile_strength_mpa"] = 4.5
    assert spec.spheres == 4000
    assert spec["material.tensile_strength_mpa"] == 4.5
    again = demlab.Specimen.parse(spec.text, "again")
    assert again.spheres == 4000
    assert again["material.tensile_strength_mpa"] == 4.5
    copy = spec.copy()
    copy.seed = 7
    assert spec.seed != 7


def test_an_array_field_and_a_table_of_rows_can_be_replaced():
    spec = demlab.Specimen.load(SPECIMENS / "cement-ucs.toml")
    # The LCS must agree with the confinement table at the file's pressure: drop the table first.
    spec["material.limit_compressive_stress_by_confinement"] = []
    spec["material.limit_compressive_stress_mpa"] = [85.0, 90.0, 110.0]
    again = demlab.Specimen.parse(spec.text, "again")
    assert again["material.limit_compressive_stress_mpa"] == [85.0, 90.0, 110.0]
    assert again["material.limit_compressive_stress_by_confinement"] == []


def test_confinement_takes_the_tables_lcs():
    spec = demlab.Specimen.load(SPECIMENS / "cement-triaxial-500psi.toml")
    lcs_500 = spec["material.limit_compressive_stress_mpa"]
    spec.confinement_psi = 2000
    assert spec.confinement_psi == pytest.approx(2000)
    other = demlab.Specimen.load(SPECIMENS / "cement-triaxial-2000psi.toml")
    assert spec["material.limit_compressive_stress_mpa"] == other[
        "material.limit_compressive_stress_mpa"
    ]
    assert spec["material.limit_compressive_stress_mpa"] != lcs_500


def test_bad_values_raise_value_error_naming_the_field_and_range():
    spec = demlab.Specimen.load(SPECIMENS / "cement-ucs.toml")
    with pytest.raises(ValueError, match=r"material\.poisson_ratio.*0\.5"):
        spec["material.poisson_ratio"] = 0.7
    with pytest.raises(ValueError, match="packing.spheres"):
        spec.spheres = 3
    with pytest.raises(ValueError, match="no such field"):
        spec["material.no_such_key"] = 1.0
    with pytest.raises(KeyError):
        spec["material.no_such_key"]
    with pytest.raises(TypeError):
        spec["material.tensile_strength_mpa"] = object()
    # The specimen is unchanged by a refused value.
    assert spec["material.poisson_ratio"] < 0.5


def test_a_missing_file_is_file_not_found():
    with pytest.raises(FileNotFoundError, match="nowhere.toml"):
        demlab.Specimen.load("nowhere.toml")


def test_the_errors_are_the_command_lines(tmp_path, cli):
    text = (SPECIMENS / "cement-ucs.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("poisson_ratio = ", "poisson_ratio = 0.7 #", 1))
    with pytest.raises(ValueError) as raised:
        demlab.Specimen.load(bad)
    run = cli("run", bad, "--spheres", 600, check=False)
    assert run.returncode != 0
    assert str(raised.value) in run.stderr
