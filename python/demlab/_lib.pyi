"""Type stubs of demlab's Rust module (editors complete these names)."""

from os import PathLike
from typing import Any, Callable, Literal, Optional, TypedDict, Union

from typing_extensions import Unpack

import numpy as np
import numpy.typing as npt

from . import law as law

_Path = Union[str, PathLike[str]]
_Progress = Callable[[dict[str, Any]], Any]
_Field = Literal[
    "damage", "displacement-x", "displacement-y", "displacement-z", "displacement",
    "broken-mode", "axial-stress", "fragment",
]

__version__: str
TESTS: list[str]

class InstabilityError(RuntimeError): ...

class Specimen:
    @staticmethod
    def load(path: _Path) -> Specimen: ...
    @staticmethod
    def parse(text: str, origin: str = "<string>") -> Specimen: ...
    @staticmethod
    def default() -> Specimen: ...
    def __getitem__(self, field: str) -> Any: ...
    def __setitem__(self, field: str, value: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def copy(self) -> Specimen: ...
    def save(self, path: _Path) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def test(self) -> str: ...
    @property
    def origin(self) -> str: ...
    @property
    def text(self) -> str: ...
    spheres: int
    seed: int
    confinement_mpa: float
    confinement_psi: float
    alpha: Union[float, str]
    axial_strain_rate_per_s: float
    max_axial_strain: float

class Outputs(TypedDict, total=False):
    """The output keywords of `Session(...)` and `Session.resume(...)`, as `demlab run`'s flags."""

    csv: _Path
    summary: _Path
    record: _Path
    record_every: int
    vtk: _Path
    vtk_every: int
    png: _Path
    png_every: int
    png_sequence: list[float]
    field: _Field
    frame: _Path
    census: _Path
    ae: _Path
    fragments: _Path
    checkpoint: _Path
    checkpoint_every: int

class Session:
    def __init__(
        self,
        specimen: Specimen,
        *,
        threads: Optional[int] = None,
        sample_every: int = 50,
        alpha: Union[float, str, None] = None,
        max_steps: Optional[int] = None,
        max_strain: Optional[float] = None,
        orientation_bins: Optional[int] = None,
        **outputs: Unpack[Outputs],
    ) -> None: ...
    @staticmethod
    def resume(
        path: _Path,
        *,
        threads: Optional[int] = None,
        max_steps: Optional[int] = None,
        max_strain: Optional[float] = None,
        **outputs: Unpack[Outputs],
    ) -> Session: ...
    def advance(self, steps: int, *, progress: Optional[_Progress] = None) -> bool: ...
    def run(
        self,
        until: Literal["end", "peak"] = "end",
        *,
        steps: Optional[int] = None,
        strain: Optional[float] = None,
        peak_drop: float = 0.05,
        progress: Optional[_Progress] = None,
    ) -> bool: ...
    def stop(self, reason: str) -> None: ...
    def samples(self) -> dict[str, npt.NDArray[Any]]: ...
    def csv_text(self) -> str: ...
    def summary(self) -> dict[str, Any]: ...
    def positions(self) -> npt.NDArray[np.float64]: ...
    def displacements(self) -> npt.NDArray[np.float64]: ...
    def velocities(self) -> npt.NDArray[np.float64]: ...
    def radii(self) -> npt.NDArray[np.float64]: ...
    def damage(self) -> npt.NDArray[np.float64]: ...
    def bonds(self) -> dict[str, npt.NDArray[Any]]: ...
    def ae_events(self) -> dict[str, Any]: ...
    def fragments(self) -> dict[str, npt.NDArray[Any]]: ...
    def packing(self) -> dict[str, Any]: ...
    def save(self, path: _Path) -> int: ...
    def record(self, path: _Path, *, every: int = 1000, field: _Field = "damage") -> None: ...
    def vtk(self, dir: _Path, *, every: int = 1000) -> None: ...
    def frame(self, path: _Path) -> None: ...
    def render(self, path: _Path, *, section: bool = False, field: _Field = "damage") -> None: ...
    def plot(self, path: _Path, *, width: int = 900, height: int = 600) -> None: ...
    def finish(self) -> list[str]: ...
    def __enter__(self) -> Session: ...
    def __exit__(self, *args: Any) -> bool: ...
    def __len__(self) -> int: ...
    @property
    def specimen(self) -> Specimen: ...
    @property
    def step_count(self) -> int: ...
    @property
    def finished(self) -> bool: ...
    @property
    def stopped_reason(self) -> Optional[str]: ...
    @property
    def dt(self) -> float: ...
    @property
    def threads(self) -> Optional[int]: ...

def validate(
    specimens: _Path = "specimens",
    *,
    quick: bool = False,
    scale: Optional[float] = None,
    only: Optional[str] = None,
    seeds: int = 1,
    alpha: Optional[str] = None,
    threads: Optional[int] = None,
) -> list[dict[str, Any]]: ...
def calibrate(
    *,
    ucs: Optional[Specimen] = None,
    bts: Optional[Specimen] = None,
    usc: Optional[Specimen] = None,
    targets: Optional[dict[str, float]] = None,
    fit: Optional[list[str]] = None,
    spheres: Optional[int] = 2000,
    seeds: int = 1,
    tolerance: float = 0.02,
    max_iterations: int = 8,
    cache: Optional[_Path] = None,
    threads: Optional[int] = None,
    progress: Optional[_Progress] = None,
    out: Optional[_Path] = None,
) -> dict[str, Any]: ...
