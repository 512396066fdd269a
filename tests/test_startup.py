"""Start-up: ``import saltation`` and the command line load only what they use.

The heavy dependencies (SciPy's optimisers, xarray, pandas, matplotlib, numba,
tqdm, dask) must not load when the package is imported or ``saltation --help``
runs; each check runs in a fresh interpreter, since this test process has them
all loaded. The lazy names (``__init__.pyi`` stubs, the command table) must
resolve to what they stand for.
"""

from __future__ import annotations

import ast
import importlib
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import click
import pytest

import saltation

#: Modules that neither ``import saltation`` nor ``saltation --help`` may load.
HEAVY = ("scipy.optimize", "xarray", "pandas", "matplotlib", "numba", "tqdm", "dask")
PACKAGE = Path(saltation.__file__).parent


def _fresh(code: str) -> dict:
    """Run ``code`` in a fresh interpreter; it prints one JSON object as its last line."""
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, check=False, timeout=60
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_import_saltation_loads_no_heavy_dependency():
    found = _fresh(
        f"""
        import json, sys
        before = set(sys.modules)
        import saltation
        print(json.dumps({{"heavy": [m for m in {HEAVY!r} if m in sys.modules],
                          "metadata": "importlib.metadata" in set(sys.modules) - before,
                          "loaded": sorted(m for m in sys.modules if m.startswith("saltation"))}}))
        """
    )
    assert found["heavy"] == []
    assert not found["metadata"], "the version is read when asked for, not at import"
    assert found["loaded"] == ["saltation"]


def test_cli_import_and_help_load_no_heavy_dependency_and_no_command():
    """``saltation --help`` and ``--version`` through ``main``, in-process: click and the command table only."""
    found = _fresh(
        f"""
        import contextlib, io, json, sys
        import saltation.cli as cli
        imported = [m for m in {HEAVY!r} if m in sys.modules]
        lazy = io.StringIO()
        with contextlib.redirect_stdout(lazy):
            status = cli.main(["--help"])
        with contextlib.redirect_stdout(io.StringIO()) as version:
            version_status = cli.main(["--version"])
        heavy = [m for m in {HEAVY!r} if m in sys.modules]
        commands = sorted(m for m in sys.modules if m.startswith("saltation.cli._") and m != "saltation.cli._domains")
        numpy = "numpy" in sys.modules
        cli.load_commands()
        eager = io.StringIO()
        with contextlib.redirect_stdout(eager):
            cli.main(["--help"])
        version = [version_status, version.getvalue()]
        print(json.dumps({{"status": status, "version": version, "imported": imported, "heavy": heavy,
                          "commands": commands, "numpy": numpy, "lazy": lazy.getvalue(), "eager": eager.getvalue()}}))
        """
    )
    assert found["status"] == 0
    assert found["version"] == [0, f"saltation, version {saltation.__version__}\n"]
    assert found["imported"] == [] and found["heavy"] == []
    assert found["commands"] == [], "listing the commands loads none of them"
    assert not found["numpy"]
    # The listing from the table is the one click prints from the loaded commands.
    assert found["lazy"] == found["eager"]
    assert all(f"  {name} " in found["lazy"] for name in ("linear", "simulate", "wavelength-selection"))


def test_a_command_loads_its_own_module_only():
    found = _fresh(
        """
        import contextlib, io, json, sys
        import saltation.cli as cli
        with contextlib.redirect_stdout(io.StringIO()):
            status = cli.main(["laws", "--json"])
        loaded = sorted(m for m in sys.modules if m.startswith("saltation.cli._"))
        print(json.dumps({"status": status, "commands": loaded}))
        """
    )
    assert found["status"] == 0
    assert "saltation.cli._laws" in found["commands"]
    assert not {"saltation.cli._simulate", "saltation.cli._reproduce", "saltation.cli._lattice"} & set(
        found["commands"]
    )


