"""Shared fixtures: the repository's specimens, the command line built by cargo, a small UCS."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPECIMENS = ROOT / "specimens"
# Small enough to run to the end in seconds, large enough to break.
SPHERES = 600


def cli_path():
    """The `demlab` binary `cargo build --release` made (CARGO_TARGET_DIR respected)."""
    if "DEMLAB_BIN" in os.environ:
        return pathlib.Path(os.environ["DEMLAB_BIN"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "release" / "demlab"


@pytest.fixture(scope="session")
def cli():
    path = cli_path()
    if not path.exists():
        pytest.skip(f"{path} is not built (cargo build --release)")

    def run(*args, check=True):
        return subprocess.run(
            [str(path), *map(str, args)],
            capture_output=True,
            text=True,
            check=check,
            cwd=ROOT,
        )

    return run


@pytest.fixture
def small_ucs():
    import demlab

    spec = demlab.Specimen.load(SPECIMENS / "cement-ucs.toml")
    spec.spheres = SPHERES
    spec.seed = 1
    return spec
