"""Saltation laws as plug-ins: the entry-point group, a law package installed beside saltation, declarations."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

import saltation.linear as lin
from saltation.cli import main
from saltation.models import (
    BUILTIN_LAWS,
    ENTRY_POINT_GROUP,
    LAW_PARTS,
    LAWS,
    LandingCoefficients,
    SaltationLaw,
    check_law,
)
from saltation.travelling import travelling_ripple

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "plugin_law"


def test_the_package_declares_its_own_laws_in_the_entry_point_group():
    table = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    declared = table["project"]["entry-points"][ENTRY_POINT_GROUP]
    assert declared == BUILTIN_LAWS  # the stand-in for a tree without metadata is the same table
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
    assert set(BUILTIN_LAWS) < set(table)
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
    assert all(name in err for name in BUILTIN_LAWS)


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
    assert set(json.loads(proc.stdout)) == set(BUILTIN_LAWS)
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
