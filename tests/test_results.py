"""One status convention and to_dict/to_dataset on every result class (small instances, seeded)."""

from __future__ import annotations

import json
import math
import re

import pytest

from saltation import Outcome
from saltation.cli import main
from saltation.lattice import lattice_critical_point, run_lattice
from saltation.limits import TOL_MIN
from saltation.linear import critical_point, linear_stability, unstable_bands
from saltation.models import check_law, get_law, get_model
from saltation.planform import simulate_planform, transverse_stability
from saltation.simulation import Resolution, simulate
from saltation.sweeps import SweepGrid, run_sweep
from saltation.travelling import (
    DriftPoint,
    DriftResult,
    EckhausEdges,
    bloch_stability,
    continue_branch,
    travelling_ripple,
)
from saltation.weakly_nonlinear import (
    eckhaus_printed,
    eckhaus_rederived,
    ginzburg_landau,
    mean_mode_feedback,
    mean_mode_sidebands,
    ripple_interactions,
    ripple_prediction,
    series,
)


def _ripple():
    return travelling_ripple(get_model("no", 4.8), 4.5, n_modes=12)


def _drift_result():
    point = DriftPoint(value=0.1, a1=0.2, phase_velocity=-0.5, linear_phase_velocity=-0.4, k_fastest=4.5)
    return DriftResult(
        law="slope-ejection",
        parameter="alpha",
        J=4.8,
        k=4.5,
        reversal=None,
        reversal_simulation=None,
        linear_reversal=0.3,
        points=(point, point),
        status=Outcome.NO_REVERSAL,
        message="",
        law_parameters={"alpha": 0.1},
    )


def _sweep(tmp_path_factory):
    grid = SweepGrid(models=("no",), J=(4.7,), band_fractions=(0.5,))
    return run_sweep(grid, tmp_path_factory.mktemp("sweep"), workers=1, progress=False)


BUILDERS = {
    "SimulationResult": lambda _t: simulate(get_model("no", 4.8), 4.5, t_end=0.5, resolution=Resolution(n_modes=8)),
    "TravellingRipple": lambda _t: _ripple(),
    "BlochStability": lambda _t: bloch_stability(_ripple(), n_mu=4, refine=False),
    "Branch": lambda _t: continue_branch(
        get_model("no", 4.7), start=4.45, stop=4.5, n_points=3, n_modes=12, stability=True, n_mu=4
    ),
    "DriftPoint": lambda _t: _drift_result().points[0],
    "DriftResult": lambda _t: _drift_result(),
    "EckhausEdges": lambda _t: EckhausEdges(4.4, 4.6),
    "PlanformResult": lambda _t: simulate_planform(
        get_model("no", 4.8), (2.8, 2.0), (16, 4), seed=1, t_end=0.5, measure_defects=False
    ),
    "TransverseStability": lambda _t: transverse_stability(_ripple(), n_mu=4, n_ell=3),
    "LatticeResult": lambda _t: run_lattice(64, L0=10.5, b=2.0, q=0.1, D=0.8, steps=40, seed=1),
    "LatticeCriticalPoint": lambda _t: lattice_critical_point(L0=10.5, b=2.0, D=0.8),
    "CriticalPoint": lambda _t: critical_point(get_law("slope-ejection", 1.0, alpha=0.2)),
    "LinearStability": lambda _t: linear_stability(get_model("no", 4.7)),
    "UnstableBand": lambda _t: unstable_bands(get_model("no", 4.7))[0],
    "WeaklyNonlinearPrediction": lambda _t: ripple_prediction(get_model("no", 4.7), 4.49),
    "RippleInteractions": lambda _t: ripple_interactions(get_model("no", 4.7), 4.49),
    "LawCheck": lambda _t: check_law(get_law("slope-ejection", 4.8, alpha=0.1)),
    "SweepResult": _sweep,
    "EckhausPrinted": lambda _t: eckhaus_printed("no"),
    "EckhausRederived": lambda _t: eckhaus_rederived(get_law("shadowing", 4.8, impact_angle=70.0)),
    "GinzburgLandau": lambda _t: ginzburg_landau("no"),
    "MeanModeFeedback": lambda _t: mean_mode_feedback(get_model("no", 4.6033), 4.4934),
    "MeanModeSidebands": lambda _t: mean_mode_sidebands(get_model("no", 4.7), 4.4934, 16),
    "WeaklyNonlinearSeries": lambda _t: series("no"),
    # results that are no success: status, success and message must agree there too
    "TravellingRipple/UNRESOLVED": lambda _t: travelling_ripple(get_model("no", 4.8), 4.5, tol=TOL_MIN, max_modes=64),
    "WeaklyNonlinearPrediction/OUTSIDE_EXPANSION": lambda _t: ripple_prediction(get_model("no", 100.0), 4.49),
    "SimulationResult/FLAT": lambda _t: simulate(get_model("no", 4.0), 4.5, resolution=Resolution(n_modes=8)),
}

