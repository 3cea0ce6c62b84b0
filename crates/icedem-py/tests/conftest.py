"""Shared fixtures: a short level-cone run (64 particles, a tenth of a second, about 4 s of
wall time on one core) and the ``icedem`` binary the CLI comparisons run.

The binary is ``$ICEDEM_BIN``, else ``icedem`` on ``PATH``; tests that need it are skipped
without one (``.ci/python.sh`` builds it and sets the variable).
"""

import os
import shutil

import pytest

import icedem

# The level-cone template shrunk to a 2 m × 2 m sheet of 0.25 m particles (one layer, 64
# particles) that starts 0.07 m from the cone: first contact at once, bonds broken within the
# first 0.02 s, 0.1 s in about 11 000 steps.
SHORT = {
    "ice.level.length": 2.0,
    "ice.level.width": 2.0,
    "ice.level.particle_diameter": 0.25,
    "ice.level.position": [-2.82, -1.0],
    "run.duration": 0.1,
    "run.frame_interval": 0.02,
}


def short_scenario(**overrides):
    """The short scenario (a fresh :class:`icedem.Scenario`), with dotted-key ``overrides``
    (``__`` for ``.``)."""
    s = icedem.Scenario.template("level-cone")
    for k, v in SHORT.items():
        s[k] = v
    for k, v in overrides.items():
        s[k.replace("__", ".")] = v
    return s


@pytest.fixture(scope="session")
def icedem_bin():
    path = os.environ.get("ICEDEM_BIN") or shutil.which("icedem")
    if not path:
        pytest.skip("no icedem binary: set ICEDEM_BIN (the CLI comparisons need it)")
    return path


@pytest.fixture(scope="session")
def short_file(tmp_path_factory):
    """The short scenario saved as a file."""
    path = tmp_path_factory.mktemp("scenario") / "short.toml"
    short_scenario().save(str(path))
    return path


@pytest.fixture(scope="session")
def short_run(tmp_path_factory, short_file):
    """The short scenario run from Python: its :class:`icedem.Results`."""
    out = tmp_path_factory.mktemp("runs") / "short"
    return icedem.run(str(short_file), out, progress=False, plots=False)


@pytest.fixture(scope="session")
def springs_run(tmp_path_factory):
    """The short scenario on springs with local-force panels (structure.csv, panels.csv)."""
    s = short_scenario(run__duration=0.03)
    s["structure.dynamics"] = {"mass": 2e4, "stiffness": [2e6, 2e6, 0.0],
                               "damping": [8000.0, 8000.0, 0.0]}
    s["structure.panels"] = {"row_height": 0.1, "rows": 4, "bottom": -0.2, "angle_deg": 30.0}
    out = tmp_path_factory.mktemp("runs") / "springs"
    return icedem.run(s, out, progress=False, plots=False)
