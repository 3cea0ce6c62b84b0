"""Ctrl-C: a run in a subprocess sent SIGINT stops with its checkpoint, and icedem.resume
continues it to the same end as an uninterrupted run."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import icedem

HERE = os.path.dirname(os.path.abspath(__file__))

SCRIPT = textwrap.dedent("""
    import signal, sys
    # A shell starts a background job with SIGINT ignored, and Python then keeps it ignored;
    # a user's terminal gives the default, KeyboardInterrupt, which this test is about.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    sys.path.insert(0, {here!r})
    import icedem
    from conftest import short_scenario
    s = short_scenario(run__duration=0.4)
    def progress(step, steps, t, elapsed, rate):
        print("step", step, flush=True)
    try:
        icedem._icedem.run(s, {out!r}, progress=progress, plots=False)
    except KeyboardInterrupt as e:
        print("interrupted:", e, flush=True)
        sys.exit(3)
    print("finished", flush=True)
""")


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child is POSIX")
def test_sigint_leaves_a_resumable_folder(tmp_path):
    out = tmp_path / "stopped"
    child = subprocess.Popen([sys.executable, "-c", SCRIPT.format(here=HERE, out=str(out))],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Wait until it steps (its first progress report), then Ctrl-C.
    first = child.stdout.readline()
    assert first.startswith("step"), first + child.stderr.read()
    # The first report means it is stepping; a short wait more, then the signal.
    time.sleep(0.05)
    child.send_signal(signal.SIGINT)
    try:
        rest, err = child.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        child.kill()
        raise
    assert child.returncode == 3, rest + err
    assert "checkpoint written" in rest and "icedem.resume" in rest
    r = icedem.open(out)
    assert r.status == "stopped"
    stopped_at = r.summary["duration_s"]
    assert 0 < stopped_at < 0.4
    # What was written before the stop reads as tables (the .partial files).
    done = icedem.resume(out, progress=False, plots=False)
    assert done.status == "finished"
    assert done.summary["duration_s"] == pytest.approx(0.4, rel=1e-3)
    # One row per 0.005 s and the last at the end, none twice across the stop.
    t = done.ice_force["time_s"]
    assert t.is_monotonic_increasing and t.is_unique
    assert len(t) == 81 and t.iloc[-1] == pytest.approx(0.4, rel=1e-3)
