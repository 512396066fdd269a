"""Results read well: short reprs, an HTML table in notebooks, status enums that print their names,
and a to_dataset() on every result of a solver."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from saltation import get_model
from saltation._status import Outcome
from saltation.simulation import Resolution, simulate
from saltation.travelling import bloch_stability, continue_branch, travelling_ripple


@pytest.fixture(scope="module")
def results():
    model = get_model("no", 4.8)
    run = simulate(model, 4.5, t_end=1.0, resolution=Resolution(n_modes=64))
    ripple = travelling_ripple(model, 4.5, n_modes=12)
    return {
        "simulation": run,
        "ripple": ripple,
        "bloch": bloch_stability(ripple, n_mu=6),
        "branch": continue_branch(model, parameter="k", n_points=4, n_modes=10),
    }


@pytest.mark.parametrize("enum", [Outcome, Outcome, Outcome])
def test_a_status_read_back_from_its_cf_flags_is_the_member_written(enum):
    """Files hold a status as an integer with CF flag_values / flag_meanings: decoding by that table
    gives back every member, and the codes are distinct (files store them, code compares with ints)."""
    attrs = enum.flag_attributes("status")
    table = dict(zip(np.asarray(attrs["flag_values"]).tolist(), attrs["flag_meanings"].split(), strict=True))
    assert len(table) == len(enum)
    for member in enum:
        assert enum[table[int(member)].upper()] is member
        assert member.message  # every member says what it means


@pytest.mark.parametrize("name", ["simulation", "ripple", "bloch", "branch"])
def test_a_result_shows_its_status_by_name_in_its_dict_repr_and_file(results, name):
    result = results[name]
    status = result.status
    enum = type(status)
    d = result.to_dict()
    assert enum[d["status"]] is status and d["success"] == status.success  # JSON: the name, not a number
    var = result.to_dataset()["status"]
    table = dict(zip(np.asarray(var.attrs["flag_values"]).tolist(), var.attrs["flag_meanings"].split(), strict=True))
    assert enum[table[int(var.values)].upper()] is status  # a file: the integer and its flag table
    if name != "bloch":  # the Bloch result's repr gives the verdict in words ("stable: ...")
        assert status.name in repr(result)


@pytest.mark.parametrize("name", ["simulation", "ripple", "bloch", "branch"])
def test_reprs_are_short_and_datasets_exist(results, name):
    result = results[name]
    text = repr(result)
    assert len(text) < 300 and "\n" not in text and "array(" not in text
    assert isinstance(result.to_dataset(), xr.Dataset)
    if name != "branch":
        html = result._repr_html_()
        assert html.startswith("<table>") and "</table>" in html