#: Words that say a computation did not deliver: never in the message of a successful result.
FAILURE_WORDS = re.compile(
    r"(?-i:\bNOT\b)|not resolved|unresolved|(?<!\b0 )failed|did not converge|diverged|outside the range", re.IGNORECASE
)


def _same(a, b) -> bool:
    """Equality of plain values with NaN equal to NaN."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return a == b


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    # every builder is deterministic or seeded (seed=1)
    return {name: build(tmp_path_factory) for name, build in BUILDERS.items()}


def test_every_outcome_carries_its_message_and_success():
    values = [int(member) for member in Outcome]
    assert len(values) == len(set(values)) == len(Outcome.__members__)  # no value aliases another name
    for member in Outcome:
        assert isinstance(member, int) and isinstance(member.message, str) and member.message
        assert isinstance(member.success, bool) and str(member) == member.name
    assert next(iter(Outcome)) is Outcome.COMPUTED and Outcome.COMPUTED.success
    assert not Outcome.INTERRUPTED.success and Outcome.STEADY.success and not Outcome.NOT_STEADY.success


def test_files_name_every_outcome_they_can_hold():
    """A file stores the member's int; its flag attributes list every member, so a reader decodes by name."""
    attrs = Outcome.flag_attributes("outcome")
    meanings = attrs["flag_meanings"].split()
    assert len(meanings) == len(attrs["flag_values"]) == len(Outcome)
    for value, meaning in zip(attrs["flag_values"], meanings, strict=True):
        assert Outcome(int(value)) is Outcome[meaning.upper()]
    # The values are part of the file format: these stay what files written before hold.
    assert (Outcome.COMPUTED, Outcome.T_END, Outcome.CONVERGED, Outcome.REACHED_LIMIT, Outcome.STABLE) == (
        0, 10, 30, 40, 50,
    )  # fmt: skip


def _public_arguments() -> set[str]:
    """Every parameter of every public function and class of the package (and of the option classes)."""
    import dataclasses
    import importlib
    import inspect

    import saltation

    names: set[str] = set()
    for package in ["saltation", *(f"saltation.{m}" for m in saltation._SUBMODULES)]:
        module = importlib.import_module(package)
        for attr in getattr(module, "__all__", []):
            obj = getattr(module, attr)
            if dataclasses.is_dataclass(obj):
                names |= {f.name for f in dataclasses.fields(obj)}
            if callable(obj):
                try:
                    names |= set(inspect.signature(obj).parameters)
                except (TypeError, ValueError):
                    pass
    return names


def test_outcome_messages_name_arguments_of_the_api():
    import re

    named = {name for member in Outcome for name in re.findall(r"`(\w+)`", member.message)}
    assert {"t_end", "n_modes", "max_modes", "tol", "n_points"} <= named
    assert named <= _public_arguments(), named - _public_arguments()


def test_the_command_line_says_an_argument_as_its_option():
    import click

    from saltation.cli import app
    from saltation.cli._common import cli_text

    simulate = app.get_command(click.Context(app), "simulate")
    text = cli_text(Outcome.MAX_STEPS.message, simulate)
    assert text == "reached the step limit max_steps (API) before --t-end: raise --dt-max or max_steps (API)"
    branch = app.get_command(click.Context(app), "branch")
    assert cli_text(Outcome.STEP_TOO_SMALL.message, branch).endswith("(--modes)")
    assert cli_text("no argument named here", branch) == "no argument named here"


@pytest.mark.parametrize("name", sorted(BUILDERS))
def test_result_status_message_dict_and_dataset(results, name):
    result = results[name]
    assert isinstance(result.status, Outcome), name
    message = result.message or result.status.message  # an empty message defaults to the status's
    assert isinstance(result.message, str) and message, name
    d = result.to_dict()
    assert d["status"] == result.status.name and d["message"] == message
    text = json.dumps(d)  # JSON-serialisable: no numpy scalar, array or enum left
    assert _same(json.loads(text), d), name
    ds = result.to_dataset()
    assert ds.attrs["Conventions"].startswith("CF-")
    assert len(ds.variables) > 0
    for var in ds.variables:
        attrs = ds[var].attrs
        assert attrs.get("long_name"), f"{name}: {var} has no long_name"
        if ds[var].dtype.kind not in "USO":  # CF gives text variables no units
            assert "units" in attrs, f"{name}: {var} has no units"


