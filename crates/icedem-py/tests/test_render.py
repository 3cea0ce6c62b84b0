"""Results.render against `icedem render`: the same picture from the same folder, time and
options (byte for byte), the size asked, and the CLI's message for a bad option or a missing
GPU adapter.

Drawing needs a GPU adapter (lavapipe, mesa-vulkan-drivers, is one); without one the
drawing tests skip, unless ``ICEDEM_REQUIRE_GPU`` is set, when they fail.
"""

import os
import struct
import subprocess
import sys

import pytest

import icedem


def png_size(path):
    """(width, height) [pixels] of a PNG file, from its IHDR chunk."""
    data = open(path, "rb").read(24)
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    return struct.unpack(">II", data[16:24])


def render_or_skip(results, path, **options):
    try:
        return results.render(path, **options)
    except icedem.IcedemError as e:
        if "no usable GPU adapter" in str(e) and not os.environ.get("ICEDEM_REQUIRE_GPU"):
            pytest.skip(f"no GPU adapter: {e}")
        raise


def test_render_is_the_cli_picture(tmp_path, icedem_bin, short_run):
    py = tmp_path / "py.png"
    t = render_or_skip(short_run, py, time=0.05, color_by="body", size=(320, 240))
    assert png_size(py) == (320, 240)
    # The last frame at or before 0.05 s, frames about 0.02 s apart (at whole steps).
    assert 0.03 < t <= 0.05, t
    cli = tmp_path / "cli.png"
    args = [icedem_bin, "render", short_run.dir, "--time", "0.05", "--color-by", "body",
            "--size", "320x240", "-o", str(cli)]
    subprocess.run(args, check=True, capture_output=True)
    assert py.read_bytes() == cli.read_bytes()


def test_render_defaults_are_the_cli_defaults(tmp_path, icedem_bin, short_run):
    py = tmp_path / "py.png"
    render_or_skip(short_run, py)
    assert png_size(py) == (1280, 720)
    cli = tmp_path / "cli.png"
    subprocess.run([icedem_bin, "render", short_run.dir, "-o", str(cli)], check=True,
                   capture_output=True)
    assert py.read_bytes() == cli.read_bytes()


def test_render_options_refused_with_the_cli_message(tmp_path, icedem_bin, short_run):
    cases = [
        (dict(size=(8, 100)), ["--size", "8x100"], "`8` must be a whole number of pixels"),
        (dict(color_by="colour"), ["--color-by", "colour"], "colour"),
        (dict(background="#zz0000"), ["--background", "#zz0000"],
         "`#zz0000` is not a colour #rrggbb"),
        (dict(range=(2.0, 1.0)), ["--range", "2,1"], "MIN must be below MAX"),
    ]
    for kwargs, flags, words in cases:
        with pytest.raises(icedem.IcedemError) as e:
            short_run.render(tmp_path / "bad.png", **kwargs)
        o = subprocess.run([icedem_bin, "render", short_run.dir, "-o", "x.png", *flags],
                           capture_output=True, text=True, cwd=tmp_path)
        assert o.returncode != 0
        assert words in str(e.value), (kwargs, str(e.value))
        # The reader's own message is the CLI's, after clap's "invalid value … for …: ".
        why = str(e.value).split(": ", 1)[1]
        assert why in o.stderr, (kwargs, why, o.stderr)
    with pytest.raises(icedem.IcedemError, match="finite"):
        short_run.render(tmp_path / "bad.png", time=float("nan"))
    with pytest.raises(icedem.IcedemError, match="comes from its extension"):
        render_or_skip(short_run, tmp_path / "bad.txt")
    assert not (tmp_path / "bad.png").exists()


def test_render_without_an_adapter_raises_the_cli_message(tmp_path, icedem_bin, short_run):
    # The Vulkan loader pointed at no driver: no adapter at all (as the CLI's GPU tests do).
    env = dict(os.environ, VK_ICD_FILENAMES=str(tmp_path / "no-such-driver.json"),
               WGPU_BACKEND="vulkan")
    code = (
        "import sys, icedem\n"
        "try:\n"
        f"    icedem.open({short_run.dir!r}).render({str(tmp_path / 'p.png')!r})\n"
        "except icedem.IcedemError as e:\n"
        "    print(e)\n"
        "    sys.exit(3)\n"
    )
    o = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert o.returncode == 3, o.stdout + o.stderr
    message = o.stdout.strip()
    assert message.startswith("no usable GPU adapter"), message
    cli = subprocess.run([icedem_bin, "render", short_run.dir, "-o", str(tmp_path / "c.png")],
                         env=env, capture_output=True, text=True)
    assert cli.returncode == 1
    assert cli.stderr.strip() == f"error: {message}"
    assert not (tmp_path / "p.png").exists()
