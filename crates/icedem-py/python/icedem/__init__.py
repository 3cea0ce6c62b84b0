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
    "Study",
    "StudyFolder",
    "study_run",
    "study_resume",
    "open_study",
    "study_collect",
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
# Studies


def _cells_table(header: List[str], rows: List[List[str]], text: Optional[List[str]] = None) -> Any:
    """Columns of text cells as a table: a column whose filled cells are all numbers is
    float64 (an empty cell NaN), the others text; ``text`` names columns kept as text."""
    columns: Dict[str, np.ndarray] = {}
    for i, name in enumerate(header):
        cells = [r[i] if i < len(r) else "" for r in rows]
        values = None
        if name not in (text or []):
            try:
                values = np.array([float(c) if c != "" else np.nan for c in cells], dtype=np.float64)
            except ValueError:
                values = None
        columns[name] = values if values is not None else np.array(cells, dtype=object if _pandas is not None else str)
    if _pandas is not None:
        return _pandas.DataFrame(columns, columns=header)
    dtype = [(n, columns[n].dtype if columns[n].dtype == np.float64 else f"U{max([1] + [len(c) for c in columns[n]])}")
             for n in header]
    out = np.empty(len(rows), dtype=dtype)
    for n in header:
        out[n] = columns[n]
    return out


def _icedem_bin(icedem_bin: Optional[PathLike]) -> str:
    """The ``icedem`` binary a study's points run with: ``icedem_bin``, else ``$ICEDEM_BIN``,
    else ``icedem`` on ``PATH``."""
    import shutil

    path = os.fspath(icedem_bin) if icedem_bin is not None else (
        os.environ.get("ICEDEM_BIN") or shutil.which("icedem"))
    if not path:
        raise RunError(
            "a study's points run as `icedem run` processes of the icedem binary (the CLI's "
            "executor), and none was found: pass icedem_bin=..., set ICEDEM_BIN, or put icedem "
            "on PATH (cargo install --path crates/icedem-cli)")
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        raise RunError(f"icedem binary {path}: not an executable file")
    return path


class Study:
    """A design-load study file (docs/study.md, docs/study-reference.md), read and every point
    validated as ``icedem study check`` does: ``Study.from_file(path)`` raises
    :class:`ScenarioError` (``file``, ``line``, ``key``, ``point``, …) for a file or a point
    that does not validate.

    ``title``, ``design`` (``"grid"`` or ``"monte_carlo"``), ``keys`` (the varied dotted keys),
    ``base`` (the base scenario's name), ``exceedance_probability`` [-], ``cr`` [Pa];
    ``points``: a table of one row per point, ``id``, each varied key (a number where the value
    is one, a list-valued key its length, else its TOML text) and the point's ``particles`` and
    ``steps``; ``len(study)`` its points."""

    def __init__(self, d: Dict[str, Any]):
        self.file: str = d["file"]
        self.title: str = d["title"]
        self.design: str = d["design"]
        self.keys: List[str] = list(d["keys"])
        self.base: str = d["base"]
        self.exceedance_probability: float = d["exceedance_probability"]
        self.cr: float = d["cr"]
        self._points: List[Dict[str, Any]] = d["points"]

    @classmethod
    def from_file(cls, path: PathLike) -> "Study":
        """Reads the study file ``path`` and validates every point (building each point's
        model for its size, as ``icedem study check``)."""
        return cls(_icedem.study_load(os.fspath(path)))

    def __len__(self) -> int:
        return len(self._points)

    def __repr__(self) -> str:
        return f"<icedem.Study {self.file}: a {self.design} of {len(self)} points over {', '.join(self.keys)}>"

    @property
    def points(self) -> Any:
        """The points: ``id``, each varied key, ``particles``, ``steps`` (a DataFrame, or a
        NumPy structured array without pandas)."""
        header = ["id"] + self.keys + ["particles", "steps"]
        rows = []
        for p in self._points:
            values = [repr(n) if n is not None else v for v, n in zip(p["values"], p["numbers"])]
            rows.append([p["id"]] + values + [str(p.get("particles", "")), str(p.get("steps", ""))])
        return _cells_table(header, rows, text=["id"])

    def run(self, out_dir: PathLike, jobs: Optional[int] = None,
            threads_per_job: Optional[int] = None, icedem_bin: Optional[PathLike] = None,
            progress: bool = True) -> "StudyFolder":
        """Runs the study into the new (or empty) folder ``out_dir``: :func:`study_run`."""
        return study_run(self.file, out_dir, jobs=jobs, threads_per_job=threads_per_job,
                         icedem_bin=icedem_bin, progress=progress)


