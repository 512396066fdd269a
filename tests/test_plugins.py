"""Saltation laws as plug-ins: the entry-point group, a law package installed beside saltation, declarations."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

import saltation.linear as lin
from saltation.cli import main
from saltation.models import ENTRY_POINT_GROUP, LAWS, LandingCoefficients, SaltationLaw, check_law, get_law
from saltation.models._parts import LAW_PARTS
from saltation.travelling import travelling_ripple

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "plugin_law"
#: saltation's own laws as pyproject.toml declares them (name = "module:Class"), in its order.
DECLARED_LAWS: dict[str, str] = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"][
    "entry-points"
][ENTRY_POINT_GROUP]


def test_the_package_declares_its_own_laws_in_the_entry_point_group():
    from saltation.models._builtin import is_builtin_law
    from saltation.models._registry import builtin_law_names

    declared = DECLARED_LAWS
    # built-in: the law classes of the package, in the order of its table (the metadata sorts them by name)
    assert builtin_law_names() == tuple(declared) == tuple(LAWS)[: len(declared)]
    assert all(is_builtin_law(LAWS[name]) for name in declared)
    for name, target in declared.items():
        module, _, attr = target.partition(":")
        assert LAWS[name].__module__ == module and LAWS[name].__qualname__ == attr
    # registered from the installed metadata (an editable install refreshes it)
    assert all(LAWS.sources[name] == "saltation" for name in declared)
    assert not LAWS.errors


def _install_example(target: Path) -> Path:
    """The example package installed into ``target`` with its dist-info (no network, no build isolation)."""
    source = target.parent / "plugin_law_source"
    shutil.copytree(EXAMPLE, source, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    cmd = [sys.executable, "-m", "pip", "install", "--no-deps", "--no-build-isolation", "--no-index", "-q"]
    proc = subprocess.run([*cmd, "--target", str(target), str(source)], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert list(target.glob("saltation_longer_hops-*.dist-info"))
    return target


@pytest.fixture(scope="module")
def plugin_site(tmp_path_factory) -> Path:
    return _install_example(tmp_path_factory.mktemp("site") / "lib")


def _saltation(site: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(site), "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, "-W", "error", "-m", "saltation", *args], capture_output=True, text=True, env=env, timeout=300
    )


def test_an_installed_law_package_is_listed_and_runs(plugin_site):
    proc = _saltation(plugin_site, "laws", "--json")
    assert proc.returncode == 0, proc.stderr
    table = json.loads(proc.stdout)
    assert set(DECLARED_LAWS) < set(table)
    entry = table["longer-hops"]
    assert entry["package"] == "saltation-longer-hops" and entry["implements"] == ["slope_landing"]
    assert entry["parameters"]["s"]["max"] == 0.5
    # its --law is valid in every command, at run time; near its own onset
    J, k = "4.8", "5.0"  # the law at s = 0.1 has J_c = 4.54, k_c = 5.00
    proc = _saltation(plugin_site, "travelling", "--law", "longer-hops", "--param", "s=0.1", "--J", J, "--k", k,
                      "--modes", "16", "--json")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["model"] == "longer-hops" and data["law_parameters"] == {"s": 0.1} and data["a1"] > 0.05
    # and check_law passes it (in a fresh interpreter that sees the package)
    code = (
        "from saltation.models import check_law, get_law; r = check_law(get_law('longer-hops', 4.8, s=0.2)); "
        "print(r.passed, r.message)"
    )
    env = {**os.environ, "PYTHONPATH": str(plugin_site), "OPENBLAS_NUM_THREADS": "1"}
    proc = subprocess.run([sys.executable, "-W", "error", "-c", code], capture_output=True, text=True, env=env)
    assert proc.returncode == 0 and proc.stdout.startswith("True"), proc.stdout + proc.stderr


def test_without_the_package_its_law_is_a_bad_name_listing_the_valid_ones(capsys):
    code = main(["travelling", "--law", "longer-hops", "--J", "4.8", "--k", "5.0"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "longer-hops" in err
    assert all(name in err for name in DECLARED_LAWS)


def test_a_broken_entry_point_is_left_out_with_a_warning(tmp_path):
    # a distribution whose entry point names a module that does not exist: the other laws stay
    info = tmp_path / "broken_law-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: broken-law\nVersion: 0.1\n", encoding="utf-8")
    (info / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\nbroken = no_such_module:Law\n", encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    proc = subprocess.run([sys.executable, "-m", "saltation", "laws", "--json"], capture_output=True, text=True,
                          env=env, timeout=120)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert set(json.loads(proc.stdout)) == set(DECLARED_LAWS)
    assert "'broken' left out" in proc.stderr and "no_such_module" in proc.stderr


# ------------------------------------------------------------------ declarations


@dataclasses.dataclass(frozen=True)
class _Undeclared(SaltationLaw):
    """x = xi + 1 + h(xi) + s h'(xi), its slope term NOT declared in ``implements`` (not registered)."""

    s: float = 0.05
    name: ClassVar[str] = "test-undeclared-slope"
    label: ClassVar[str] = "test undeclared slope"

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi + 1.0 + h_xi + self.s * profile(xi, 1)

    def landing_coefficients(self, xi, landing, profile):
        return LandingCoefficients(a=1.0, a1=self.s, b=0.0, b1=0.0)


