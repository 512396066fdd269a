"""The documentation builds with no warning, the tutorial notebook executes, the API is in it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_docs_build_without_warnings_and_the_notebook_runs(tmp_path):
    html = tmp_path / "html"
    # -W: warnings are errors; -E and a fresh doctree folder: nothing cached from an earlier build.
    cmd = [sys.executable, "-m", "sphinx", "-W", "-E", "-q", "-b", "html", "-d", str(tmp_path / "doctrees")]
    env = {**os.environ, "MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1"}
    proc = subprocess.run([*cmd, str(ROOT / "docs"), str(html)], capture_output=True, text=True, env=env, check=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    tutorial = (html / "tutorial.html").read_text(encoding="utf-8")
    # the notebook ran: its printed results and its figure are on the page
    assert "exact (Bloch):" in tutorial and "negative: upwind" in tutorial and "<img" in tutorial
    api = (html / "api" / "simulation.html").read_text(encoding="utf-8")
    assert 'id="saltation.simulation.simulate"' in api
    for page in ("simulation", "theory", "travelling", "reproduce", "errata", "examples", "cli", "quickstart"):
        assert (html / f"{page}.html").is_file()
    assert "bash_source" in (html / "cli.html").read_text(encoding="utf-8")