def _executor_args(jobs: Optional[int], threads_per_job: Optional[int], progress: bool) -> List[str]:
    args = []
    for flag, n in (("--jobs", jobs), ("--threads-per-job", threads_per_job)):
        if n is not None:
            if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 1024:
                raise RunError(f"{flag.lstrip('-').replace('-', '_')} = {n!r}: must be a whole number in 1..=1024")
            args += [flag, str(n)]
    if not progress:
        args.append("--quiet")
    return args


def _execute(program: str, args: List[str], out_dir: str, progress: bool) -> "StudyFolder":
    """Runs ``icedem study run …`` and returns the folder; a failed point is a warning (the
    table says which and why), anything else that stops it a :class:`RunError`."""
    def show(line: str) -> None:
        if progress:
            print(line, file=sys.stderr)

    code, tail = _icedem.study_spawn(program, args, show)
    has_table = os.path.exists(os.path.join(out_dir, "study.csv"))
    if code == 0:
        return StudyFolder(out_dir)
    failed = [line for line in tail if line.startswith("error: ") and "failed (their diagnoses" in line]
    if code == 1 and has_table and failed:
        _warn_all([failed[-1][len("error: "):]])
        return StudyFolder(out_dir)
    message = "\n".join(tail[-12:]) or f"{program} exited with status {code}"
    raise RunError(f"icedem study run exited with status {code}:\n{message}")


def study_run(path: PathLike, out_dir: PathLike, jobs: Optional[int] = None,
              threads_per_job: Optional[int] = None, icedem_bin: Optional[PathLike] = None,
              progress: bool = True) -> "StudyFolder":
    """Runs the study file ``path`` into the new (or empty) folder ``out_dir``, as
    ``icedem study run FILE -o DIR --jobs N --threads-per-job M``: every point an ordinary
    results folder ``out_dir/runs/<id>``, ``jobs`` at a time with ``threads_per_job`` threads
    each (defaults as the CLI: the cores shared out), then the table and the report.

    The study is validated here first (:class:`ScenarioError` naming the point and the key's
    line). Its points run through the CLI's executor, ``icedem run`` processes of the
    ``icedem`` binary: ``icedem_bin``, else ``$ICEDEM_BIN``, else ``icedem`` on ``PATH``
    (:class:`RunError` without one). The GIL is released while it runs; its progress lines go
    to stderr (``progress=False``: none). Ctrl-C stops every running point with a checkpoint
    and raises ``KeyboardInterrupt``; :func:`study_resume` continues. A failed point is a
    warning and a row of the table with its diagnosis; returns the :class:`StudyFolder`."""
    path, out_dir = os.fspath(path), os.fspath(out_dir)
    flags = _executor_args(jobs, threads_per_job, progress)
    program = _icedem_bin(icedem_bin)
    _icedem.study_load(path, False)
    return _execute(program, ["study", "run", path, "-o", out_dir] + flags, out_dir, progress)


def study_resume(out_dir: PathLike, jobs: Optional[int] = None,
                 threads_per_job: Optional[int] = None, icedem_bin: Optional[PathLike] = None,
                 progress: bool = True) -> "StudyFolder":
    """Continues the study in ``out_dir`` (``icedem study run --resume DIR``): finished and
    failed points are not rerun, stopped ones resume from their checkpoints."""
    out_dir = os.fspath(out_dir)
    flags = _executor_args(jobs, threads_per_job, progress)
    program = _icedem_bin(icedem_bin)
    StudyFolder(out_dir)
    return _execute(program, ["study", "run", "--resume", out_dir] + flags, out_dir, progress)