@dataclasses.dataclass(frozen=True)
class _Declared(_Undeclared):
    name: ClassVar[str] = "test-declared-slope"
    implements: ClassVar = frozenset({"slope_landing"})


def test_a_slope_dependent_landing_without_its_declaration_fails_check_law_naming_it():
    bad = check_law(_Undeclared(J=4.8))
    assert not bad.passed and bad.status.name == "FAILED"
    (error,) = bad.declaration_errors
    assert "'slope_landing'" in error and "_Undeclared.implements" in error and "slope" in error
    assert "slope_landing" in bad.message
    assert bad.to_dict()["declaration_errors"] == [error]
    # the same law declared passes, and the solvers take its slope terms
    good = check_law(_Declared(J=4.8))
    assert good.passed and not good.declaration_errors, good.message
    assert _Declared.slope_dependent and not _Undeclared.slope_dependent
    law = _Declared(J=4.8).with_flux(1.04 * lin.critical_point(_Declared(J=4.8)).J_c)
    k = lin.critical_point(law).k_c
    assert travelling_ripple(law, k, n_modes=16).converged
    # undeclared, the travelling solver refuses it naming the declaration
    with pytest.raises(TypeError, match="slope_landing"):
        travelling_ripple(_Undeclared(J=law.J), k, n_modes=16)


def test_a_landing_that_reads_the_slope_is_found_without_its_coefficients():
    # the slope term missing from the coefficients too: only the probe of h' can see it
    @dataclasses.dataclass(frozen=True)
    class Hidden(_Undeclared):
        name: ClassVar[str] = "test-hidden-slope"

        def landing_coefficients(self, xi, landing, profile):
            return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)

    result = check_law(Hidden(J=4.8))
    assert not result.passed
    assert any("moves by" in e and "'slope_landing'" in e for e in result.declaration_errors)


def test_a_declared_part_that_is_not_implemented_is_named():
    @dataclasses.dataclass(frozen=True)
    class Claims(SaltationLaw):
        name: ClassVar[str] = "test-claims"
        label: ClassVar[str] = "test claims"
        implements: ClassVar = frozenset({"hop_distribution", "creep_flux"})

        def landing_points(self, xi, h_xi, profile, guess=None):
            return xi + 1.0 + h_xi

        def landing_coefficients(self, xi, landing, profile):
            return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)

    errors = check_law(Claims(J=4.8)).declaration_errors
    assert len(errors) == 2
    assert any("'hop_distribution'" in e and "hop_characteristic" in e for e in errors)
    assert any("'creep_flux'" in e for e in errors)


def test_an_undeclared_creep_symbol_and_takeoff_rate_are_named():
    @dataclasses.dataclass(frozen=True)
    class Quiet(SaltationLaw):
        name: ClassVar[str] = "test-quiet"
        label: ClassVar[str] = "test quiet"

        def landing_points(self, xi, h_xi, profile, guess=None):
            return xi + 1.0 + h_xi

        def landing_coefficients(self, xi, landing, profile):
            return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)

        def creep_symbol(self, k, ky=0.0):
            return super().creep_symbol(k, ky) - 0.3j * np.asarray(k)

        def takeoff_rate(self, xi, h_xi, profile):
            return 1.0 + 0.1 * h_xi

    errors = check_law(Quiet(J=4.8)).declaration_errors
    assert any("'creep_symbol'" in e for e in errors) and any("'takeoff_rate'" in e for e in errors)