def test_every_command_help_loads_no_heavy_dependency():
    """``saltation <command> --help`` for every command: the options only, none of the science's libraries."""
    found = _fresh(
        f"""
        import contextlib, io, json, sys
        import saltation.cli as cli
        heavy = {{}}
        names = list(cli.app.list_commands(None))
        for name in names:
            with contextlib.redirect_stdout(io.StringIO()):
                cli.main([name, "--help"])
            heavy[name] = [m for m in {HEAVY!r} + ("scipy",) if m in sys.modules]
        print(json.dumps({{"names": names, "heavy": heavy}}))
        """
    )
    assert len(found["names"]) >= 13
    assert found["heavy"] == {name: [] for name in found["names"]}


def _stubs() -> list[Path]:
    return sorted(PACKAGE.rglob("__init__.pyi"))


def _stub_imports(stub: Path) -> tuple[list[str], dict[str, str]]:
    """(submodules, {name: submodule}) that the stub ``stub`` lists, as lazy_loader reads them."""
    submodules: list[str] = []
    names: dict[str, str] = {}
    for node in ast.walk(ast.parse(stub.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            assert node.level == 1, f"{stub}: lazy_loader reads only 'from .x import y'"
            for alias in node.names:
                if node.module is None:
                    submodules.append(alias.name)
                else:
                    names[alias.name] = node.module
    return submodules, names


def _package_of(stub: Path) -> str:
    return ".".join(("saltation", *stub.parent.relative_to(PACKAGE).parts))


@pytest.mark.parametrize("stub", _stubs(), ids=lambda p: _package_of(p))
def test_every_name_of_a_stub_resolves_to_what_it_names(stub):
    package = importlib.import_module(_package_of(stub))
    submodules, names = _stub_imports(stub)
    assert submodules or names
    for sub in submodules:
        assert getattr(package, sub) is importlib.import_module(f"{package.__name__}.{sub}"), sub
    for name, module in names.items():
        value = getattr(package, name)
        assert value is getattr(importlib.import_module(f"{package.__name__}.{module}"), name), name
    for name in package.__all__:
        assert name in names or name in submodules or name == "__version__", f"{name} is not in {stub.name}"
        assert getattr(package, name) is not None
    assert set(package.__all__) <= set(dir(package))


def test_the_package_exports_the_stub_names_without_its_subpackages():
    submodules, names = _stub_imports(PACKAGE / "__init__.pyi")
    assert set(saltation.__all__) == {*names, "__version__"}
    assert saltation._SUBMODULES == frozenset(submodules)
    from importlib.metadata import version

    assert saltation.__version__ == version("saltation")
    with pytest.raises(AttributeError, match="module 'saltation' has no attribute 'no_such_name'"):
        _ = saltation.no_such_name  # type: ignore[attr-defined]


def test_the_command_table_is_what_the_commands_say():
    """Each summary of ``saltation --help`` is what click prints from the loaded command, at any width."""
    from saltation.cli import COMMAND_TABLE, app, load_commands

    commands = load_commands()
    assert list(commands) == list(COMMAND_TABLE) == list(app.commands)
    for name, (module, attribute, summary) in COMMAND_TABLE.items():
        command = commands[name]
        assert command.name == name
        assert command is getattr(importlib.import_module(module, "saltation.cli"), attribute)
        assert not command.short_help and not command.deprecated and not command.hidden
        stand_in = click.Command(name, help=summary)
        for limit in range(10, 200, 3):
            assert stand_in.get_short_help_str(limit) == command.get_short_help_str(limit), (name, limit)
    # The attributes the module had when it imported every command still resolve.
    import saltation.cli as cli
    from saltation.cli._planform import planform_command
    from saltation.cli._simulate import simulate_command

    assert cli.simulate_command is simulate_command and cli.planform_command is planform_command
    assert cli.COMMANDS == list(commands.values())
    assert "linear" in app.commands and "no-such-command" not in app.commands
