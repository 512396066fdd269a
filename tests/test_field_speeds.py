"""Physical units and the comparison with field ripple speeds (saltation.field)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pint
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from saltation import linear as lin
from saltation._status import Outcome
from saltation.field import FIELD_SPEEDS, FINE_SAND, SandPreset, field_comparison
from saltation.field._presets import growth_time_min, height_cm, length_cm, speed_cm_per_min, time_min, wavelength_cm
from saltation.models import LAWS, NishimoriOuchi, PhysicalParameters
from saltation.reproduce.sections.field import write_field_section

# The module's fixtures are shared by its tests: under xdist (--dist loadgroup) they run on one
# worker, so each is computed once, not once per worker.
pytestmark = pytest.mark.xdist_group("field_speeds")

positive = st.floats(1e-3, 1e3, allow_nan=False, allow_infinity=False)
velocity = st.floats(-50.0, 50.0, allow_nan=False, allow_infinity=False)


UREG = pint.UnitRegistry()
#: A few multiplications and divisions each side, and pint's conversion factors: < 10 ulp; 1e-13 is 450 ulp.
CONVERSION_RTOL = 1e-13


def _cgs(p: PhysicalParameters) -> PhysicalParameters:
    """The same sand with lengths in cm and times in min, for ``p`` in m and s (converted by pint)."""
    return PhysicalParameters(
        L0=UREG.Quantity(p.L0, "m").to("cm").magnitude,
        b=p.b,
        D=UREG.Quantity(p.D, "m**2/s").to("cm**2/min").magnitude,
        A=UREG.Quantity(p.A, "m**2").to("cm**2").magnitude,
        N=UREG.Quantity(p.N, "1/(m*s)").to("1/(cm*min)").magnitude,
    )


@settings(max_examples=40, deadline=None)
@given(L0=positive, b=positive, D=positive, v=velocity, t=positive)
def test_conversions_carry_the_dimensions_of_their_quantities(L0, b, D, v, t):
    """Each conversion transforms as its dimension says: the same sand in (m, s) and in (cm, min), the
    results converted by pint, agree; J is dimensionless; and distance = speed x time."""
    si = PhysicalParameters(L0=L0, b=b, D=D, A=1.0, N=1.0)
    cgs = _cgs(si)
    assert cgs.J == pytest.approx(si.J, rel=CONVERSION_RTOL)
    for method, x, unit_si, unit_cgs in (
        ("velocity", v, "m/s", "cm/min"),
        ("time", t, "s", "min"),
        ("growth_time", 1.0 / t, "s", "min"),
        ("length", v * t, "m", "cm"),
        ("height", t, "m", "cm"),
        ("wavelength", t, "m", "cm"),
    ):
        expected = UREG.Quantity(getattr(si, method)(x), unit_si).to(unit_cgs).magnitude
        assert getattr(cgs, method)(x) == pytest.approx(expected, rel=CONVERSION_RTOL, abs=1e-300), method
    # inverses and the relations between the units
    assert si.dimensionless_velocity(si.velocity(v)) == pytest.approx(v, rel=CONVERSION_RTOL, abs=1e-300)
    assert si.velocity(v) * si.time(t) == pytest.approx(si.length(v * t), rel=CONVERSION_RTOL, abs=1e-300)
    assert si.height(1.0) * b == pytest.approx(L0, rel=CONVERSION_RTOL)
    assert si.wavelength(2 * math.pi) == pytest.approx(L0, rel=CONVERSION_RTOL)
    assert si.growth_time(1.0 / t) == pytest.approx(si.time(t), rel=CONVERSION_RTOL)


@given(v=velocity, t=positive)
def test_speed_keeps_the_sign_of_v_and_covers_its_distance(v, t):
    c = speed_cm_per_min(v)
    assert np.sign(c) == np.sign(v)
    # cm/min x min = cm: the distance v t (units L0) in cm
    assert c * time_min(t) == pytest.approx(length_cm(v * t), rel=CONVERSION_RTOL, abs=1e-300)
    # pint: v in units of D/L0 with the preset's D [cm^2/min] and L0 [cm]
    unit = UREG.Quantity(FINE_SAND.D, "cm**2/min") / UREG.Quantity(FINE_SAND.L0, "cm")
    assert c == pytest.approx((v * unit).to("cm/min").magnitude, rel=CONVERSION_RTOL, abs=1e-300)


def test_field_conversions_against_the_preset_units():
    s = FINE_SAND
    assert length_cm(2.0) == pytest.approx(2 * s.L0)
    assert height_cm(1.0) == pytest.approx(s.L0 / s.b)
    assert time_min(1.0) == pytest.approx(s.L0**2 / s.D)
    assert growth_time_min(4.0) == pytest.approx(s.L0**2 / s.D / 4.0)
    # L0 is fitted so that the critical wavelength is the field wavelength
    k_c = lin.critical_point(NishimoriOuchi(J=5.0)).k_c
    assert wavelength_cm(k_c) == pytest.approx(FIELD_SPEEDS[0].wavelength, rel=1e-12)
    with pytest.raises(ValueError, match="k"):
        wavelength_cm(0.0)


def test_preset_values_within_documented_ranges():
    s = FINE_SAND
    for key, (lo, hi) in s.ranges.items():
        assert lo <= getattr(s, key) <= hi, key
    lo, hi = s.ranges["impact_angle"]
    assert 1 / math.tan(math.radians(hi)) <= s.b <= 1 / math.tan(math.radians(lo))
    # between the mean hop of all grains (~100 d) and the field wavelength
    assert 100 * s.grain_diameter < s.L0 < s.ripple_wavelength
    assert 0.25 < s.shear_velocity < 0.6  # m/s for a 10 m/s wind
    # the implied flux lies above onset: the flat bed of this sand is unstable
    assert s.implied_J > lin.critical_point(NishimoriOuchi(J=5.0)).J_c
    assert s.parameters().J == pytest.approx(s.implied_J, rel=1e-12)
    assert s.parameters(6.0).J == pytest.approx(6.0, rel=1e-12)
    for row in s.sensitivity().values():
        lo_u, hi_u = row["velocity_unit"]
        assert min(lo_u, hi_u) > 0


def test_preset_scalings_are_the_documented_formulas():
    s = FINE_SAND
    # Bagnold: q ~ u*^3, and u* ~ U; D ~ q; the implied J does not depend on the wind
    twice = s.with_(wind_speed=2 * s.wind_speed)
    assert twice.transport_rate == pytest.approx(8 * s.transport_rate, rel=1e-12)
    assert twice.D == pytest.approx(8 * s.D, rel=1e-12)
    assert twice.implied_J == pytest.approx(s.implied_J, rel=1e-12)
    # J = b (1 - f) tan(repose) / f
    f = s.creep_fraction
    assert s.implied_J == pytest.approx(s.b * (1 - f) * math.tan(math.radians(s.repose_angle)) / f, rel=1e-12)
    assert s.with_(creep_fraction=2 * f).D == pytest.approx(2 * s.D, rel=1e-12)
    with pytest.raises(ValueError, match="impact_angle"):
        s.with_(impact_angle=95.0)
    with pytest.raises(ValueError, match="roughness"):
        s.with_(roughness=2.0)
    assert isinstance(dataclasses.replace(s, name="x"), SandPreset)


@pytest.fixture(scope="module")
def small_comparison():
    return field_comparison(
        fluxes=(4.8, 6.0), sweep_fluxes=(6.0,), fractions=(0.01, 0.05, 0.2, 1.0), implied_flux=False
    )


@pytest.mark.slow
def test_every_law_has_speeds_with_the_sign_of_v(small_comparison):
    fc = small_comparison
    assert fc.status == Outcome.COMPLETE, fc.message
    assert {s.law.partition(":")[0] for s in fc.speeds} == set(LAWS)
    unit = UREG.Quantity(fc.sand.D, "cm**2/min") / UREG.Quantity(fc.sand.L0, "cm")  # v is in units of D/L0
    for name in LAWS:  # every law has ripples at some flux of the table
        assert any(math.isfinite(s.v) for s in fc.speeds if s.law.partition(":")[0] == name), name
    for s in fc.speeds:
        if not math.isfinite(s.v):
            assert s.message, s
            continue
        assert s.error_estimate < 1e-2  # reported in the table; the adaptive solve asks for 1e-6
        assert np.sign(s.speed) == np.sign(s.v)
        assert s.speed == pytest.approx((s.v * unit).to("cm/min").magnitude, rel=CONVERSION_RTOL)
        assert s.speed_linear == pytest.approx((s.v_linear * unit).to("cm/min").magnitude, rel=CONVERSION_RTOL)
        assert s.direction == ("downwind" if s.v > 0 else "upwind")
    d = fc.to_dict()
    assert {"sand", "observations", "speeds", "sweeps", "status", "success", "message"} <= set(d)
    assert d["status"] == "COMPLETE" and d["success"] is True
    json.dumps(d)  # plain values throughout


@pytest.mark.slow
def test_sweeps_bracket_their_reversals(small_comparison):
    swept = {(s.law, s.parameter) for s in small_comparison.sweeps}
    # every parameter of every general law is swept
    from saltation.models import law_parameters

    assert swept == {(n, k) for n in LAWS for k in law_parameters(n)}
    found = [s for s in small_comparison.sweeps if s.reversal is not None]
    assert found
    for s in found:
        values = [p.value for p in s.points]
        assert min(values) <= s.reversal <= max(values)
        v = [p.phase_velocity for p in s.points]
        i = next(i for i in range(len(v) - 1) if np.sign(v[i]) != np.sign(v[i + 1]))
        assert min(values[i], values[i + 1]) <= s.reversal <= max(values[i], values[i + 1])
        assert s.turns == ("downwind" if v[i + 1] > 0 else "upwind")


@pytest.mark.slow
def test_report_section_renders_every_law(small_comparison, tmp_path):
    from saltation.report import ReportDocument, ReportOutput
    from saltation.reproduce import SECTIONS

    names = [s.name for s in SECTIONS]
    assert "field" in names and names.index("field") > names.index("paper")
    doc = ReportDocument()
    write_field_section(small_comparison, doc, ReportOutput(tmp_path))
    text = doc.markdown()
    for name in LAWS:
        assert f"`{name}`" in text, name
    assert "cm/min" in text and "1.4" in text and "error" in text
    assert (tmp_path / "figures" / "field_speeds.png").stat().st_size > 0
    assert (tmp_path / "figures" / "field_drift.png").stat().st_size > 0
    ds = xr.open_dataset(tmp_path / "field_speeds.nc")
    assert ds.attrs["Conventions"] == "CF-1.10"
    for var in ds.data_vars.values():
        assert var.attrs["units"] and var.attrs["long_name"]
    assert int(ds.status) == int(Outcome.COMPLETE)
    assert {str(n).partition(":")[0] for n in ds.law.values} == set(LAWS)
    ds.close()
    # the quick report keeps the tables and leaves the figures to the full one
    quick_doc = ReportDocument()
    write_field_section(small_comparison, quick_doc, ReportOutput(tmp_path / "q", quick=True))
    assert "full report" in quick_doc.markdown() and not (tmp_path / "q" / "figures").exists()


def test_plot_drift_physical_axis(small_comparison):
    from saltation.reproduce.sections.field import field_figure

    fig = field_figure(small_comparison)
    try:
        labels = [c.get_ylabel() for ax in fig.axes for c in (ax, *ax.child_axes)]
        assert any("cm/min" in lab for lab in labels)
    finally:
        fig.clf()


def test_bad_arguments_name_themselves():
    with pytest.raises(ValueError, match="laws"):
        field_comparison(laws=["nonsense"])
    with pytest.raises(ValueError, match="fractions"):
        field_comparison(fractions=(0.5, 0.1))


def test_cli_drift_physical_json(capsys):
    import json

    from saltation.cli import main

    name = next(n for n, c in LAWS.items() if c.parameters)
    (key, spec) = next(iter(LAWS[name].parameters.items()))
    other = spec.default + 0.001 * (spec.max - spec.min) * (1 if spec.default < spec.max else -1)
    code = main(
        ["drift", "--law", name, "--vary", key, "--range", str(spec.default), str(other), "--J", "6", "--points",
         "2", "--modes", "16", "--no-eckhaus", "--physical", "--json"]
    )  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    phys = data["physical"]
    assert phys["units"] == "cm/min"
    for p, q in zip(data["points"], phys["points"], strict=True):
        unit = UREG.Quantity(FINE_SAND.D, "cm**2/min") / UREG.Quantity(FINE_SAND.L0, "cm")
        assert q["speed"] == pytest.approx((p["phase_velocity"] * unit).to("cm/min").magnitude, rel=CONVERSION_RTOL)
        assert np.sign(q["speed"]) == np.sign(p["phase_velocity"])


@pytest.mark.slow
def test_field_table_reversal_is_drift_reversals_with_its_error(small_comparison, tmp_path):
    """The field table's shadowing reversal at J = 6 is `drift_reversal`'s: within the stated error, the same
    error (of the angle, not of v), and the report and `saltation drift` print the same digits."""
    from saltation.report import ReportDocument, ReportOutput
    from saltation.travelling import drift_reversal

    (sweep,) = [s for s in small_comparison.sweeps if s.law == "shadowing" and s.J == 6.0]
    assert sweep.reversal is not None and sweep.reversal_error is not None
    # a shorter range and another table: the branch near the reversal is the same, so is its error
    direct = drift_reversal(
        "shadowing", "impact_angle", (90.0, 85.0), 6.0, k=sweep.k, n_points=3, max_modes=small_comparison.extra[
            "n_modes"], eckhaus=False, simulation_check=False,
    )  # fmt: skip
    assert direct.reversal_error is not None and 0 < direct.reversal_error < 1e-3
    assert abs(sweep.reversal - direct.reversal) <= direct.reversal_error
    assert sweep.reversal_error == pytest.approx(direct.reversal_error, rel=1e-3)
    assert sweep.reversal_text == direct.reversal_text
    # the printed digits stop where the error's printed digits stop (one digit, two for a leading 1)
    value_text, error_text = direct.reversal_text.split(" ± ")
    assert len(value_text.split(".")[1]) == len(error_text.split("e")[0].split(".")[1]) - int(error_text.split("e")[1])
    assert float(error_text) == pytest.approx(direct.reversal_error, rel=0.1)
    assert direct.reversal_text in direct.message
    doc = ReportDocument()
    write_field_section(small_comparison, doc, ReportOutput(tmp_path, quick=True))
    row = next(ln for ln in doc.markdown().splitlines() if ln.startswith("| `shadowing` | impact_angle | 6 |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[5] == direct.reversal_text
    # "swept 90 → X" and "ended at X" name the same end, and the end says why (the continuation's outcome)
    end = cells[3].split(" → ")[1]
    assert f"= {end} " in cells[-1] and ("end of the range" in cells[-1] or "(" in cells[-1])
