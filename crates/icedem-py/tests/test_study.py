"""Studies: a study file read and every point validated (the points table), a bad key raised
as ScenarioError naming it and its line, a tiny grid run through the CLI's executor into a
study folder whose table has a row per point with its inputs and status."""

import os
import sys
import warnings

import pytest

import icedem
from conftest import short_scenario


def write_study(folder, grid, extra=""):
    """``folder``/short.toml (the short scenario, at 0.01 s) and ``folder``/study.toml over it
    with the ``[grid]`` lines ``grid``; returns the study file's path."""
    short_scenario(run__duration=0.01, run__frame_interval=0.01).save(str(folder / "short.toml"))
    path = folder / "study.toml"
    path.write_text(f'title = "py"\nbase = "short.toml"\n{extra}[grid]\n{grid}', encoding="utf-8")
    return path


GRID = '"run.time_step_divisor" = [50.0, 60.0]\n'


def test_a_study_file_gives_its_points(tmp_path):
    s = icedem.Study.from_file(write_study(tmp_path, GRID))
    assert len(s) == 2 and s.design == "grid" and s.keys == ["run.time_step_divisor"]
    assert s.title == "py" and s.base == "short.toml" and s.cr == 1.8e6
    p = s.points
    assert list(p.columns) == ["id", "run.time_step_divisor", "particles", "steps"]
    assert list(p["id"]) == ["0000", "0001"]
    assert list(p["run.time_step_divisor"]) == [50.0, 60.0]
    assert (p["particles"] > 0).all() and (p["steps"] > 0).all()
    assert "a grid of 2 points" in repr(s)


def test_a_bad_key_raises_scenario_error_naming_it(tmp_path):
    path = write_study(tmp_path, '"ice.level.thicknes" = [0.25, 0.3]\n')
    with pytest.raises(icedem.ScenarioError) as info:
        icedem.Study.from_file(path)
    e = info.value
    assert "ice.level.thicknes" in e.key and e.file.endswith("study.toml")
    assert e.line == 4 and "ice.level.thicknes" in str(e)
    path.write_text('oops = 1\nbase = "short.toml"\n[grid]\n' + GRID, encoding="utf-8")
    with pytest.raises(icedem.ScenarioError) as info:
        icedem.Study.from_file(path)
    assert (info.value.key, info.value.line) == ("oops", 1)
    assert "is not a study key" in info.value.rule and info.value.point is None
    # A point's problem names the point.
    path = write_study(tmp_path, '"ice.level.thickness" = [0.25, -0.1]\n')
    with pytest.raises(icedem.ScenarioError) as info:
        icedem.Study.from_file(path)
    assert info.value.point.startswith("0001") and info.value.line == 4
    assert info.value.key == "ice.level.thickness" and info.value.unit == "m"


def test_study_run_needs_the_binary(tmp_path, monkeypatch):
    monkeypatch.delenv("ICEDEM_BIN", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(icedem.RunError, match="icedem_bin"):
        icedem.study_run(write_study(tmp_path, GRID), tmp_path / "out", progress=False)
    with pytest.raises(icedem.RunError, match="jobs"):
        icedem.study_run(write_study(tmp_path, GRID), tmp_path / "out", jobs=0,
                         icedem_bin=sys.executable, progress=False)


def test_a_tiny_grid_runs_into_a_table(tmp_path, icedem_bin):
    out = tmp_path / "out"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        folder = icedem.study_run(write_study(tmp_path, GRID), out, jobs=2, threads_per_job=1,
                                  icedem_bin=icedem_bin, progress=False)
    assert isinstance(folder, icedem.StudyFolder) and folder.keys == ["run.time_step_divisor"]
    t = folder.table
    assert len(t) == 2
    assert list(t["id"]) == ["0000", "0001"]
    assert list(t["run.time_step_divisor"]) == [50.0, 60.0]
    assert list(t["status"]) == ["finished", "finished"]
    assert "peak_fx_N" in t.columns and "iso_N" in t.columns
    assert folder.status == {"0000": "finished", "0001": "finished"}
    assert folder.results("0001").summary["status"] == "finished"
    again = icedem.study_collect(out)
    assert list(again["id"]) == ["0000", "0001"]
    assert os.path.exists(out / "report.md")
    assert list(icedem.open_study(out).table["status"]) == ["finished", "finished"]
    with pytest.raises(icedem.ResultsError):
        icedem.open_study(tmp_path)
    # A folder in use is refused by the executor, said as a RunError.
    with pytest.raises(icedem.RunError, match="not empty"):
        icedem.study_run(tmp_path / "study.toml", out, icedem_bin=icedem_bin, progress=False)