@pytest.mark.parametrize("name", sorted(BUILDERS))
def test_status_success_and_message_agree(results, name):
    """Every result class: success is the status's, in to_dict too, and a success never says it failed."""
    result = results[name]
    d = result.to_dict()
    assert d["success"] is result.status.success, name
    if hasattr(result, "success"):
        assert bool(result.success) is result.status.success, name
    if result.status.success:
        assert not FAILURE_WORDS.search(d["message"]), f"{name}: {result.status.name} but {d['message']!r}"
    else:
        assert d["message"] != result.status.__class__(0).message, name  # a failure says what went wrong


def test_the_failing_builders_fail(results):
    """The builders of failing results do fail (the invariant test could not pass vacuously)."""
    assert results["TravellingRipple/UNRESOLVED"].status == Outcome.UNRESOLVED
    assert results["TravellingRipple/UNRESOLVED"].converged  # Newton did converge
    assert "NOT resolved" in results["TravellingRipple/UNRESOLVED"].message
    assert results["WeaklyNonlinearPrediction/OUTSIDE_EXPANSION"].status.name == "OUTSIDE_EXPANSION"
    assert results["SimulationResult/FLAT"].status == Outcome.FLAT


def test_an_empty_message_defaults_to_the_status_message(results):
    drift = results["DriftResult"]  # built with message=""
    assert drift.message == Outcome.NO_REVERSAL.message
    assert "`value_range`" in drift.message  # actionable: names the argument to change


def test_results_with_a_law_carry_its_parameters(results):
    assert results["CriticalPoint"].to_dict()["law_parameters"] == {"alpha": 0.2}
    assert results["DriftResult"].to_dict()["law_parameters"] == {"alpha": 0.1}
    for name in ("TravellingRipple", "SimulationResult", "Branch", "LinearStability", "WeaklyNonlinearPrediction"):
        d = results[name].to_dict()
        assert d["model"] == "no" and d["law_parameters"] == {}, name


def test_travelling_json_carries_the_law_and_its_param_values(capsys):
    crit = critical_point(get_law("slope-ejection", 1.0, alpha=0.15))
    J = repr(1.05 * crit.J_c)
    args = ["travelling", "--law", "slope-ejection", "--param", "alpha=0.15", "--J", J, "--k", repr(crit.k_c)]
    assert main([*args, "--modes", "12", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["model"] == "slope-ejection" and data["law_parameters"] == {"alpha": 0.15}
    assert data["status"] == "CONVERGED" and data["stability"]["status"] in ("STABLE", "UNSTABLE")
    assert data["run"]["modes"] == 12


@pytest.mark.parametrize(
    "command",
    [
        ["linear", "--J", "{J}"],
        ["theory", "--J", "{J}", "--k", "{k}"],
        ["simulate", "--J", "{J}", "--k", "{k}", "--modes", "8", "--t-end", "0.2"],
    ],
    ids=lambda c: c[0],
)
def test_every_law_command_json_carries_the_param_values(command, capsys):
    crit = critical_point(get_law("slope-ejection", 1.0, alpha=-0.2))
    args = [a.format(J=repr(1.05 * crit.J_c), k=repr(crit.k_c)) for a in command]
    assert main([*args, "--law", "slope-ejection", "--param", "alpha=-0.2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["model"] == "slope-ejection" and data["law_parameters"] == {"alpha": -0.2}


def test_outcome_is_the_one_status_enumeration_of_the_package():
    import enum
    import importlib
    import pkgutil

    import saltation

    found = set()
    for info in pkgutil.walk_packages(saltation.__path__, "saltation."):
        if ".cli" in info.name or info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for obj in vars(module).values():
            if isinstance(obj, type) and issubclass(obj, enum.Enum) and obj.__module__.startswith("saltation"):
                found.add(obj)
    assert Outcome in found  # the scan sees the package's enums (it could not pass vacuously)
    assert found == {Outcome}, sorted(f"{c.__module__}.{c.__name__}" for c in found - {Outcome})