def open_study(out_dir: PathLike) -> "StudyFolder":
    """The :class:`StudyFolder` of a study folder written by ``icedem study run`` (or
    :func:`study_run`), whatever its points' state."""
    return StudyFolder(out_dir)


def study_collect(out_dir: PathLike) -> Any:
    """Writes ``study.csv`` and ``report.md`` with its plots from the study folder
    ``out_dir`` (``icedem study collect``) and returns the table: ``open_study(dir).collect()``."""
    return StudyFolder(out_dir).collect()


class StudyFolder:
    """A study folder (``open_study(dir)``, or what :func:`study_run` returns): ``dir``,
    ``manifest`` (``study.json``), ``title``, ``design``, ``keys``; ``table``, ``study.csv`` as a
    DataFrame (NumPy structured array without pandas; written from the folders first where it
    is missing); ``collect()`` writes it and the report anew; ``status`` each point's state;
    ``results(id)`` a point's :class:`Results`."""

    def __init__(self, out_dir: PathLike):
        self.dir = os.fspath(out_dir)
        p = os.path.join(self.dir, "study.json")
        try:
            with _builtins.open(p, encoding="utf-8") as f:
                self.manifest: Dict[str, Any] = json.load(f)
        except FileNotFoundError:
            raise ResultsError(f"{p}: no such file (not a study folder of icedem study run)") from None
        except ValueError as e:
            raise ResultsError(f"{p}: {e}") from None

    def __repr__(self) -> str:
        return f"<icedem.StudyFolder {self.dir}: {len(self.manifest.get('points', []))} points>"

    @property
    def title(self) -> str:
        return self.manifest.get("title", "")

    @property
    def design(self) -> str:
        """``"grid"`` or ``"monte_carlo"``."""
        return self.manifest.get("design", "")

    @property
    def keys(self) -> List[str]:
        """The varied dotted keys, the table's columns after ``id``."""
        return list(self.manifest.get("keys", []))

    @property
    def ids(self) -> List[str]:
        return [p["id"] for p in self.manifest.get("points", [])]

    def _read_table(self, text: str) -> Any:
        import csv
        import io

        rows = [r for r in csv.reader(io.StringIO(text)) if r]
        if not rows:
            raise ResultsError(f"{self.dir}/study.csv: empty (no header)")
        return _cells_table(rows[0], rows[1:], text=["id", "status", "diagnosis"])

    def collect(self) -> Any:
        """Writes ``study.csv`` and ``report.md`` (with ``plots/``) from the points' folders,
        whatever their state, and returns the table (:attr:`table`)."""
        return self._read_table(_icedem.study_collect(self.dir)["csv"])

    @property
    def table(self) -> Any:
        """``study.csv``: a row per point, ``id``, each varied key, ``status``, ``diagnosis``,
        the loads of its ``summary.json`` [N] and the standards' beside them (docs/study.md
        "The table"); collected first when the folder has none."""
        p = os.path.join(self.dir, "study.csv")
        if not os.path.exists(p):
            return self.collect()
        with _builtins.open(p, encoding="utf-8", newline="") as f:
            return self._read_table(f.read())

    @property
    def status(self) -> Dict[str, str]:
        """Each point's state from its folder: id → ``pending``, ``running``, ``finished``,
        ``stopped`` or ``failed``."""
        return {p["id"]: p["status"] for p in _icedem.study_status(self.dir)}

    def results(self, point: str) -> "Results":
        """The :class:`Results` of the point ``point`` (its id, ``"0003"``)."""
        if point not in self.ids:
            raise ResultsError(f"{self.dir}: no point {point!r} (the points are {', '.join(self.ids)})")
        return Results(os.path.join(self.dir, "runs", point))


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

