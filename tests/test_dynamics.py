"""Long-bed dynamics: demodulation, crest counts and phase slips on synthetic beds of known form."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.collections import QuadMesh
from matplotlib.lines import Line2D

from _cf import check_cf_file
from saltation._fourier import from_grid
from saltation._status import Outcome
from saltation.cli import main
from saltation.dynamics import (
    SelectionRun,
    coarsening_exponent,
    demodulate,
    dynamics_figure,
    eckhaus_test,
    lattice_selection,
    local_measures,
    plot_crest_count,
    plot_field,
    selection_table,
    wavelength_selection,
    winding_number,
)
from saltation.dynamics._eckhaus import dynamics_options, eckhaus_memory, modes_per_wavelength_needed, sideband_norms
from saltation.dynamics._selection_plan import SAME_DYNAMICS_RTOL, law_spec, selection_cases, selection_plan
from saltation.dynamics._selection_run import classify
from saltation.figures._common import new_figure
from saltation.limits import InsufficientMemoryError
from saltation.linear import unstable_bands
from saltation.models import get_model
from saltation.reproduce.sections.dynamics import render_dynamics
from saltation.sweeps import TASKS

EPS = float(np.finfo(float).eps)
#: Carrier mode, grid and modes of the synthetic beds.
M0, N_X, N_MODES = 64, 1024, 256
K0 = 4.5
LENGTH = 2.0 * np.pi * M0 / K0


def _modulated_bed():
    """A train with known envelope, wave number and mean height, all band-limited."""
    x = np.arange(N_X) * (LENGTH / N_X)
    q = 2.0 * np.pi / LENGTH
    amplitude = 0.2 * (1.0 + 0.3 * np.cos(2 * q * x))
    eps = 0.3
    phase = M0 * q * x + eps * np.sin(3 * q * x)
    wavenumber = M0 * q + 3 * eps * q * np.cos(3 * q * x)
    mean = 0.01 + 0.05 * np.cos(q * x)
    return x, mean + amplitude * np.cos(phase), amplitude, wavenumber, mean


def test_demodulation_recovers_a_known_modulation():
    x, h, amplitude, wavenumber, mean = _modulated_bed()
    d = demodulate(from_grid(h, N_MODES), LENGTH, n_points=N_X)
    assert d.m0 == M0
    np.testing.assert_array_equal(d.x, x)
    # Bedrosian: the envelope (modes +-2) and the carrier's phase modulation (Bessel tails J_n(0.3), below
    # 1e-15 for n > 10, i.e. 30 modes from m0) do not overlap and stay inside the band (m0 +- 32), so the
    # band-pass is exact; what remains is the FFTs' round-off, ~log2(N_X) eps of the heights' scale ...
    scale = float(np.abs(h).max())
    tol = 100 * np.log2(N_X) * EPS * scale
    np.testing.assert_allclose(d.amplitude, amplitude, rtol=0, atol=tol)
    np.testing.assert_allclose(d.mean_height, mean, rtol=0, atol=tol)
    np.testing.assert_allclose(d.height, h, rtol=0, atol=tol)
    # ... and for k = Im(conj(psi) psi_x) / |psi|^2, that times the band's top wave number over A_min.
    k_top = 1.5 * K0
    np.testing.assert_allclose(d.wavenumber, wavenumber, rtol=0, atol=tol * k_top / amplitude.min())
    assert int(d.crests) == M0
    assert d.mean_wavenumber == pytest.approx(K0, rel=4 * EPS)


def _two_mode_slip(times, t_slip, j_slip, sign=1):
    """psi = e^{i m0 q x} (a + b e^{i q (x - x_s) + i pi}): the winding goes m0 -> m0 + 1 as |b| passes |a|.

    With ``a = 1 - s``, ``b = s`` and ``s = t / (2 t_slip)`` the amplitude vanishes only at
    (x_s, t_slip); its smallest value over x is |1 - 2 s|, linear in t on either side.
    """
    x = np.arange(N_X) * (LENGTH / N_X)
    q = 2.0 * np.pi / LENGTH
    xs = x[j_slip]
    snaps = []
    for t in times:
        s = np.clip(t / (2.0 * t_slip), 0.0, 1.0)
        if sign < 0:
            s = 1.0 - s
        psi = np.exp(1j * M0 * q * x) * ((1.0 - s) + s * np.exp(1j * (q * (x - xs) + np.pi)))
        snaps.append(from_grid(0.1 * psi.real, N_MODES))
    return xs, np.array(snaps)


@pytest.mark.parametrize("sign", [1, -1])
def test_a_planted_slip_is_found_where_and_when_it_happens(sign):
    dt, t_slip, j_slip = 0.5, 3.3, 300
    times = np.arange(0.0, 6.6 + dt / 2, dt)
    xs, snaps = _two_mode_slip(times, t_slip, j_slip, sign)
    lm = local_measures(times, snaps, LENGTH, m0=M0, n_points=N_X)
    before, after = (M0, M0 + 1) if sign > 0 else (M0 + 1, M0)
    assert lm.crests[0] == before and lm.crests[-1] == after
    assert np.count_nonzero(np.diff(lm.crests)) == 1
    (slip,) = lm.slips
    assert slip.sign == sign
    assert (slip.crests_before, slip.crests_after) == (before, after)
    assert slip.t_before < t_slip < slip.t_after
    # min_x A = 0.1 |1 - 2 s(t)| is exactly linear on both sides and x_s is a grid point: the lines meet at
    # t_slip up to the FFTs' round-off of A (~100 eps of 0.1) over the slope 0.1 / t_slip.
    assert slip.time == pytest.approx(t_slip, abs=1000 * EPS * t_slip)
    # The parabola through A^2 at the grid minimum is symmetric: the position is the grid point.
    assert slip.x == pytest.approx(xs, abs=1e-9 * LENGTH / N_X)
    assert slip.depth < 0.2
    assert lm.first_slip_time == slip.time


def test_no_slip_in_a_steady_modulated_train():
    _, h, *_ = _modulated_bed()
    c = from_grid(h, N_MODES)
    times = np.arange(5.0)
    lm = local_measures(times, np.repeat(c[None], times.size, axis=0), LENGTH)
    assert lm.slips == [] and np.all(lm.crests == M0)
    assert np.isnan(lm.first_slip_time)
    assert lm.status.success and "0 phase slips" in lm.message


def test_winding_number_counts_turns():
    theta = np.linspace(0.0, 2.0 * np.pi, 200, endpoint=False)
    np.testing.assert_array_equal(winding_number(np.exp(1j * np.outer([3, -2, 0], theta))), [3, -2, 0])


def test_local_measures_file_is_cf(tmp_path):
    dt, t_slip = 0.5, 3.3
    times = np.arange(0.0, 6.6 + dt / 2, dt)
    _, snaps = _two_mode_slip(times, t_slip, 200)
    lm = local_measures(times, snaps, LENGTH, m0=M0, n_points=N_X, parameters={"source_kind": "synthetic"})
    path = lm.to_netcdf(tmp_path / "measures.nc")
    ds = check_cf_file(path, "local_measures", law=False)
    assert ds.sizes == {"time": times.size, "x": N_X, "slip": 1}
    assert ds.x.attrs["axis"] == "X" and ds.time.attrs["axis"] == "T"
    np.testing.assert_array_equal(ds.crest_count.values, lm.crests)
    assert float(ds.slip_time[0]) == lm.slips[0].time
    for name in ("h", "envelope_amplitude", "local_wavenumber", "local_mean_height"):
        assert ds[name].dims == ("time", "x")


def test_kymographs_return_their_artists():
    times = np.arange(0.0, 6.75, 0.5)
    _, snaps = _two_mode_slip(times, 3.3, 200)
    lm = local_measures(times, snaps, LENGTH, m0=M0, n_points=N_X)
    _, axes = new_figure(nrows=1, ncols=4)
    for ax, field in zip(axes[0], ("h", "wavenumber", "amplitude", "mean_height"), strict=True):
        mesh = plot_field(lm, field, ax=ax)
        assert isinstance(mesh, QuadMesh) and mesh.axes is ax
        assert mesh.get_array().shape == (times.size, N_X)
    line = plot_crest_count(lm, ax=axes[0, 0])
    assert isinstance(line, Line2D)
    fig = dynamics_figure(lm, title="synthetic")
    assert len(fig.axes) >= 4


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"band": 1.5}, ValueError, "band"),
        ({"length": -1.0}, ValueError, "length"),
        ({"m0": 0}, ValueError, "m0"),
        ({"n_points": 8}, ValueError, "n_points"),
    ],
)
def test_bad_input_names_the_argument(kwargs, error, match):
    _, h, *_ = _modulated_bed()
    args = {"length": LENGTH, **kwargs}
    with pytest.raises(error, match=match):
        demodulate(from_grid(h, N_MODES), **args)


def test_real_heights_are_refused():
    with pytest.raises(TypeError, match="coefficients"):
        demodulate(np.ones(64), LENGTH)


# ------------------------------------------------------------------ Eckhaus test by simulation
J_NO = 4.70
#: The NO ripple at J = 4.70 outside the band (high side) and inside it, on 32 wavelengths.
K_OUTSIDE, K_INSIDE = 4.63, 4.45
#: The exact band at J = 4.70 as saltation.travelling.eckhaus_boundary finds it (tests/test_eckhaus.py
#: tests that function); given here so that each test does not solve 24 ripples again.
BAND_NO = (4.361621183762048, 4.528421497299491)
#: The tests integrate at the looser step tolerance 1e-3 (half the steps of the default): its error on a
#: sideband's growth is ~1e-3 |Im lambda|, 1.5 % of the 0.186 measured here, well inside the checks.
LOOSE = {"options": dynamics_options(change_tol=1e-3)}


def test_sideband_norms_sort_the_modes_by_bloch_wave_number():
    n, wavelengths = 64, 8
    c = np.zeros(n, dtype=complex)
    c[[0, 8, 16]] = 1.0  # the ripple's harmonics: no sideband
    assert np.all(sideband_norms(c, wavelengths) == 0.0)
    c[8 + 3] = 3.0  # mu_3 ...
    c[16 - 3] = 4.0  # ... and its conjugate family
    c[2 * 8 + 1] = 1.0  # mu_1
    norms = sideband_norms(c, wavelengths)
    assert norms.shape == (wavelengths // 2,)
    np.testing.assert_array_equal(norms, [1.0, 0.0, 5.0, 0.0])


def test_a_train_outside_the_band_slips_to_a_wave_number_inside_it():
    result = eckhaus_test("no", K_OUTSIDE, J=J_NO, wavelengths=32, t_end=120.0, settle_time=10.0, band=BAND_NO, **LOOSE)
    assert result.status.success and result.status.name == "SETTLED"
    assert not result.inside_band and result.slipped
    assert result.k_final_in_band and result.agrees
    assert result.crests[0] == 32 and result.crests[-1] < 32
    # Bloch's leading rate on the domain's mu_r = r k / 32 is 0.186 at r = 4: the sidebands grow from the
    # 1e-4 noise to the ripple's size in ~50 time units, and the growth measured before that agrees with it.
    assert result.bloch_growth > 0.1
    assert result.growth_error < 0.05
    # The sideband that led at the end of the fit grew at its own Bloch rate too.
    assert abs(result.dominant_growth - result.bloch_growth_dominant) < 0.05 * result.bloch_growth_dominant
    assert 20.0 < result.first_slip_time < 100.0
    data = result.to_dict()
    for key in ("slipped", "first_slip_time", "measured_growth", "bloch_growth", "k_final", "band"):
        assert key in data
    assert data["band"] == list(result.band)


def test_a_train_inside_the_band_keeps_its_crests(tmp_path):
    result = eckhaus_test(
        "no", K_INSIDE, J=J_NO, wavelengths=32, t_end=40.0, sample_interval=4.0, band=BAND_NO, **LOOSE
    )
    assert result.inside_band and not result.slipped and result.agrees
    assert np.all(result.crests == 32) and result.k_final == pytest.approx(K_INSIDE, rel=1e-12)
    # Every sideband decays: the slowest is the phase diffusion at the smallest mu (Bloch: -0.13 here).
    assert result.bloch_growth < 0 and result.measured_growth < 0
    assert np.isnan(result.growth_error) and result.to_dict()["first_slip_time"] is None
    path = result.to_netcdf(tmp_path / "eckhaus.nc")
    ds = check_cf_file(path, "eckhaus_test")
    assert ds.sizes["time"] == result.times.size and ds.sizes["slip"] == 0
    assert ds.attrs["slipped"] == 0


def test_eckhaus_test_refuses_a_wave_number_without_ripples():
    with pytest.raises(ValueError, match="k must lie in the band of growing modes"):
        eckhaus_test("no", 4.9, J=J_NO, wavelengths=8)
    with pytest.raises(ValueError, match="wavelengths"):
        eckhaus_test("no", K_INSIDE, J=J_NO, wavelengths=2)


@pytest.mark.parametrize("band", [(4.528, 4.361), (4.45, 4.45)])
def test_eckhaus_test_refuses_an_inverted_band(band):
    with pytest.raises(ValueError, match=r"band must be \(k_low, k_high\) with k_low < k_high, got \(4\."):
        eckhaus_test("no", K_INSIDE, J=J_NO, wavelengths=8, band=band)


def test_far_above_onset_the_bed_needs_more_modes_than_it_has():
    # At J = 50 the NO law's flat bed has eight bands of growing modes, up to k = 48.9: a bed of 8 modes per
    # wavelength at k = 4.5 stops at 36 and would leave the fastest bands out (refused before any work).
    model = get_model("no", 50.0)
    bands = unstable_bands(model)
    top = max(b.k_high for b in bands)
    assert len(bands) > 1 and top > 8 * 4.5
    needed = modes_per_wavelength_needed(model, 4.5)
    assert needed * 4.5 >= 1.5 * top > (needed - 1) * 4.5  # the highest kept mode clears the top band
    with pytest.raises(ValueError, match=rf"modes_per_wavelength = 8 .* needs modes_per_wavelength >= {needed}"):
        eckhaus_test(model, 4.5, wavelengths=16, t_end=50.0)
    # Near onset one band grows, well inside the default 8 modes per wavelength.
    assert modes_per_wavelength_needed(get_model("no", J_NO), K_INSIDE) <= 8


def test_the_cli_says_so_in_one_line_before_the_work(capsys):
    argv = ["eckhaus-test", "--law", "no", "--J", "50", "--k", "4.5", "--wavelengths", "16", "--t-end", "50"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--modes-per-wavelength = 8" in err[0] and "--modes-per-wavelength >= " in err[0]


def test_a_bed_that_would_not_fit_in_memory_is_refused_before_any_work():
    # 1e9 wavelengths of 8 modes: 8e9 coefficients, beyond any machine.
    with pytest.raises(InsufficientMemoryError, match="wavelengths 1000000000: the Eckhaus test"):
        eckhaus_test("no", K_INSIDE, J=J_NO, wavelengths=10**9, band=BAND_NO)
    assert eckhaus_memory(8 * 32, 21) < 1e7  # the tests' own beds: a few MB


def test_max_time_stops_the_run_and_keeps_the_samples(capsys):
    result = eckhaus_test(
        "no", K_INSIDE, J=J_NO, wavelengths=8, t_end=1e4, sample_interval=2.0, band=BAND_NO, max_time=1e-9, **LOOSE
    )
    # The wall is checked at each sample: the first one past it ends the run, far before t_end.
    assert result.status.name == "TIME_LIMIT" and not result.success
    assert result.times.size == 2 and result.t_end == pytest.approx(2.0, rel=1e-12)
    assert "max_time" in result.message
    with pytest.raises(ValueError, match="max_time"):
        eckhaus_test("no", K_INSIDE, J=J_NO, wavelengths=8, band=BAND_NO, max_time=-1.0)


@pytest.mark.parametrize(
    "args",
    [
        ["--k", "4.9"],  # no ripple there
        ["--k", "4.45", "--wavelengths", "2"],
        ["--k", "4.45", "--t-end", "-5"],
        ["--k", "4.45", "--settle", "-1"],
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(capsys, args):
    assert main(["eckhaus-test", "--law", "no", "--J", "4.7", *args, "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("saltation: error:"), err


def test_dynamics_is_a_sweep_task():
    task = TASKS["dynamics"]
    point = {"model": "no", "J": J_NO, "k": K_INSIDE, "index": (0, 0, 0)}
    point["options"] = {"wavelengths": 8, "t_end": 10.0, "sample_interval": 5.0}
    out = task.run(point)
    assert set(out) == set(task.keys)
    assert out["slipped"] == 0.0 and out["inside_band"] == 1.0 and out["k_final"] == pytest.approx(K_INSIDE)
    assert out["k_low"] < K_INSIDE < out["k_high"]


# ------------------------------------------------------------------ wavelength selection
def test_coarsening_exponent_and_the_verdicts_on_known_series():
    t = np.linspace(1.0, 100.0, 200)
    assert coarsening_exponent(t, 3.0 * t**0.5) == pytest.approx(0.5, rel=1e-12)
    length = 100.0
    # Crests that halve as t^(-1/3) keep coarsening; a count that stops is frozen, with when.
    coarsening = np.rint(length / (2.0 * t ** (1.0 / 3.0))).astype(int)
    verdict = classify(t, coarsening, length, t_formed=1.0)
    assert verdict["status"] == Outcome.COARSENING
    assert verdict["exponent"] == pytest.approx(1.0 / 3.0, rel=0.05)  # the count is rounded to integers
    frozen = np.where(t < 40.0, 60, 50)
    verdict = classify(t, frozen, length, t_formed=1.0)
    assert verdict["status"] == Outcome.FROZEN
    assert 40.0 <= verdict["t_last_change"] <= 41.0


def test_a_short_bed_from_noise_selects_a_wave_number_in_the_growing_band():
    model = get_model("no", J_NO)
    study = wavelength_selection(
        model, seeds=2, workers=1, wavelengths=16, t_end=80.0, sample_interval=4.0, band=BAND_NO, **LOOSE
    )
    assert len(study.runs) == 2 and study.status.success
    band = unstable_bands(model)[0]
    for run in study.runs:
        assert run.crests[-1] > 0 and band.k_low < run.k_final < band.k_high
        assert run.times[-1] <= 80.0 and run.t_formed == pytest.approx(10.0 / band.sigma_max)
    row = study.row()
    for key in ("law", "J", "k_fastest", "band", "k_final_mean", "k_final_spread", "verdict", "exponent"):
        assert key in row
    assert row["k_fastest"] == pytest.approx(band.k_max)
    assert row["k_final_mean"] == pytest.approx(np.mean([r.k_final for r in study.runs]))


def test_a_lattice_study_reports_in_the_continuum_units():
    study = lattice_selection(seeds=1, wavelengths=8, t_end=5.0, workers=1, band=(4.4, 4.5))
    (run,) = study.runs
    assert study.model is None and study.label.startswith("lattice split")
    assert study.J > 0 and study.k_fastest > 0 and run.times[-1] == pytest.approx(5.0, rel=0.01)


def test_the_plan_runs_each_distinct_right_hand_side_once():
    # Every law at zero strength is NO to round-off (tests/test_laws.py), so its row takes NO's runs;
    # the symmetric relation and a law at a typical value differ at the probe's amplitude and run.
    plan = selection_plan()
    assert [c.label for c in plan] == [label for label, _ in selection_cases()]
    run_themselves = {c.label for c in plan if c.runs_of is None}
    assert "no (defaults)" in run_themselves and "symmetric (defaults)" in run_themselves
    for case in plan:
        if case.model.parameters:
            assert (case.runs_of == "no (defaults)") == case.model.strength_is_zero, case.label
        assert get_model(law_spec(case.model), case.model.J) == case.model  # the spec reads back exactly
    assert SAME_DYNAMICS_RTOL < 1e-6  # far below the O(0.01) difference of two distinct laws on the probe


def test_a_shared_row_repeats_the_runs_it_names(monkeypatch):
    import saltation.dynamics._selection_plan as selection

    calls = []

    def fake(model, *, seeds, workers, label, **kwargs):
        calls.append(label)
        run = SelectionRun(
            seed=0, times=np.array([0.0, 50.0, 100.0]), crests=np.array([0, 60, 60]), length=84.0,
            k_final=2 * np.pi * 60 / 84.0, t_formed=20.0, t_last_change=50.0, exponent=np.nan,
            status=Outcome.FROZEN,
        )  # fmt: skip
        return selection.selection_study(label, model, [run], J=model.J, k_fastest=4.5, band=(4.4, 4.6))

    monkeypatch.setattr(selection, "wavelength_selection", fake)
    studies = selection_table(["no", "shadowing", "symmetric"], lattice=False, seeds=1)
    assert calls == ["no (defaults)", "symmetric (defaults)"]
    shadow = studies[1]
    assert shadow.label == "shadowing (defaults)" and shadow.model.name == "shadowing"
    assert "the runs of no (defaults)" in shadow.message and shadow.runs == studies[0].runs


def test_a_selection_run_survives_its_plain_values():
    run = SelectionRun(
        seed=3, times=np.array([0.0, 5.0]), crests=np.array([0, 12]), length=20.0, k_final=2 * np.pi * 12 / 20,
        t_formed=1.0, t_last_change=5.0, exponent=np.nan, status=Outcome.UNSETTLED, steps=7,
        evaluations=98, wall_time=0.5,
    )  # fmt: skip
    back = SelectionRun.from_dict(run.to_dict())
    assert back.status == run.status and back.steps == 7 and back.evaluations == 98
    np.testing.assert_array_equal(back.crests, run.crests)
    np.testing.assert_array_equal(back.times, run.times)


# ------------------------------------------------------------------ report section
class _Store:
    """What render_dynamics reads, from numbers given here (the section computes nothing)."""

    def __init__(self, grid, values):
        self.tasks = ("grid",)
        self._grid, self._values = grid, values
        self.keys = tuple(values)

    def grid(self, name):
        assert name == "dynamics_eckhaus"
        return self._grid

    def value(self, key):
        return self._values[key]


def test_the_report_section_renders_from_the_store(tmp_path):
    import xarray as xr

    from saltation.report import ReportDocument, ReportOutput
    from saltation.reproduce.sections.dynamics import DYNAMICS_SECTION, dynamics_tasks

    assert DYNAMICS_SECTION.name == "dynamics" and dynamics_tasks(True) == ()
    quick = _Store(None, {})
    quick.tasks = ()
    doc = ReportDocument()
    assert DYNAMICS_SECTION.render(quick, doc, ReportOutput(tmp_path)) == {}
    assert "saltation eckhaus-test" in doc.markdown()
    k = np.array([4.30, 4.45, 4.63])
    columns = {
        "slipped": [1, 0, 1], "inside_band": [0, 1, 0], "agrees": [1, 1, 1], "first_slip_time": [28, np.nan, 50],
        "bloch_growth": [0.31, -0.008, 0.186], "measured_growth": [0.30, -0.008, 0.184],
        "growth_error": [0.03, np.nan, 0.01], "k_final": [4.47, 4.45, 4.49], "k_low": [BAND_NO[0]] * 3,
        "k_high": [BAND_NO[1]] * 3,
    }  # fmt: skip
    grid = xr.Dataset({f"dynamics_{n}": (("k",), np.asarray(v, dtype=float)) for n, v in columns.items()}, {"k": k})

    def run(seed, crests):
        return SelectionRun(
            seed=seed, times=np.arange(0.0, 100.0, 10.0), crests=np.full(10, crests), length=357.0,
            k_final=2 * np.pi * crests / 357.0, t_formed=20.0, t_last_change=30.0, exponent=np.nan,
            status=Outcome.FROZEN,
        ).to_dict()  # fmt: skip

    cases = {
        "cases": [
            {"label": "no (defaults)", "spec": "no", "J": J_NO, "runs_of": None, "k_fastest": 4.5025,
             "band": list(BAND_NO)},
            {"label": "shadowing (defaults)", "spec": "shadowing", "J": J_NO, "runs_of": "no (defaults)"},
        ],
        "lattice": {"label": "lattice split", "J": 5.0, "k_fastest": 4.45, "band": [4.17, 4.49]},
    }  # fmt: skip
    seeds = {"selection-cases": cases} | {f"selection-no-seed={s}": run(s, 256 - s) for s in range(3)}
    seeds |= {f"selection-lattice-seed={s}": run(s, 250) for s in range(2)}
    seeds["modulation-shadowing"] = None
    doc = ReportDocument()
    files = render_dynamics(_Store(grid, seeds), doc, ReportOutput(tmp_path))
    text = doc.markdown()
    assert "3 of 3 wave numbers behave as the exact band" in text and "3.0 % at worst" in text
    assert "3 of 3 beds froze" in text
    # the table: NO's row, the zero-strength law on NO's runs, the lattice's row
    k = [2 * np.pi * c / 357.0 for c in (256, 255, 254)]
    no_row = f"| no (defaults) | {J_NO:.4f} | 4.5025 | [{BAND_NO[0]:.4f}, {BAND_NO[1]:.4f}] | "
    assert no_row + f"{np.mean(k):.4f} ± {np.std(k, ddof=1):.4f} |" in text
    assert f"| shadowing (defaults) (the runs of no (defaults)) | {J_NO:.4f} | 4.5025 |" in text
    assert f"| lattice split | 5.0000 | 4.4500 | [4.1700, 4.4900] | {2 * np.pi * 250 / 357:.4f} ± 0.0000 |" in text
    assert {"dynamics_eckhaus.png", "dynamics_selection.png"} <= set(files)
    assert all(p.is_file() for p in files.values())
    # the shadowing bed: its comparison table, its state and its figure, from the stored values
    t = np.arange(0.0, 50.0, 5.0)
    seeds["modulation-shadowing"] = {
        "comparison": [{"r": 1, "mu": 0.0151, "measured": 0.0123, "bloch": 0.0125, "three_mode": 0.0131}],
        "quasi_static": 0.0119, "message": "grew, then steady (variance fluctuates by 1e-3)", "times": t,
        "mean_variance": 1e-8 * np.exp(0.02 * t), "amplitude_variance": 1e-9 * np.exp(0.02 * t),
        "mu": np.array([0.0151, 0.0302]), "final_spectrum": np.array([2e-7, 3e-9]),
    }  # fmt: skip
    doc = ReportDocument()
    files = render_dynamics(_Store(grid, seeds), doc, ReportOutput(tmp_path))
    text = doc.markdown()
    assert "| 1 | 0.0151 | 0.0123 | 0.0125 | 0.0131 |" in text and "State reached: steady" in text
    assert files["dynamics_modulation.png"].is_file()


def test_a_batch_of_beds_gets_each_beds_own_right_hand_side():
    # Ten seeds as one (batch, modes) state: the landing sums run bed by bed (on threads), each exactly
    # as it would alone, so a batched integration is the single runs side by side.
    from saltation.simulation._run import initial_coefficients

    model = get_model("no", J_NO)
    n, modes = 32, 256
    length = n * 2 * np.pi / K_INSIDE
    beds = np.array([initial_coefficients("noise", modes, n, 0.05, seed=s) for s in range(4)])
    together = model.nonlinear_remainder(beds, length)
    np.testing.assert_array_equal(together, [model.nonlinear_remainder(c, length) for c in beds])
