"""``saltation linear``: output, plots and one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from matplotlib.image import imread

from saltation.cli import main


def run(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_json_critical_point(capsys):
    code, out, _ = run(capsys, "linear", "--model", "symmetric", "--json")
    assert code == 0
    data = json.loads(out)
    assert {"k_c", "J_c", "wavelength_c", "phase_velocity_c", "group_velocity_c"} <= set(data)
    assert round(data["phase_velocity_c"], 2) == -5.60


def test_json_with_flux(capsys):
    code, out, _ = run(capsys, "linear", "--model", "no", "--J", "4.7", "--json")
    data = json.loads(out)
    assert code == 0
    (band,) = data["band"]
    assert band[0] < data["k_max"] < band[1]
    assert data["sigma_max"] > 0


def test_text_output_below_onset(capsys):
    code, out, _ = run(capsys, "linear", "--J", "4.5")
    assert code == 0
    assert "flat bed stable" in out


@pytest.mark.parametrize("suffix", ["png", "pdf"])
def test_plot_is_written(capsys, tmp_path, suffix):
    path = tmp_path / f"diagram.{suffix}"
    code, _out, _ = run(capsys, "linear", "--J", "4.7", "--plot", str(path))
    assert code == 0 and path.exists()
    if suffix == "png":
        image = imread(path)
        assert image.shape[0] > 100 and image.shape[1] > 200
    else:
        assert path.read_bytes().startswith(b"%PDF")


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["linear", "--J", "-1"], "'--J': must lie in (0, 10000]"),
        (["linear", "--J", "inf"], "'--J': must be finite, in (0, 10000], got inf"),
        (["linear", "--model", "dune"], "'dune' is not one of"),
        (["linear", "--plot", "x.gif"], "--plot must end in one of .png, .pdf, .svg"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, args, fragment):
    code, _out, err = run(capsys, *args)
    assert code == 2
    assert fragment in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_console_script_exit_status():
    proc = subprocess.run(
        [sys.executable, "-m", "saltation.cli", "linear", "--J", "0"], capture_output=True, text=True, check=False
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith("saltation: error: Invalid value for '--J': must lie in (0, 10000]")