def test_an_unknown_part_is_refused_when_the_class_is_made():
    with pytest.raises(TypeError, match="unknown part 'wings'"):

        class Wrong(SaltationLaw):
            implements: ClassVar = frozenset({"wings"})

    assert set(LAW_PARTS) >= {"takeoff_rate", "slope_landing", "hop_distribution", "creep_symbol", "creep_flux"}


# ------------------------------------------------------------------ plug-ins that cannot hurt the rest
#: The modules of the plug-ins below (each test removes them from sys.modules again).
_PLUGIN_PREFIX = "plugin_under_test_"

_LAW_MODULE = """
import numpy as np
from dataclasses import dataclass
from typing import ClassVar
from saltation.models import LandingCoefficients, SaltationLaw


@dataclass(frozen=True)
class Law(SaltationLaw):
    name: ClassVar[str] = "{name}"
    label: ClassVar[str] = "{name} law"

    def landing_points(self, xi, h_xi, profile, guess=None):
        return {landing}

    def landing_coefficients(self, xi, landing, profile):
        return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)
"""


def _plugin(site: Path, name: str, source: str) -> str:
    """A package ``<name>-law`` in ``site``: module and dist-info declaring ``name`` in the entry-point group."""
    module = _PLUGIN_PREFIX + name.replace("-", "_")
    site.mkdir(parents=True, exist_ok=True)
    (site / f"{module}.py").write_text(source, encoding="utf-8")
    info = site / f"{module}-0.1.dist-info"
    info.mkdir()
    package = f"{name}-law"
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {package}\nVersion: 0.1\n", encoding="utf-8")
    (info / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\n{name} = {module}:Law\n", encoding="utf-8")
    return package


def _law_plugin(site: Path, name: str, landing: str) -> str:
    """A plug-in law whose landing points are the expression ``landing`` (of xi, h_xi, profile)."""
    return _plugin(site, name, _LAW_MODULE.format(name=name, landing=landing))


@pytest.fixture
def site(tmp_path, monkeypatch):
    """A folder on sys.path for plug-ins, and LAWS as a fresh process sees it (discovered again on first use);
    both as they were afterwards."""
    path = tmp_path / "site"
    path.mkdir()
    monkeypatch.syspath_prepend(str(path))
    saved = [(d, dict(d)) for d in (LAWS._laws, LAWS.errors, LAWS.sources, LAWS.error_sources)]
    discovered = LAWS._discovered
    for d, _ in saved:
        d.clear()
    LAWS._discovered = False
    yield path
    for d, old in saved:
        d.clear()
        d.update(old)
    LAWS._discovered = discovered
    for module in [m for m in sys.modules if m.startswith(_PLUGIN_PREFIX)]:
        del sys.modules[module]


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def test_a_plugin_that_exits_on_import_leaves_every_command_alone(site, capsys):
    package = _plugin(site, "exiting", "import sys\nsys.exit('this plug-in ends the program')\n")
    code, out, err = _run(capsys, "linear", "--J", "4.7")
    assert code == 0 and err == "" and "J_c = 4.603" in out
    code, out, err = _run(capsys, "simulate", "--help")
    assert code == 0 and err == "" and "--t-end" in out
    # `laws` lists the others and warns in one line naming the package, the entry point and what it did
    code, out, err = _run(capsys, "laws", "--json")
    assert code == 0 and set(json.loads(out)) == set(DECLARED_LAWS)
    line = _one_line(err)
    assert line.startswith("saltation: warning:") and package in line
    assert f"exiting = {_PLUGIN_PREFIX}exiting:Law" in line and "SystemExit: this plug-in ends the program" in line
    # asked for by name, it is one usage error saying the same
    code, out, err = _run(capsys, "travelling", "--law", "exiting", "--J", "4.8", "--k", "4.5")
    line = _one_line(err)
    assert code == 2 and package in line and "SystemExit" in line and "shadowing" in line


def test_the_command_line_does_not_load_plugins_for_help_or_a_command_without_a_law(tmp_path):
    # A fresh interpreter with warnings as errors, as the console script runs: nothing of the plug-in shows,
    # and --help does not even discover the laws (the registry stays lazy)
    _plugin(tmp_path, "exiting", "import sys\nsys.exit('this plug-in ends the program')\n")
    code = (
        "from saltation.cli import main; from saltation.models import LAWS\n"
        "print(main(['simulate', '--help']) == 0 and not LAWS._discovered)\n"
        "print(main(['linear', '--J', '4.7']) == 0 and LAWS._discovered and 'exiting' in LAWS.errors)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "OPENBLAS_NUM_THREADS": "1"}
    proc = subprocess.run([sys.executable, "-W", "error", "-c", code], capture_output=True, text=True, env=env)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    lines = proc.stdout.splitlines()
    assert [line for line in lines if line in ("True", "False")] == ["True", "True"], proc.stdout
    assert any("--t-end" in line for line in lines) and any("J_c = 4.603" in line for line in lines)


def test_a_plugin_whose_import_fails_is_named_where_it_is_asked_for(site, capsys):
    package = _plugin(site, "needs-gdal", "raise ImportError('no module named osgeo')\n")
    code, out, err = _run(capsys, "laws")
    line = _one_line(err)
    assert code == 0 and "needs-gdal" in line and package in line and "ImportError: no module named osgeo" in line
    assert "shadowing:" in out
    code, out, err = _run(capsys, "linear", "--law", "needs-gdal", "--J", "4.7")
    line = _one_line(err)
    assert code == 2 and package in line and "ImportError" in line
    # the API says the same where a name is given
    with pytest.raises(ValueError, match=r"needs-gdal-law.*ImportError: no module named osgeo"):
        get_law("needs-gdal", 4.8)
    assert "needs-gdal" not in LAWS and "needs-gdal" in LAWS.errors


def test_a_plugin_raising_keyboardinterrupt_itself_is_left_out_but_the_users_ctrl_c_stops_discovery(site):
    # the interpreter's own SIGINT handler, as a command has it (a test runner may have put another)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _plugin(site, "impostor", "raise KeyboardInterrupt\n")
        assert "impostor" not in LAWS and "KeyboardInterrupt" in LAWS.errors["impostor"]
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the handler is given back
        # the user's Ctrl-C while a plug-in loads (a real SIGINT) goes through
        _plugin(site, "slow", "import os, signal, time\nos.kill(os.getpid(), signal.SIGINT)\ntime.sleep(5)\n")
        LAWS._discovered = False
        with pytest.raises(KeyboardInterrupt):
            list(LAWS)
    finally:
        signal.signal(signal.SIGINT, previous)


@pytest.mark.parametrize(
    ("landing", "fragment"),
    [
        ("xi[:-1] + 1.0 + h_xi[:-1]", "landing points of shape (15,), not (16,)"),
        ("xi + 1.0 + h_xi + np.nan", "landing points with values that are not finite (NaN"),
        ("xi + 1.0 + h_xi + 0.1j", "complex landing points for a real bed"),
    ],
    ids=["wrong-shape", "nan", "complex"],
)
@pytest.mark.parametrize(
    "argv",
    [
        ["linear", "--J", "4.7"],
        ["simulate", "--J", "4.7", "--k", "4.49", "--t-end", "1"],
        ["travelling", "--J", "4.8", "--k", "4.5"],
    ],
    ids=lambda a: a[0],
)
def test_a_law_with_unusable_landing_points_is_refused_in_one_line_naming_it(site, capsys, landing, fragment, argv):
    package = _law_plugin(site, "bad", landing)
    code, out, err = _run(capsys, argv[0], "--law", "bad", *argv[1:])
    line = _one_line(err)
    assert code == 2 and out == ""
    assert "the law 'bad'" in line and f"package {package}" in line and fragment in line and "landing_points" in line


@pytest.mark.parametrize(
    ("landing", "fragment"),
    [
        ("xi[:-1] + 1.0 + h_xi[:-1]", "shape (15,)"),
        ("xi + 1.0 + h_xi + np.nan", "not finite"),
        ("xi + 1.0 + h_xi + 0.1j", "complex"),
        ("xi + 1.0 + h_xi + np.where(np.abs(h_xi) > 0, np.inf, 0.0)", "infinite"),
        ("[1.0, [2.0]]", "no array"),
        ("(xi + 1.0 + h_xi) * (1.0 + 0j)", "complex landing points for a real bed (complex128"),
        ("__import__('sys').exit(3)", "an error (SystemExit: 3)"),
    ],
)
def test_the_api_refuses_an_unusable_law_instance_at_its_first_use(site, landing, fragment):
    from saltation.models import LawOutputError
    from saltation.simulation import simulate

    _law_plugin(site, "bad-api", landing)
    law = LAWS["bad-api"](J=4.8)
    for use in (
        lambda: lin.critical_point(law),
        lambda: travelling_ripple(law, 4.5, n_modes=16),
        lambda: simulate(law, 4.5, t_end=0.1),
        lambda: law.rhs(np.zeros(8, complex), 1.4),
    ):
        with pytest.raises(LawOutputError, match=re.escape(fragment)) as info:
            use()
        assert "the law 'bad-api' (package bad-api-law" in str(info.value) and "\n" not in str(info.value)


def test_a_good_law_is_probed_once_per_instance_not_at_every_right_hand_side():
    calls = []

    @dataclasses.dataclass(frozen=True)
    class Counted(_Declared):
        name: ClassVar[str] = "test-counted"

        def landing_points(self, xi, h_xi, profile, guess=None):
            calls.append(np.size(xi))
            return super().landing_points(xi, h_xi, profile, guess)

    def probes() -> int:  # the probe's beds have 16 takeoff points; 8 modes' right-hand side has 32
        return calls.count(16)

    law = Counted(J=4.8)
    c = np.zeros(8, complex)
    c[1] = 0.01
    law.rhs(c, 1.4)
    assert probes() == 2 and calls.count(32) == 1  # the flat bed and a small ripple, once
    for _ in range(5):
        law.rhs(c, 1.4)
    assert probes() == 2 and calls.count(32) == 6  # not again for the same instance
    law.with_flux(5.0).rhs(c, 1.4)
    assert probes() == 4  # a new instance is probed once
    # saltation's own laws are checked by this suite, not probed; a subclass of one is not built-in
    from saltation.models import NishimoriOuchi
    from saltation.models._builtin import is_builtin_law

    assert is_builtin_law(NishimoriOuchi) and all(is_builtin_law(LAWS[n]) for n in DECLARED_LAWS)
    assert not is_builtin_law(Counted) and not is_builtin_law(_Declared)


def test_the_report_sections_use_the_built_in_laws_whatever_is_installed(site):
    from saltation.models._registry import builtin_law_names
    from saltation.reproduce.sections.dynamics import dynamics_tasks
    from saltation.reproduce.sections.field import _entries, field_tasks

    def keys() -> tuple[list[str], list[str], list[str]]:
        dynamics = [getattr(t, "key", getattr(t, "name", "")) for t in dynamics_tasks(False)]
        return [e[1] for e in _entries()], [t.key for t in field_tasks(True)], dynamics

    before = keys()
    assert set(before[0]) == set(DECLARED_LAWS) == set(builtin_law_names())
    _plugin(site, "longer-hops", (EXAMPLE / "saltation_longer_hops.py").read_text(encoding="utf-8").replace(
        "class LongerHops", "class Law"))  # fmt: skip
    LAWS._discovered = False
    assert "longer-hops" in LAWS  # installed and registered, and every command takes it ...
    assert keys() == before  # ... but the report's sections do not
    assert not any("longer-hops" in key for group in before for key in group)


def test_a_reproduce_with_failed_tasks_writes_its_report_and_exits_1(tmp_path, monkeypatch, capsys):
    from saltation.reproduce import _sections

    real = _sections.section_tasks
    kept = ("sand", "speed-no-J4.8")  # (a row for the section to show; every other task of it fails)

    def failing(section, quick):
        return tuple(t if t.key in kept else dataclasses.replace(t, function=_fails) for t in real(section, quick))

    monkeypatch.setattr(_sections, "section_tasks", failing)
    out = tmp_path / "r"
    argv = ["reproduce", "--quick", "--sections", "field", "--workers", "1", "--no-progress", "--out", str(out)]
    code, _out, err = _run(capsys, *argv)
    (field,) = [s for s in _sections.SECTIONS if s.name == "field"]
    n = len(real(field, True)) - len(kept)
    assert n > 1 and code == 1 and (out / "report.md").exists()
    assert err.strip().splitlines()[-1] == (
        f"saltation: {n} tasks failed; their errors are in {out / 'report.md'} ('Points that failed' and each "
        f"section) and in the store {out}/sweeps"
    )
    assert "Traceback" not in err and "this task fails on purpose" in (out / "report.md").read_text(encoding="utf-8")


def _fails(**kwargs):
    raise RuntimeError("this task fails on purpose")
