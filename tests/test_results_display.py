"""Results read well: short reprs, an HTML table in notebooks, status enums that print their names,
and a to_dataset() on every result of a solver."""

from __future__ import annotations

import pytest
import xarray as xr

from saltation import get_model
from saltation.simulation import SimulationStatus, simulate
from saltation.travelling import BranchStatus, NewtonStatus, bloch_stability, continue_branch, travelling_ripple


@pytest.fixture(scope="module")
def results():
    model = get_model("no", 4.8)
    run = simulate(model, 4.5, n_modes=64, t_end=1.0)
    ripple = travelling_ripple(model, 4.5, n_modes=12)
    return {
        "simulation": run,
        "ripple": ripple,
        "bloch": bloch_stability(ripple, n_mu=6),
        "branch": continue_branch(model, parameter="k", n_points=4, n_modes=10),
    }


@pytest.mark.parametrize("enum", [SimulationStatus, NewtonStatus, BranchStatus])
def test_status_enums_print_their_names(enum):
    for member in enum:
        assert str(member) == member.name and f"{member}" == member.name


@pytest.mark.parametrize("name", ["simulation", "ripple", "bloch", "branch"])
def test_reprs_are_short_and_datasets_exist(results, name):
    result = results[name]
    text = repr(result)
    assert len(text) < 300 and "\n" not in text and "array(" not in text
    assert isinstance(result.to_dataset(), xr.Dataset)
    if name != "branch":
        html = result._repr_html_()
        assert html.startswith("<table>") and "</table>" in html
