"""What travels with the package: the errata and the printed values as package data, and a wheel that works."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from importlib import resources
from pathlib import Path

import pytest

from saltation.reproduce import errata_text, printed_values

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "src" / "saltation" / "reproduce" / "data"


def test_errata_have_one_source_included_by_the_docs():
    # the table lives in the package data; the documentation page only includes it
    assert errata_text() == (DATA / "errata.md").read_text(encoding="utf-8")
    assert "| eq. | quantity | printed | program | agrees |" in errata_text()
    page = (ROOT / "docs" / "errata.md").read_text(encoding="utf-8")
    (target,) = re.findall(r"^```\{include\}\s+(\S+)\s*$", page, re.MULTILINE)
    assert (ROOT / "docs" / target).resolve() == (DATA / "errata.md").resolve()
    assert "|" not in page  # no second copy of the table


def test_printed_values_are_package_data():
    assert resources.files("saltation.reproduce").joinpath("data", "printed.toml").is_file()
    pv = printed_values()
    assert set(pv.expansions) == {"no", "symmetric"} and len(pv.expansions["no"]) == 8
    assert pv.expansions["no"]["amplitude_squared"].equation == 38
    assert not (ROOT / "setup.py").exists()  # no build hook: plain package data


def _env_without_paper() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k not in ("SALTATION_PAPER", "PYTHONPATH")}


@pytest.mark.slow
def test_a_wheel_in_a_fresh_environment_carries_its_data_and_runs(tmp_path):
    # Build from a copy of the tree with no paper anywhere near it (the build writes build/ and
    # *.egg-info beside the sources), and with SALTATION_PAPER unset.
    tree = tmp_path / "tree"
    tree.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, tree / name)
    shutil.copytree(ROOT / "src", tree / "src", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    pip = [sys.executable, "-m", "pip"]
    wheels = tmp_path / "dist"
    env = _env_without_paper()
    subprocess.run(
        [*pip, "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q", "-w", str(wheels), str(tree)],
        check=True, capture_output=True, env=env, cwd=tmp_path,
    )  # fmt: skip
    (wheel,) = wheels.glob("saltation-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        assert {"saltation/reproduce/data/printed.toml", "saltation/reproduce/data/errata.md"} <= names
        assert zf.read("saltation/reproduce/data/errata.md").decode("utf-8") == errata_text()
        # no paper in the wheel: no TeX file, no file holding the TeX source's preamble or abstract
        assert not [n for n in names if n.endswith(".tex")]
        markers = (b"\\documentstyle", b"\\begin{abstract}")
        assert not [n for n in names if any(m in zf.read(n) for m in markers)]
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
    where = subprocess.run(
        [str(python), "-c", "import saltation; print(saltation.__file__)"],
        check=True, capture_output=True, text=True, cwd=tmp_path, env=env,
    ).stdout  # fmt: skip
    assert where.startswith(str(env_dir)), where
    # The wheel's own command, its package data read from the wheel (the report itself is checked on the
    # suite's one reproduction run, tests/test_reproduce.py).
    proc = subprocess.run(
        [str(env_dir / "bin" / "saltation"), "linear", "--json"],
        capture_output=True, text=True, cwd=tmp_path, env=env, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["status"]
    data = subprocess.run(
        [str(python), "-c", "from saltation.reproduce import printed_values as p; v = p(); "
         "print(v.provenance.sha256, len(v.numbers))"],
        capture_output=True, text=True, cwd=tmp_path, env=env, check=True,
    ).stdout.split()  # fmt: skip
    assert data == [printed_values().provenance.sha256, str(len(printed_values().numbers))]


def test_the_install_step_compiles_every_kernel_the_study_calls(monkeypatch):
    """``make install`` runs saltation._compile: it calls the lattice kernels and the symmetric rows' kernel."""
    from saltation import _compile
    from saltation.lattice import _kernels
    from saltation.models import _landing_kernels

    called: list[str] = []
    for module, name in ((_kernels, "parallel_steps"), (_kernels, "sequential_steps"),
                         (_landing_kernels, "monotone_landing_rows")):  # fmt: skip
        original = getattr(module, name)

        def spy(*args, _original=original, _name=name, **kwargs):
            called.append(_name)
            return _original(*args, **kwargs)

        monkeypatch.setattr(module, name, spy)
    assert _compile.compile_kernels() > 0
    assert set(called) == {"parallel_steps", "sequential_steps", "monotone_landing_rows"}
    assert "saltation._compile" in (Path(__file__).resolve().parents[1] / "Makefile").read_text(encoding="utf-8")
