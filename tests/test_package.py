"""What travels with the package: errata, printed values and captions (with provenance), and a wheel that works."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from saltation.reproduce import (
    errata_text,
    find_paper,
    packaged_captions,
    packaged_printed,
    paper_captions,
    printed_expansions,
)

ROOT = Path(__file__).resolve().parents[1]


def test_packaged_errata_are_docs_errata():
    # docs/errata.md is the source; the package carries a copy (make them identical after editing)
    assert errata_text() == (ROOT / "docs" / "errata.md").read_text(encoding="utf-8")


def test_packaged_printed_values_are_the_papers():
    paper = find_paper(ROOT)
    assert paper is not None, "the paper's TeX source is expected in shared/paper beside the checkout"
    printed, provenance = packaged_printed()
    raw = paper.read_bytes()
    assert provenance["sha256"] == hashlib.sha256(raw).hexdigest() and provenance["bytes"] == len(raw)
    assert printed == printed_expansions(paper)
    assert packaged_captions() == paper_captions(paper)
    assert set(printed) == {"no", "symmetric"} and len(printed["no"]) == 7
    assert printed["no"]["amplitude_squared"].equation == 38


@pytest.mark.slow
def test_a_wheel_in_a_fresh_environment_gives_the_full_report(tmp_path):
    # Build from a copy of the tree (the build writes build/ and *.egg-info beside the sources).
    tree = tmp_path / "tree"
    tree.mkdir()
    for name in ("pyproject.toml", "setup.py", "README.md", "LICENSE", "docs/errata.md"):
        (tree / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, tree / name)
    # The build parses the paper into package data (setup.py); the copy is not beside shared/, so name it.
    paper = find_paper(ROOT)
    assert paper is not None
    # no printed number in the sources: both are written into the wheel by the build
    assert not list((tree / "src").rglob("printed_expansions.json")) and not list((tree / "src").rglob("errata.md"))
    shutil.copytree(ROOT / "src", tree / "src", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    pip = [sys.executable, "-m", "pip"]
    wheels = tmp_path / "dist"
    subprocess.run(
        [*pip, "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q", "-w", str(wheels), str(tree)],
        check=True,
        capture_output=True,
        env={**os.environ, "SALTATION_PAPER": str(paper)},
    )
    (wheel,) = wheels.glob("saltation-*.whl")
    # A fresh environment with the wheel alone; its dependencies are this environment's, reached by
    # a path entry (no .pth of this environment is run, so the editable checkout stays out of sight).
    env_dir = tmp_path / "fresh"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(env_dir)], check=True)
    python = env_dir / "bin" / "python"
    subprocess.run([*pip, "--python", str(python), "install", "-q", "--no-deps", "--no-index", str(wheel)], check=True)
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True,
    ).stdout.strip()  # fmt: skip
    Path(site, "_saltation_test_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    env = {k: v for k, v in os.environ.items() if k not in ("SALTATION_PAPER", "PYTHONPATH")}
    where = subprocess.run(
        [str(python), "-c", "import saltation; print(saltation.__file__)"],
        check=True, capture_output=True, text=True, cwd=tmp_path, env=env,
    ).stdout  # fmt: skip
    assert where.startswith(str(env_dir)), where
    out = tmp_path / "report"
    proc = subprocess.run(
        [str(env_dir / "bin" / "saltation"), "reproduce", "--quick", "--workers", "2", "--out", str(out), "-q"],
        capture_output=True, text=True, cwd=tmp_path, env=env, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    md = (out / "report.md").read_text(encoding="utf-8")
    errata = md.split("## Errata", 1)[1]
    assert "| eq. | quantity | printed | program | agrees |" in errata and "not found" not in md
    printed = md.split("## Printed expansions", 1)[1].split("\n## ", 1)[0]
    assert "shipped with saltation" in printed and printed.count("| Nishimori–Ouchi | (") == 7
    # the printed values are in the comparison tables too
    assert "εM = a₁ printed" in md
    page = (out / "report.html").read_text(encoding="utf-8")
    assert "The steady state amplitude ε M vs. k" in page
