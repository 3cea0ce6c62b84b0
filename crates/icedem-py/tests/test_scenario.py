"""Scenarios: templates, dotted keys validated as they are set, save, check()."""

import pytest

import icedem


def test_templates():
    t = icedem.templates()
    assert "level-cone" in t and "jack-up" in t
    s = icedem.Scenario.template("level-cone")
    assert s.title == "Level ice on an upward cone"
    assert s.name == "<template level-cone>"
    assert s.text.startswith("#")  # the commented template
    with pytest.raises(icedem.ScenarioError, match="level-cone"):
        icedem.Scenario.template("no-such")


def test_dotted_keys_read_and_set():
    s = icedem.Scenario.template("level-cone")
    assert s["ice.level.thickness"] == 0.25
    s["ice.level.thickness"] = 0.3
    assert s["ice.level.thickness"] == 0.3
    # A whole number for a real key is written as a real.
    s["ice.level.length"] = 5
    assert "length = 5.0" in s.text
    assert s["ice.level.velocity"] == [1.0, 0.0, 0.0]
    # A key the file leaves out reads as its default.
    assert "run.checkpoint_interval" not in s
    assert s["run.checkpoint_interval"] == 600.0
    with pytest.raises(KeyError):
        s["ice.level.no_such_key"]
    d = s.describe("ice.level.thickness")
    assert d["unit"] == "m" and d["kind"] == "number" and d["required"]


def test_a_value_out_of_range_raises_scenario_error_and_changes_nothing():
    s = icedem.Scenario.template("level-cone")
    before = s.text
    with pytest.raises(icedem.ScenarioError) as info:
        s["ice.level.thickness"] = -1
    e = info.value
    assert e.file == "<template level-cone>"
    assert e.key == "ice.level.thickness"
    assert e.rule == "must be > 0"
    assert isinstance(e.line, int) and e.line > 0
    assert s.text.splitlines()[e.line - 1].lstrip().startswith("thickness")
    assert "[m]" in str(e)
    assert s.text == before and s["ice.level.thickness"] == 0.25
    assert isinstance(e, icedem.IcedemError)


def test_schema_ranges_and_kinds():
    s = icedem.Scenario.template("level-cone")
    with pytest.raises(icedem.ScenarioError) as info:
        s["ice.level.packing"] = "hexagonal-ish"
    assert info.value.key == "ice.level.packing"
    with pytest.raises(icedem.ScenarioError):
        s["run.duration"] = "three seconds"
    with pytest.raises(icedem.ScenarioError) as info:
        s["ice.level.no_such_key"] = 1.0
    assert "no_such_key" in str(info.value)
    with pytest.raises(TypeError):
        s["run.duration"] = object()


def test_errors_of_a_file_name_the_file_and_line(tmp_path):
    p = tmp_path / "bad.toml"
    s = icedem.Scenario.template("level-cone")
    s.save(str(p))
    text = p.read_text().replace("thickness = 0.25", "thickness = -0.25")
    p.write_text(text)
    with pytest.raises(icedem.ScenarioError) as info:
        icedem.Scenario.from_file(str(p))
    e = info.value
    assert e.file == str(p) and e.key == "ice.level.thickness"
    assert text.splitlines()[e.line - 1].startswith("thickness = -0.25")
    with pytest.raises(icedem.ScenarioError):
        icedem.Scenario.from_file(str(tmp_path / "missing.toml"))


def test_save_keeps_comments_and_order(tmp_path):
    s = icedem.Scenario.template("level-cone")
    original = s.text
    s["ice.level.thickness"] = 0.3
    p = tmp_path / "cone.toml"
    s.save(str(p))
    saved = p.read_text()
    assert s.name == str(p)
    # One line differs, and its comment (if any) stays.
    diff = [(a, b) for a, b in zip(original.splitlines(), saved.splitlines()) if a != b]
    assert len(original.splitlines()) == len(saved.splitlines())
    assert diff == [("thickness = 0.25", "thickness = 0.3")]
    again = icedem.Scenario.from_file(str(p))
    assert again["ice.level.thickness"] == 0.3 and again.text == saved


def test_delete_a_key_takes_its_default():
    s = icedem.Scenario.template("level-cone")
    del s["run.seed"]
    assert "run.seed" not in s
    assert s["run.seed"] == 1
    with pytest.raises(KeyError):
        del s["run.seed"]


def test_check_returns_the_derived_quantities():
    from conftest import short_scenario

    c = short_scenario().check(timing=False)
    assert c["file"] == "<template level-cone>"
    m = c["model"]
    assert m["particles_at_most"] == 64 and m["particles"] == 64
    assert m["time_step_s"] > 0 and m["time_step_s"] == m["automatic_time_step_s"]
    assert m["time_step_fixed"] is False
    assert m["steps"] == pytest.approx(0.1 / m["time_step_s"], rel=1e-3)
    assert m["particle_steps"] == m["particles"] * m["steps"]
    assert 0 <= m["first_contact_time_s"] < 0.01
    ice = c["ice"]
    assert ice["level_layers"] == 1 and ice["level_modelled_thickness_m"] > 0
    assert ice["flexural_strength_Pa"] > 0
    assert c["bonds"]["bond_tensile_strength_Pa"] > 0
    assert c["structure"]["triangles"] > 0
    assert any("cone" in line for line in c["lines"])
    assert "fixed in place" in c["lines"]
    timed = short_scenario().check(duration=0.05)
    assert timed["model"]["duration_s"] == 0.05
    assert timed["model"]["wall_time_s"] > 0 and timed["model"]["memory_bytes"] > 0
    assert timed["model"]["threads"] >= 1


def test_check_agrees_with_the_cli(icedem_bin, short_file):
    """One source: every line check() states is a line `icedem check` prints (the timed ones
    aside, which vary from run to run), and its numbers are those lines' numbers."""
    import subprocess

    text = subprocess.run([icedem_bin, "check", str(short_file)], check=True,
                          capture_output=True, text=True).stdout
    c = icedem.Scenario.from_file(str(short_file)).check(timing=False)
    printed = [line.strip() for line in text.splitlines()]
    for line in c["lines"]:
        assert any(line.strip() in p for p in printed), f"{line!r} not in:\n{text}"
    m = c["model"]
    assert f"particles {m['particles']}" in printed
    assert f"bonds {m['bonds']}" in printed
    assert f"steps {m['steps']} for 0.1 s" in printed
    assert any(p.startswith("Δt = ") for p in printed) and m["time_step_s"] > 0
