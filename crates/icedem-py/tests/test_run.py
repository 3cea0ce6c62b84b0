"""Runs from Python against the CLI, and every accessor of Results."""

import subprocess

import numpy as np
import pytest

import icedem


def test_ice_force_bytes_match_the_cli(tmp_path, icedem_bin, short_file, short_run):
    out = tmp_path / "cli"
    subprocess.run([icedem_bin, "run", str(short_file), "-o", str(out), "--quiet"], check=True)
    py = open(f"{short_run.dir}/ice_force.csv", "rb").read()
    cli = (out / "ice_force.csv").read_bytes()
    assert len(cli) > 100
    assert py == cli
    for name in ("bonds.csv", "bond_breaks.csv", "ice_force_parts.csv"):
        assert (out / name).read_bytes() == open(f"{short_run.dir}/{name}", "rb").read(), name


def test_summary(short_run):
    s = short_run.summary
    assert s["status"] == "finished" == short_run.status
    assert s["particles"] == 64
    assert s["broken_bonds"] > 0
    assert s["peak_fx_N"] > 0
    assert s["frames"] == len(short_run.frames)


def test_ice_force(short_run):
    f = short_run.ice_force
    assert list(f.columns[:4]) == ["time_s", "fx_N", "fy_N", "fz_N"]
    assert len(f) == 21  # a row each 0.005 s, and one at the end
    assert f["fx_N"].max() == pytest.approx(short_run.summary["peak_fx_instant_N"], rel=0.2)
    assert f["time_s"].is_monotonic_increasing


def test_bonds_and_breaks(short_run):
    b = short_run.bonds
    assert {"time_s", "intact", "broken"} <= set(b.columns)
    assert b["broken"].iloc[-1] == short_run.summary["broken_bonds"]
    br = short_run.bond_breaks
    assert list(br.columns) == ["time_s", "x_m", "y_m", "z_m", "mode", "particle_a", "particle_b"]
    assert len(br) == short_run.summary["broken_bonds"]
    assert set(br["mode"]) <= {"tension", "shear", "compression", "crushing"}
    assert br["particle_a"].dtype == np.int64


def test_parts_and_crushing(short_run):
    p = short_run.parts
    assert list(p.columns) == ["time_s", "structure_fx_N", "structure_fy_N", "structure_fz_N"]
    assert np.allclose(p["structure_fx_N"], short_run.ice_force["fx_N"])
    assert "crushed_volume_m3" in short_run.crushing.columns


def test_fixed_structure_has_no_structure_or_panels(short_run):
    assert short_run.structure is None
    assert short_run.panels is None


def test_structure_and_panels(springs_run):
    st = springs_run.structure
    assert list(st.columns[:4]) == ["time_s", "ux_m", "uy_m", "uz_m"]
    assert len(st) == len(springs_run.ice_force)
    pn = springs_run.panels
    assert pn.columns[0] == "time_s"
    assert all(c.endswith("_Pa") for c in pn.columns[1:])
    assert len(pn.columns) > 1


def test_frames(short_run):
    frames = short_run.frames
    assert len(frames) == short_run.summary["frames"] > 1
    times = frames.times
    assert times.dtype == np.float64 and np.all(np.diff(times) > 0)
    n = frames.particle_count
    last = frames[-1]
    assert len(last) == n == 64
    assert last.positions.shape == (n, 3) and last.positions.dtype == np.float64
    assert last.velocities.shape == (n, 3) and last.velocities.dtype == np.float32
    assert last.angular_velocities.shape == (n, 3)
    assert last.diameters.dtype == np.float32 and np.all(last.diameters <= 0.25 + 1e-6)
    assert last.bodies.dtype == np.uint32
    # Absolute positions are the stored offsets from the frame's origin.
    assert np.allclose(last.positions, last.offsets + last.origin, atol=1e-6)
    # The sheet drifts at 1 m/s in +x.
    assert last.positions[:, 0].mean() > frames[0].positions[:, 0].mean()
    assert [f.index for f in frames] == list(range(len(frames)))
    assert frames.at(times[1] + 1e-9).index == 1
    with pytest.raises(IndexError):
        frames[len(frames)]


def test_tables_without_pandas(short_run, monkeypatch):
    monkeypatch.setattr(icedem, "_pandas", None)
    f = short_run.ice_force
    assert isinstance(f, np.ndarray) and f.dtype.names[:2] == ("time_s", "fx_N")
    br = short_run.bond_breaks
    assert br.dtype.names[4] == "mode" and br["mode"][0] in ("tension", "shear")


def test_open_and_scenario(short_run):
    r = icedem.open(short_run.dir)
    assert r.summary == short_run.summary
    assert r.scenario()["ice.level.width"] == 2.0
    with pytest.raises(icedem.ResultsError):
        icedem.open(short_run.dir + "-nowhere")


def test_run_errors(tmp_path, short_run):
    s = icedem.Scenario.template("level-cone")
    with pytest.raises(icedem.RunError, match="duration"):
        icedem.run(s, tmp_path / "x", duration=-1.0, progress=False)
    with pytest.raises(icedem.RunError, match="backend"):
        icedem.run(s, tmp_path / "x", backend="vulkan", progress=False)
    # Another run's folder is not overwritten unless asked.
    with pytest.raises(icedem.RunError):
        icedem.run(s, short_run.dir, duration=0.001, progress=False)
    with pytest.raises(icedem.ScenarioError):
        icedem.run(tmp_path / "missing.toml", tmp_path / "y", progress=False)


def test_progress_callback_and_duration(tmp_path):
    from conftest import short_scenario

    r = icedem.run(short_scenario(), tmp_path / "d", duration=0.01, progress=True, plots=False)
    assert r.summary["duration_s"] == pytest.approx(0.01, rel=1e-3)
    assert len(r.ice_force) == 3  # a row each 0.005 s, and one at the end
