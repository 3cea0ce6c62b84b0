"""Type stubs of the extension module ``icedem._icedem`` (the Rust half of the package).

Most programs use it through ``icedem`` (``Scenario``, the exceptions, ``standards``);
``run``, ``resume`` and ``read_csv`` here are what ``icedem.run``/``icedem.resume``/
``Results`` call, the ``study_*`` functions what ``icedem.Study``/``icedem.study_run``/
``icedem.StudyFolder`` call.
"""

import os
from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_Progress = Callable[[int, int, float, float, float], Any]

__version__: str

class IcedemError(Exception):
    """Any error of IceDEM; the others derive from it."""

class ScenarioError(IcedemError):
    """A scenario that cannot be read or does not validate. The first problem's ``file``,
    ``line``, ``column`` (1-based), ``key`` (dotted path), ``value`` (as written), ``rule``
    (what the value must be) and ``unit``; ``diagnostics`` lists every problem as a dict of
    those fields and its ``message``."""

    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    key: Optional[str]
    value: Optional[str]
    rule: Optional[str]
    unit: Optional[str]
    point: Optional[str]
    """A study's point the first problem is of (``0001 (ice.level.thickness = -0.1)``),
    ``None`` for a scenario or a problem of the whole study."""
    diagnostics: List[Dict[str, Any]]

class RunError(IcedemError):
    """A run that could not start, go on or be resumed; the message is the diagnosis."""

class ResultsError(IcedemError):
    """A result file that cannot be read (named in the message, with the line or offset)."""

class StandardError(IcedemError):
    """An input a design-standard method cannot use; ``argument`` names it."""

    argument: Optional[str]

class Scenario:
    """A scenario: its TOML text (comments and order as written) and the validated model of
    it. Keys are dotted paths (``s["ice.level.thickness"]``); setting one validates the
    whole scenario and raises :class:`ScenarioError` (leaving it unchanged) when it does not
    validate."""

    @staticmethod
    def from_file(path: _Path) -> "Scenario":
        """Reads and validates the scenario file at ``path``."""
    @staticmethod
    def from_text(text: str, name: str = "<text>", base: Optional[_Path] = None) -> "Scenario":
        """Validates scenario text; ``name`` is the file its errors name, ``base`` the folder
        a relative mesh path is taken from (default: the current folder)."""
    @staticmethod
    def template(name: str) -> "Scenario":
        """The commented template ``name`` (see :func:`icedem.templates`)."""
    @property
    def text(self) -> str:
        """The TOML text, comments and order as written."""
    @property
    def name(self) -> str:
        """The file name errors give (the path, or ``<template NAME>``)."""
    @property
    def title(self) -> str: ...
    def resolved(self) -> str:
        """Every default filled in, as ``scenario.resolved.toml`` of a run."""
    def __getitem__(self, key: str) -> Any:
        """The value of the dotted key as written, or its default; ``KeyError`` if none."""
    def __setitem__(self, key: str, value: Any) -> None:
        """Sets the dotted key (its comment kept) and validates: ``ScenarioError`` with the
        file, line, key and rule when the scenario does not validate."""
    def __delitem__(self, key: str) -> None:
        """Removes the key from the text (it takes its default)."""
    def __contains__(self, key: str) -> bool:
        """Whether the text sets the key."""
    def describe(self, key: str) -> Dict[str, Any]:
        """``{"description", "unit", "kind", "required"}`` (and ``"choices"``) of a key."""
    def save(self, path: _Path) -> None:
        """Writes the text (and a template's mesh files beside it); errors then name it."""
    def check(
        self, threads: int = 0, duration: Optional[float] = None, timing: bool = True
    ) -> Dict[str, Any]:
        """The figures of ``icedem check``, from the same library function
        (``icedem::run::derived``), as a dict: ``file``, ``title``; ``ice``, ``bonds``,
        ``water``, ``structure`` and ``model``, each the numbers its lines state, named by
        key and unit suffix (``flexural_strength_Pa``, ``level_layers``, ``time_step_s``,
        ``automatic_time_step_s``, ``steps``, ``particle_steps``, ``first_contact_time_s``
        (``None`` if never), ``particles_at_most``, ``triangles``; with ``timing``
        ``memory_bytes``, ``checkpoint_bytes``, ``wall_time_s``, ``particle_steps_per_s``,
        ``threads``), plus ``model["time_step_fixed"]`` and ``model["duration_s"]``; and
        ``lines``, the sentences as ``icedem check`` prints them."""
    def copy(self) -> "Scenario": ...
    def __copy__(self) -> "Scenario": ...

