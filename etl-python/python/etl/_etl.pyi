"""Type stubs of the extension module (etl-python/src/lib.rs)."""

from os import PathLike
from typing import Optional, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_Floats = npt.ArrayLike

class SpecError(ValueError):
    """A spec that does not compile; the message is the rendered diagnostic."""

class TableError(ValueError):
    """Bytes that are not a valid monitor table."""

class FrameError(ValueError):
    """A frame the monitor rejects (wrong length, non-finite values); it is counted."""

class Table:
    """A compiled, validated monitor table (what ``etlc compile`` writes)."""

    @staticmethod
    def load(path: _Path) -> Table: ...
    @staticmethod
    def from_bytes(data: bytes) -> Table: ...
    def save(self, path: _Path) -> None: ...
    def to_bytes(self) -> bytes: ...
    def dump(self) -> str: ...
    @property
    def specs(self) -> list[str]: ...
    @property
    def frame_len(self) -> int: ...
    @property
    def inputs(self) -> list[tuple[str, list[int]]]: ...
    @property
    def delays(self) -> list[int]: ...
    @property
    def state_words(self) -> tuple[int, int]: ...
    @property
    def layout_fingerprint(self) -> int: ...
    def comparison(self, node: int) -> Optional[str]: ...

class Verdict:
    """``rho(spec, t)`` if final, else bounds ``[lo, hi]`` whose sign is certain."""

    spec: str
    t: int
    frame: int
    lo: float
    hi: float
    is_final: bool
    witness_frame: Optional[int]
    @property
    def rho(self) -> Optional[float]: ...

class Monitor:
    """A monitor over a table: frames in, verdicts out."""

    def __init__(self, table: Table, early: bool = False, witnesses: bool = False) -> None: ...
    def step(self, frame: _Floats) -> list[Verdict]: ...
    def finish(self) -> list[Verdict]: ...
    def reset(self) -> None: ...
    def interval(self, spec: str, t: int) -> Optional[tuple[float, float]]: ...
    @property
    def stats(self) -> tuple[int, int]: ...
    def run(self, trace: _Floats) -> dict[str, np.ndarray]: ...

def compile(source_or_path: str, dir: Optional[_Path] = None) -> Table: ...
def evaluate(source_or_path: str, trace: _Floats, dir: Optional[_Path] = None) -> dict[str, np.ndarray]: ...
def explain(
    source_or_path: str, trace: _Floats, t: int = 0, spec: Optional[str] = None, dir: Optional[_Path] = None
) -> Union[dict, list[dict]]: ...
def calibrate(
    target: _Floats,
    positives: _Floats,
    *,
    negatives: Optional[_Floats] = None,
    metric: str = "l2",
    alpha: float = 0.1,
    mode: str = "recall",
    family: int = 1,
    holdout: Optional[float] = None,
    block: int = 1,
    seed: int = 1,
    output: Optional[_Path] = None,
) -> dict: ...
def _transport_layout() -> dict: ...
