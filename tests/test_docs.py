"""The documentation builds with no warning, the tutorial notebook executes, the API is in it."""

from __future__ import annotations

import importlib
import json
import os
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import click
import pytest

import saltation
from saltation.cli import app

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
    _check_cli_page(html / "cli.html")
    _check_api_pages(html / "api")
    _check_notebook(html)
    _keep_artefacts(html)


def _keep_artefacts(html: Path) -> None:
    """CI keeps the executed notebook and the built pages: it sets ``SALTATION_ARTIFACTS`` to a folder."""
    import shutil

    folder = os.environ.get("SALTATION_ARTIFACTS")
    if folder:
        target = Path(folder)
        target.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(html / "tutorial.ipynb", target / "tutorial.ipynb")
        shutil.copytree(html, target / "html", dirs_exist_ok=True)


def _check_cli_page(page: Path) -> None:
    """Every command of ``saltation --help`` has its section (sphinx-click), with its options."""
    text = page.read_text(encoding="utf-8")
    with click.Context(app) as ctx:
        commands = app.list_commands(ctx)
    assert {"simulate", "travelling", "branch", "lattice", "laws", "drift", "reproduce"} <= set(commands)
    for name in commands:
        assert f'id="saltation-{name}"' in text, f"saltation {name} is missing from the CLI page"
        for param in app.get_command(ctx, name).params:
            for opt in getattr(param, "opts", []):
                if opt.startswith("--") and not getattr(param, "hidden", False):
                    assert f"{opt}" in text, f"saltation {name} {opt} is missing from the CLI page"
    assert 'id="saltation-simulate-size-lx-ly"' in text  # the 2D options of simulate --size


def _check_api_pages(folder: Path) -> None:
    """The API reference documents every public module of the package and no private one, with type hints."""
    text = "".join(p.read_text(encoding="utf-8") for p in folder.glob("*.html"))
    modules = re.findall(r'id="module-(saltation[\w.]*)"', text)
    public = ["saltation"] + [
        f"saltation.{m.name}" for m in pkgutil.iter_modules(saltation.__path__) if not m.name.startswith("_")
    ]
    missing = sorted(set(public) - set(modules))
    assert not missing, f"public modules without an API page: {missing}"
    private = [m for m in modules if any(part.startswith("_") for part in m.split("."))]
    assert not private, f"private modules in the API reference: {private}"
    # the reference shows exactly the public surface: every name of a module's __all__, nothing else
    ids = set(re.findall(r'id="(saltation(?:\.\w+)+)"', text))
    shown = {i.rsplit(".", 1)[1] for i in ids}
    for name in public:
        module = importlib.import_module(name)
        exported = getattr(module, "__all__", [])
        undocumented = [n for n in exported if n not in shown and n != "__version__"]
        assert not undocumented, f"{name}: public names without an API entry: {undocumented}"
        extra = [
            i for i in ids if i.count(".") == name.count(".") + 1 and i.startswith(name + ".")
            and i.rsplit(".", 1)[1] not in exported and f"module-{i}" not in text
        ]  # fmt: skip
        assert not extra, f"{name}: API entries of names it does not export: {extra}"
    # type hints are shown: a parameter without a type in its docstring gets its annotation
    field = (folder / "field.html").read_text(encoding="utf-8")
    signature = field[field.index('id="saltation.field.get_sand_preset"') :][:3000]
    assert "Parameters" in signature and "str" in signature


def _check_notebook(html: Path) -> None:
    """The executed tutorial is in the output as a notebook with its outputs, linked from its page."""
    notebook = json.loads((html / "tutorial.ipynb").read_text(encoding="utf-8"))
    code = [c for c in notebook["cells"] if c["cell_type"] == "code"]
    assert code and all(c.get("execution_count") for c in code), "the notebook was not executed"
    assert sum(bool(c.get("outputs")) for c in code) >= len(code) - 1
    outputs = json.dumps([c.get("outputs") for c in code])
    assert "image/png" in outputs and "negative: upwind" in outputs
    assert 'href="tutorial.ipynb"' in (html / "tutorial.html").read_text(encoding="utf-8")