class FrameStore:
    """The frame store of a results folder, one frame read at a time."""

    def __init__(self, dir: _Path) -> None: ...
    def __len__(self) -> int: ...
    @property
    def particle_count(self) -> int: ...
    @property
    def warnings(self) -> List[str]: ...
    def times(self) -> npt.NDArray[np.float64]: ...
    def frame_at(self, time: float) -> Optional[int]: ...
    def read(self, k: int) -> Dict[str, Any]: ...

def templates() -> List[Tuple[str, str]]: ...
def run(
    scenario: Scenario,
    out_dir: _Path,
    threads: Optional[int] = None,
    backend: str = "cpu",
    duration: Optional[float] = None,
    overwrite: bool = False,
    progress: Optional[_Progress] = None,
    plots: bool = True,
) -> Tuple[Dict[str, Any], List[str]]: ...
def resume(
    out_dir: _Path,
    threads: Optional[int] = None,
    backend: str = "cpu",
    progress: Optional[_Progress] = None,
    plots: bool = True,
) -> Tuple[Dict[str, Any], List[str]]: ...
def read_csv(path: _Path) -> Tuple[List[str], npt.NDArray[np.float64]]: ...
def render(
    dir: _Path,
    path: _Path,
    time: Optional[float] = None,
    color_by: Optional[str] = None,
    map: Optional[str] = None,
    range: Optional[Tuple[float, float]] = None,
    camera: Optional[str] = None,
    ortho: bool = False,
    zoom: Optional[float] = None,
    size: Optional[Tuple[int, int]] = None,
    background: Optional[str] = None,
    structure_color: Optional[str] = None,
    water_color: Optional[str] = None,
    water: bool = True,
    breaks: bool = False,
    flat: bool = False,
    color_bar: bool = True,
) -> Tuple[float, List[str]]:
    """Draws frame ``time`` [s] of the results at ``dir`` into the picture ``path`` as
    ``icedem render`` does (see ``icedem.Results.render``); returns the frame's time [s] and
    the folder's warnings. ``None`` keeps the CLI's default."""

_Breakdown = Dict[str, Any]

def iso_crushing(*, h: float, w: float, cr: float) -> _Breakdown:
    """ISO 19906 A.8.2.4.3 global crushing on a vertical structure [N]."""
def korzhavin(*, h: float, d: float, sigma_c: float, m: float, k: float) -> _Breakdown:
    """Korzhavin's formula for vertical structures (IEC 61400-3) [N]."""
def croasdale(
    *,
    h: float,
    d: float,
    sigma_f: float,
    e: float,
    nu: float,
    rho_w: float,
    rho_i: float,
    alpha_deg: float,
    mu: float,
    mu_i: float,
    h_r: float,
    porosity: float,
    theta_deg: float,
    phi_deg: float,
    cohesion: float,
    g: float = 9.80665,
) -> _Breakdown:
    """Croasdale's 2D method for sloping structures (ISO 19906 A.8.2.4.4) [N]."""
def ralston(
    *,
    h: float,
    d: float,
    d_top: float,
    sigma_f: float,
    rho_i: float,
    alpha_deg: float,
    mu: float,
    h_ride: float,
    g: float = 9.80665,
) -> _Breakdown:
    """Ralston's (1977) plastic-limit load on a cone (IEC 61400-3) [N]."""

def study_load(path: _Path, sizes: bool = True) -> Dict[str, Any]:
    """The study file read and every point validated (``icedem study check``): ``file``,
    ``title``, ``design``, ``keys``, ``base``, ``exceedance_probability``, ``cr`` and
    ``points``, each ``{id, values (TOML text), numbers (float or None), particles, steps}``
    (the sizes with ``sizes``). Raises ``ScenarioError`` naming the file, line, key and point."""
def study_collect(dir: _Path) -> Dict[str, Any]:
    """Writes ``study.csv`` and ``report.md`` of a study folder (``icedem study collect``):
    ``{table, csv, rows, finished, failed, written}``; ``ResultsError`` names a file that
    cannot be read or written."""
def study_status(dir: _Path) -> List[Dict[str, Any]]:
    """Each point of a study folder: ``{id, values, status, diagnosis}``."""
def study_spawn(
    program: _Path, args: List[str], progress: Optional[Callable[[str], Any]] = None
) -> Tuple[int, List[str]]:
    """Runs ``program args…`` (``icedem study run``) with the GIL released, each output line
    to ``progress``; Ctrl-C sends it one SIGINT, waits for it and raises
    ``KeyboardInterrupt``. Returns (exit status, the last lines printed)."""
