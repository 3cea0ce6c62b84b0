"""IceDEM from Python: sea-ice DEM loads on offshore structures.

The same library as the ``icedem`` command (not a wrapper of the binary)::

    import icedem
    s = icedem.Scenario.template("level-cone")
    s["ice.level.thickness"] = 0.3          # validated as it is set [m]
    r = icedem.run(s, "results/cone", duration=0.05)
    r.ice_force.plot(x="time_s", y="fx_N")  # a pandas DataFrame

Units are SI (m, s, kg, N, Pa) except angles (``*_deg``), temperature (``*_c``, °C) and
salinity (``*_ppt``, ‰); table columns carry their unit as a suffix (``fx_N``). See
docs/python.md.
"""

from __future__ import annotations

import builtins as _builtins
import json
import os
import sys
from typing import Any, Dict, Iterator, List, Optional, Tuple, Union

import numpy as np

from . import _icedem
from ._icedem import (
    FrameStore,
    IcedemError,
    ResultsError,
    RunError,
    Scenario,
    ScenarioError,
    StandardError,
)
from . import standards

try:  # pandas is optional: tables are NumPy structured arrays without it.
    import pandas as _pandas  # type: ignore[import-untyped]
except ImportError:  # pragma: no cover - exercised by monkeypatching in the tests
    _pandas = None

__version__ = _icedem.__version__

__all__ = [
    "Scenario",
    "Results",
    "Frame",
    "run",
    "resume",
    "open",
    "templates",
    "standards",
    "IcedemError",
    "ScenarioError",
    "RunError",
    "ResultsError",
    "StandardError",
]

PathLike = Union[str, "os.PathLike[str]"]


def templates() -> Dict[str, str]:
    """The scenario templates (``icedem new --list``): name → one-line description."""
    return dict(_icedem.templates())


# ---------------------------------------------------------------------------------------------
# Progress


class _Progress:
    """The progress display of a run: a tqdm bar (``tqdm.auto``: a widget in Jupyter, text in
    a terminal) when tqdm is installed, else a line on stderr every 10 s of wall time."""

    def __init__(self, enabled: bool, label: str):
        self.enabled = enabled
        self.label = label
        self.bar = None
        self.last_line = 0.0
        self.start_step: Optional[int] = None

    def __call__(self, step: int, steps: int, t: float, elapsed: float, rate: float) -> None:
        if not self.enabled:
            return
        if self.start_step is None:
            self.start_step = step
        if self.bar is None:
            try:
                from tqdm.auto import tqdm  # type: ignore[import-untyped]
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self.bar = tqdm(total=steps, initial=step, desc=self.label, unit="step",
                                leave=False, dynamic_ncols=True)
        if self.bar is not None:
            self.bar.n = step
            self.bar.set_postfix_str(f"t = {t:.3f} s, {rate:.2e} particle-steps/s", refresh=False)
            self.bar.refresh()
        elif elapsed - self.last_line >= 10.0 or step == steps:
            self.last_line = elapsed
            print(f"{self.label}: t = {t:.3f} s, step {step} of {steps}, {rate:.2e} particle-steps/s",
                  file=sys.stderr)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _warn_all(warnings_: List[str]) -> None:
    import warnings

    for w in warnings_:
        warnings.warn(w, stacklevel=3)


def run(
    scenario: Union[Scenario, PathLike],
    out_dir: PathLike,
    threads: Optional[int] = None,
    backend: str = "cpu",
    duration: Optional[float] = None,
    overwrite: bool = False,
    progress: bool = True,
    plots: bool = True,
) -> "Results":
    """Runs ``scenario`` (a :class:`Scenario` or a scenario file's path) into the results
    folder ``out_dir`` and returns its :class:`Results`, as ``icedem run FILE -o DIR``.

    ``threads``: worker threads (default all cores; results do not depend on it).
    ``duration`` [s] overrides ``run.duration`` (a short trial). ``overwrite`` removes another
    run's files from the folder first. ``progress`` shows a bar (tqdm when installed).
    ``plots`` draws the PNG plots of ``icedem run``.

    The GIL is released while stepping. Ctrl-C stops the run after its step with a
    checkpoint and raises ``KeyboardInterrupt``; :func:`resume` continues it. Errors raise
    :class:`RunError` (and :class:`ScenarioError` for a scenario file that does not validate).
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.from_file(os.fspath(scenario))
    bar = _Progress(progress, os.path.basename(os.fspath(out_dir)) or "icedem")
    try:
        _, warnings_ = _icedem.run(scenario, os.fspath(out_dir), threads=threads, backend=backend,
                                   duration=duration, overwrite=overwrite, progress=bar,
                                   plots=plots)
    finally:
        bar.close()
    _warn_all(warnings_)
    return Results(out_dir)


def resume(
    out_dir: PathLike,
    threads: Optional[int] = None,
    backend: str = "cpu",
    progress: bool = True,
    plots: bool = True,
) -> "Results":
    """Continues the stopped or killed run in ``out_dir`` from its checkpoint, as
    ``icedem run --resume DIR``; returns its :class:`Results`."""
    bar = _Progress(progress, os.path.basename(os.fspath(out_dir)) or "icedem")
    try:
        _, warnings_ = _icedem.resume(os.fspath(out_dir), threads=threads, backend=backend,
                                      progress=bar, plots=plots)
    finally:
        bar.close()
    _warn_all(warnings_)
    return Results(out_dir)


def open(out_dir: PathLike) -> "Results":  # noqa: A001 - the package's verb
    """The :class:`Results` of the results folder ``out_dir`` (finished, stopped or running)."""
    return Results(out_dir)


# ---------------------------------------------------------------------------------------------
# Results


def _table(columns: List[str], values: np.ndarray) -> Any:
    if _pandas is not None:
        return _pandas.DataFrame(values, columns=columns)
    dtype = np.dtype([(c, np.float64) for c in columns])
    out = np.empty(values.shape[0], dtype=dtype)
    for i, c in enumerate(columns):
        out[c] = values[:, i]
    return out


# The tables with a text column (bond_breaks.csv: ``mode``), which the library's reader of
# numeric time series does not take: read here, each column a number where all its cells are.
_TEXT_TABLES = {"bond_breaks.csv"}


def _text_table(path: str) -> Any:
    import csv

    with _builtins.open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ResultsError(f"{path}: empty (no header)")
    header, body = rows[0], [r for r in rows[1:] if r]
    columns: Dict[str, np.ndarray] = {}
    for i, name in enumerate(header):
        cells = [r[i] if i < len(r) else "" for r in body]
        try:
            columns[name] = np.array([float(c) for c in cells], dtype=np.float64)
        except ValueError:
            columns[name] = np.array(cells, dtype=str)
    for name in ("particle_a", "particle_b"):  # particle ids, whole numbers
        if name in columns and columns[name].dtype == np.float64:
            columns[name] = columns[name].astype(np.int64)
    if _pandas is not None:
        return _pandas.DataFrame(columns, columns=header)
    out = np.empty(len(body), dtype=[(n, columns[n].dtype) for n in header])
    for n in header:
        out[n] = columns[n]
    return out


class Frame:
    """One frame of the frame store. Per-particle arrays (particles in storage order; a
    particle's id is its index): ``positions`` [m] (n × 3 float64, absolute), ``offsets`` [m]
    (n × 3 float32 as stored, relative to ``origin``), ``velocities`` [m/s] and
    ``angular_velocities`` [rad/s] (n × 3 float32), ``diameters`` [m] (float32, 0 where
    crushing removed the particle), ``bodies`` (uint32 ice body ids) and ``broken_bonds``
    (uint32). Also ``time`` [s], ``step``, ``origin`` and ``structure_displacement`` [m]."""

    __slots__ = ("index", "time", "step", "origin", "structure_displacement", "positions",
                 "offsets", "velocities", "angular_velocities", "diameters", "bodies",
                 "broken_bonds")

    index: int
    time: float
    step: int
    origin: np.ndarray
    structure_displacement: np.ndarray
    positions: np.ndarray
    offsets: np.ndarray
    velocities: np.ndarray
    angular_velocities: np.ndarray
    diameters: np.ndarray
    bodies: np.ndarray
    broken_bonds: np.ndarray

    def __init__(self, index: int, d: Dict[str, Any]):
        self.index = index
        for k in self.__slots__[1:]:
            setattr(self, k, d[k])
        self.origin = np.asarray(d["origin"])
        self.structure_displacement = np.asarray(d["structure_displacement"])

    def __len__(self) -> int:
        return len(self.diameters)

    def __repr__(self) -> str:
        return f"<icedem.Frame {self.index} t = {self.time:.6g} s, {len(self)} particles>"


class Frames:
    """The frames of a results folder: ``len``, indexing, iteration (one frame in memory at a
    time), ``times`` [s] and ``at(time)``."""

    def __init__(self, out_dir: PathLike):
        self._store = FrameStore(os.fspath(out_dir))

    def __len__(self) -> int:
        return len(self._store)

    def __getitem__(self, k: int) -> Frame:
        n = len(self)
        if k < 0:
            k += n
        if not 0 <= k < n:
            raise IndexError(f"frame {k}: the store holds {n} frames")
        return Frame(k, self._store.read(k))

    def __iter__(self) -> Iterator[Frame]:
        for k in range(len(self)):
            yield self[k]

    @property
    def times(self) -> np.ndarray:
        """The time of every frame [s]."""
        return self._store.times()

    @property
    def particle_count(self) -> int:
        return self._store.particle_count

    @property
    def warnings(self) -> List[str]:
        return self._store.warnings

    def at(self, time: float) -> Frame:
        """The last frame at or before ``time`` [s]."""
        k = self._store.frame_at(time)
        if k is None:
            raise IndexError("the store holds no frames")
        return self[k]


class Results:
    """A results folder (``icedem.open(dir)``, or what :func:`run` returns). Tables are pandas
    DataFrames (NumPy structured arrays when pandas is not installed), read when asked for,
    columns named with their unit (``time_s``, ``fx_N``); a table the run does not write
    (``panels`` without panels, ``structure`` for a fixed structure) is ``None``. An
    unfinished run's tables are read from their ``.partial`` files."""

    def __init__(self, out_dir: PathLike):
        self.dir = os.fspath(out_dir)
        if not os.path.isdir(self.dir):
            raise ResultsError(f"{self.dir}: no such results folder")

    def __repr__(self) -> str:
        return f"<icedem.Results {self.dir}>"

    def _path(self, name: str) -> Optional[str]:
        p = os.path.join(self.dir, name)
        if os.path.exists(p):
            return p
        if os.path.exists(p + ".partial"):
            return p + ".partial"
        return None

    def table(self, name: str) -> Any:
        """The CSV file ``name`` of the folder as a table (``None`` when it is not there)."""
        p = self._path(name)
        if p is None:
            return None
        if name in _TEXT_TABLES:
            return _text_table(p)
        columns, values = _icedem.read_csv(p)
        return _table(columns, values)

    @property
    def summary(self) -> Dict[str, Any]:
        """``summary.json``: status, counts, Δt, peak and mean loads [N], bonds broken, …"""
        p = os.path.join(self.dir, "summary.json")
        try:
            with _builtins.open(p, encoding="utf-8") as f:
                return json.load(f)
        except FileNotFoundError:
            raise ResultsError(f"{p}: no summary (the run is in progress or was killed)") from None
        except ValueError as e:
            raise ResultsError(f"{p}: {e}") from None

    @property
    def status(self) -> str:
        """``finished``, ``stopped`` (resumable) or ``failed``."""
        return self.summary["status"]

    @property
    def ice_force(self) -> Any:
        """``ice_force.csv``: the global ice load per output row [N, N·m] against ``time_s``."""
        return self.table("ice_force.csv")

    @property
    def parts(self) -> Any:
        """``ice_force_parts.csv``: the load on each part of the structure [N]."""
        return self.table("ice_force_parts.csv")

    @property
    def bonds(self) -> Any:
        """``bonds.csv``: intact and broken bonds per output row."""
        return self.table("bonds.csv")

    @property
    def bond_breaks(self) -> Any:
        """``bond_breaks.csv``: every bond break (time, place, mode)."""
        return self.table("bond_breaks.csv")

    @property
    def panels(self) -> Any:
        """``panels.csv``: local-force panel pressures; ``None`` without panels."""
        return self.table("panels.csv")

    @property
    def structure(self) -> Any:
        """``structure.csv``: a moving structure's motion; ``None`` for a fixed one."""
        return self.table("structure.csv")

    @property
    def crushing(self) -> Any:
        """``crushing.csv``: crushed volume and removed particles; ``None`` without crushing."""
        return self.table("crushing.csv")

    @property
    def frames(self) -> Frames:
        """The frames of the binary frame store (``frames.bin``)."""
        return Frames(self.dir)

    def scenario(self) -> Scenario:
        """The resolved scenario the run was made of (``scenario.resolved.toml``)."""
        return Scenario.from_file(os.path.join(self.dir, "scenario.resolved.toml"))

    def render(
        self,
        path: PathLike,
        time: Optional[float] = None,
        color_by: Optional[str] = None,
        map: Optional[str] = None,  # noqa: A002 - the CLI's option name
        range: Optional[Tuple[float, float]] = None,  # noqa: A002 - the CLI's option name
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
    ) -> float:
        """Draws a frame of the folder into the picture ``path`` (PNG, JPEG or BMP by its
        extension) with the headless GPU renderer, exactly as ``icedem render DIR -o PATH``
        with the same options does, and returns the frame's time [s].

        ``time`` [s]: the last frame at or before it (``None``: the last frame). The other
        keywords are the CLI's options (``icedem render --help``); ``None`` keeps the CLI's
        default: ``color_by`` (``speed``; ``diameter``, ``crushed-fraction``, ``constant``,
        ``body``, ``height``, ``broken-bonds``, ``spin``, ``x``, ``y``, ``vx``, ``vy``, ``vz``,
        ``wx``, ``wy``, ``wz``), ``map`` (``turbo``; ``viridis``, ``rainbow``, ``greys``),
        ``range`` (``(min, max)`` in the unit of ``color_by``; default the picture's own),
        ``camera`` (``iso``; ``x``, ``y``, ``top``), ``ortho``, ``zoom`` (1), ``size``
        (``(width, height)`` [pixels], 1280×720), ``background`` (``#rrggbb``),
        ``structure_color`` and ``water_color`` (``#rrggbbaa`` or ``#rrggbb``), ``water=False``
        (``--no-water``), ``breaks``, ``flat``, ``color_bar=False`` (``--no-color-bar``).

        The GIL is released while it draws. Raises :class:`IcedemError` with the CLI's
        message when no GPU adapter can draw (lavapipe, ``mesa-vulkan-drivers``, is one) or
        an option is wrong, :class:`ResultsError` when the folder cannot be read; the
        folder's warnings are issued as Python warnings."""
        t, warnings_ = _icedem.render(
            self.dir,
            os.fspath(path),
            time=time,
            color_by=color_by,
            map=map,
            range=range,
            camera=camera,
            ortho=ortho,
            zoom=zoom,
            size=size,
            background=background,
            structure_color=structure_color,
            water_color=water_color,
            water=water,
            breaks=breaks,
            flat=flat,
            color_bar=color_bar,
        )
        _warn_all(warnings_)
        return t

