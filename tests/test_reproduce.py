"""``saltation reproduce --quick``: dataset, figures and report, looked at, not only written."""

from __future__ import annotations

import re

import matplotlib.image as mpimg
import numpy as np
import pytest
import xarray as xr

from _cf import check_cf_file
from saltation.cli import main
from saltation.figures import figure6, jk_diagram, paper_figures
from saltation.figures._paper import PAPER_FIGURES, theory_series
from saltation.reproduce import deviation_orders, find_paper, printed_expansions, reproduce
from saltation.reproduce._printed import PAPER_ENV, PAPER_NAME
from saltation.reproduce._report import FIGURE_CAPTIONS, fmt, fmt_dev

STEMS = (*PAPER_FIGURES, "fig6_a11", "stability_jk")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduction")
    status = main(["reproduce", "--quick", "--out", str(out), "--workers", "2", "--no-progress"])
    assert status == 0
    with xr.open_dataset(out / "reproduction.nc", engine="h5netcdf") as ds:
        data = ds.load()
    with xr.open_dataset(out / "eckhaus.nc", engine="h5netcdf") as ds:
        eck = ds.load()
    return out, data, eck


def test_files_are_cf_with_real_coordinates(run):
    out, _, _ = run
    ds = check_cf_file(out / "reproduction.nc", "reproduction")
    eck = check_cf_file(out / "eckhaus.nc", "reproduction")
    # J and the position in the band are the dimensions; the wave number is the coordinate along them
    assert ds.simulate_a1.dims == ("model", "J", "band_fraction")
    assert ds.wavenumber.dims == ("model", "J", "band_fraction") and ds.wavenumber.attrs["scale"] == "1/L0"
    line = ds.simulate_a1.sel(model="no", J=4.8)
    np.testing.assert_array_equal(line.wavenumber, ds.wavenumber.sel(model="no", J=4.8))
    assert ds.simulate_converged.dtype == np.int8
    assert ((ds.simulate_converged.cf == "converged") == (ds.simulate_converged == 1)).all()
    assert ds.attrs["J_c_no"] > 4.6 and ds.attrs["quick"] == 1 and "--quick" in ds.attrs["history"]
    assert eck.eckhaus_k_low.dims == ("model", "J")


@pytest.fixture(scope="module")
def series():
    return theory_series(("no", "symmetric"))


def test_cli_writes_dataset_figures_and_report(run, capsys):
    out, ds, _ = run
    for stem in STEMS:
        for suffix in ("png", "pdf"):
            assert (out / "figures" / f"{stem}.{suffix}").stat().st_size > 1000
    assert (out / "report.md").is_file() and (out / "report.html").is_file()
    assert dict(ds.sizes) == {"model": 2, "J": 2, "band_fraction": 3}
    assert (ds.status == 1).all(), ds.error.values
    assert ds.attrs["saltation_version"] and ds.attrs["quick"] == 1
    for prefix in ("linear", "theory", "travelling", "simulate", "series"):
        assert f"{prefix}_phase_velocity" in ds


def test_simulation_reaches_the_travelling_ripple(run):
    """Two independent methods: time integration from a sinusoid and Newton for the travelling wave."""
    _, ds, _ = run
    assert (ds.simulate_converged == 1).all()
    np.testing.assert_allclose(ds.simulate_a1, ds.travelling_a1, rtol=2e-5)
    np.testing.assert_allclose(ds.simulate_phase_velocity, ds.travelling_phase_velocity, rtol=0, atol=2e-5)
    for key in ("r2", "r3"):
        np.testing.assert_allclose(ds[f"simulate_{key}"], ds[f"travelling_{key}"], rtol=2e-5)
    for key in ("theta2", "theta3"):
        d = np.angle(np.exp(1j * (ds[f"simulate_{key}"] - ds[f"travelling_{key}"])))
        assert np.abs(d).max() < 2e-5
    # the mean height is conserved exactly by the scheme [KBH Sec. V]
    assert np.abs(ds.simulate_mean_height).max() < 1e-12


def test_theory_is_close_near_onset_and_deviates_more_at_larger_J(run):
    _, ds, _ = run
    orders = deviation_orders(ds)
    for m in ("no", "symmetric"):
        for key in ("a1", "r2", "theta2"):
            dev = orders[m][key]["deviation"]
            assert dev[1] > dev[0] > 0, (m, key, dev)
            assert orders[m][key]["slope"] > 0.4
        rel = np.abs(ds.simulate_a1 - ds.series_a1).sel(model=m, J=4.65) / ds.simulate_a1.sel(model=m, J=4.65)
        assert float(rel.max()) < 0.1


def test_figure_files_open(run):
    out, _, _ = run
    for stem in STEMS:
        img = mpimg.imread(out / "figures" / f"{stem}.png")
        assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 600
        assert img.std() > 0.01  # not a blank canvas
        assert (out / "figures" / f"{stem}.pdf").read_bytes()[:5] == b"%PDF-"


def test_paper_figures_have_the_expected_axes_and_series(run, series):
    _, ds, eck = run
    figs = paper_figures(ds, series=series)
    assert set(figs) == set(PAPER_FIGURES)
    ylabels = {
        "fig2_amplitude": "εM",
        "fig3_phase_velocity": "phase velocity",
        "fig4a_r2": "M₂/M²",
        "fig4b_r3": "M₃/M³",
        "fig5a_theta2": "θ₂/π",
        "fig5b_theta3": "θ₃/π",
    }
    for stem, fig in figs.items():
        axes = fig.axes
        assert len(axes) == 2
        for ax, title in zip(axes, ("Nishimori–Ouchi", "symmetric"), strict=True):
            assert ax.get_xlabel().startswith("wave number k")
            assert ylabels[stem] in ax.get_ylabel()
            assert ax.get_title().startswith(title)
            lines = ax.get_lines()
            # per J: simulation and travelling points; one theory curve per J, or one for all
            # when the expansion does not depend on J (R2, R3, theta2, theta3 in k - k_c = eps q)
            theory = [ln for ln in lines if "theory" in str(ln.get_label())]
            n_theory = 1 if stem in ("fig4a_r2", "fig4b_r3", "fig5a_theta2", "fig5b_theta3") else ds.sizes["J"]
            assert len(lines) == 2 * ds.sizes["J"] + n_theory
            assert len(theory) == n_theory and all(ln.get_xdata().size == 200 for ln in theory)
            pts = [ln for ln in lines if ln.get_label().endswith("simulation")]
            assert all(ln.get_xdata().size == ds.sizes["band_fraction"] for ln in pts)
    # the points drawn are the dataset's
    ax = figs["fig2_amplitude"].axes[0]
    sim = next(ln for ln in ax.get_lines() if ln.get_label() == "J = 4.65  simulation")
    np.testing.assert_array_equal(sim.get_ydata(), ds.simulate_a1.sel(model="no", J=4.65))
    np.testing.assert_array_equal(sim.get_xdata(), ds.wavenumber.sel(model="no", J=4.65))
    f6 = figure6(("no", "symmetric"))
    for ax in f6.axes:
        labels = [ln.get_label() for ln in ax.get_lines()]
        assert labels[:2] == ["left side of (A-11)", "right side of (A-11)"]
        assert ax.get_xlabel() == "X = Re Z"
    jk = jk_diagram(ds, eck)
    for ax in jk.axes:
        labels = [ln.get_label() for ln in ax.get_lines()]
        assert "neutral curve σ = 0" in labels and "Eckhaus, exact (Bloch)" in labels
        assert "Eckhaus, weakly nonlinear (rederived)" in labels
        assert ax.get_ylabel() == "flux J"


def _md_table(text: str, heading: str) -> list[list[str]]:
    block = text.split(heading + "\n", 1)[1].strip().split("\n\n", 1)[0]
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in block.splitlines()]
    return [rows[0], *rows[2:]]


def test_report_numbers_are_the_datasets(run):
    out, ds, eck = run
    md = (out / "report.md").read_text(encoding="utf-8")
    for model, label in (("no", "Nishimori–Ouchi"), ("symmetric", "symmetric")):
        table = _md_table(md, f"### {label}: εM = a₁, v_ph")
        header, rows = table[0], table[1:]
        assert header[:5] == ["J", "k", "q", "εM = a₁ sim", "εM = a₁ tw"]
        assert len(rows) == ds.sizes["J"] * ds.sizes["band_fraction"]
        for row in rows:
            J = float(row[0])
            n = int(np.argmin(np.abs(ds.wavenumber.sel(model=model, J=J).values - float(row[1]))))
            p = ds.sel(model=model, J=J).isel(band_fraction=n)
            cells = dict(zip(header, row, strict=True))
            assert cells["k"] == fmt(p.wavenumber)
            assert cells["εM = a₁ sim"] == fmt(p.simulate_a1)
            assert cells["εM = a₁ tw"] == fmt(p.travelling_a1)
            assert cells["εM = a₁ wnl"] == fmt(p.series_a1)
            assert cells["v_ph sim"] == fmt(p.simulate_phase_velocity)
            assert float(cells["v_ph sim"]) == pytest.approx(float(p.simulate_phase_velocity), rel=1e-5)
    orders = deviation_orders(ds)
    dev = _md_table(md, "### Nishimori–Ouchi")
    row = next(r for r in dev[1:] if r[0] == "θ₂")
    # deviations and their slopes to three digits: their own error is larger than the values'
    assert row[-2] == fmt_dev(orders["no"]["theta2"]["slope"])
    eckhaus = md.split("## Stability diagram and Eckhaus boundaries", 1)[1].split("\n## ", 1)[0]
    for m in ("no", "symmetric"):
        for J in (4.65, 4.8):
            p = eck.sel(model=m, J=J)
            assert f"| {fmt(J)} |" in eckhaus and fmt(p.eckhaus_k_low) in eckhaus and fmt(p.eckhaus_k_high) in eckhaus


def test_html_report_is_standalone(run):
    out, _, _ = run
    page = (out / "report.html").read_text(encoding="utf-8")
    images = re.findall(r'<img alt="([^"]+)" src="([^"]{0,30})', page)
    assert sorted(name for name, _ in images) == sorted(FIGURE_CAPTIONS[stem][0] for stem in STEMS)
    assert all(src.startswith("data:image/png;base64,") for _, src in images)
    assert "<table>" in page and "Errata" in page


def test_html_report_has_contents_captions_and_errata_tables(run):
    out, _, _ = run
    page = (out / "report.html").read_text(encoding="utf-8")
    toc = page.split('<nav class="toc"', 1)[1].split("</nav>", 1)[0]
    anchors = re.findall(r'href="#([^"]+)"', toc)
    assert len(anchors) >= 10 and all(f'id="{a}"' in page for a in anchors)
    assert "Errata" in toc and "Figures" in toc
    # the paper's captions under its figures (from the paper, or the copy shipped with the package)
    captions = re.findall(r"<figcaption>(.*?)</figcaption>", page, re.DOTALL)
    assert len(captions) == len(STEMS)
    assert any("The steady state amplitude ε M vs. k for five different values of J" in c for c in captions)
    # the errata as HTML tables, not Markdown in a <pre>
    errata = page.split('id="errata"', 1)[1]
    assert "<pre" not in page and errata.count("<table>") >= 4 and "| eq. |" not in errata
    assert "<td>k_c</td>" in errata and '<td class="num">4.493409</td>' in errata


def test_rerun_skips_every_finished_point(run):
    out, ds, _ = run
    again = reproduce(out, quick=True, workers=1, progress=False, figures=False)
    for s in again.sweeps:
        assert s.counts.done == 0 and s.counts.skipped == s.counts.total
    # identical but for the wall times and the time stamp of the history
    a, b = again.dataset.drop_vars("elapsed"), ds.drop_vars("elapsed")
    assert a.attrs.pop("history") != "" and b.attrs.pop("history") != ""
    xr.testing.assert_identical(a, b)


#: Section IV of the paper as printed (eqs. 38-42 and 49-53, typos included): test data for the
#: parser, so the test does not depend on where the paper's source lies on this machine.
PAPER_EXCERPT = r"""
$$  M^2 = (0.25946 - 0.59719 q^2) - (0.87725 - 2.10774 q^2) \, \epsilon q
      + O(\epsilon^2) \eqno (38)$$
We then find the phase velocity,
$$  v_{ph} = \omega / k = -1 + 4.4934 \epsilon q + (1.877 - 4.320 q^2) \epsilon^2
           - (3.439 - 10.128 q^2) \epsilon^3 q + O(\epsilon^4),
\eqno (39)$$
and the group velocity,
$$  v_{gr} = d\omega / dk = 19.1907 + 13.4802 \epsilon q +
    (18.241 - 40.984 q^2) \epsilon^2 - (43.198 - 107.23 q^2) \epsilon^3 q
    + O(\epsilon^4),\eqno (40)$$
from (33).
  The equation (34)
for $M_2$ and $\theta_2$
gives
$$  M_2 / M^2
=0.908115 + 0.50118 \epsilon q, \nonumber \\$$
$$  \theta_2 / \pi =
0.22916 - 0.36189 \epsilon q,\eqno (41)$$
and from (35)
we find
$$  M_3 / M^3
=1.52273 + 1.89385 \epsilon q, \nonumber \\$$
$$  \theta_3 / \pi =
0.4309 - 0.6024 \epsilon q \eqno (42)$$


$$  M^2 = (0.0289975 - 0.066743 q^2) - (0.003966 - 0.0190315 q^2) \, \epsilon q
      + O(\epsilon^2).\eqno (49)$$
The phase velocity is more negative than before, as we found from the
linear stability analysis,
$$  v_{ph} = -5.6033 + 4.4934 \epsilon q - (1.506 - 1.16475 q^2) \epsilon^2
           - (0.197 - 1.853 q^2) \epsilon^3 q + O(\epsilon^4), \eqno (50)$$
and likewise the group velocity,
$$  v_{gr} = 14.5874 + 13.4802 \epsilon q - (2.569 - 4.612 q^2) \epsilon^2
           - (8.152 - 19.799 q^2) \epsilon^3 q + O(\epsilon^4). \eqno (51)$$
For a given amplitude, however, the harmonics are stronger than before:
we find
$$  M_2 / M^2
=1.41691 + 0.213856 \epsilon q, \nonumber \\$$
$$  \theta_2 / \pi =
x0.4443 - 0.2027 \epsilon q,\eqno (52)$$
and
$$  M_3 / M^3 =
2.89266 + 1.57014 \epsilon q, \nonumber \\$$
$$  \theta_3 / \pi =
-0.1426 - 0.3952 \epsilon q. \eqno (53)$$
"""


@pytest.fixture
def paper_tree(tmp_path):
    """A directory tree holding shared/paper/<name> with the excerpt, as a checkout would."""
    path = tmp_path / "shared" / "paper" / PAPER_NAME
    path.parent.mkdir(parents=True)
    path.write_text(PAPER_EXCERPT, encoding="utf-8")
    (tmp_path / "work").mkdir()
    return tmp_path


def test_paper_is_found_beside_a_checkout_and_by_environment(paper_tree, tmp_path_factory, monkeypatch):
    monkeypatch.delenv(PAPER_ENV, raising=False)
    found = find_paper(paper_tree / "work")
    assert found is not None and found.samefile(paper_tree / "shared" / "paper" / PAPER_NAME)
    elsewhere = tmp_path_factory.mktemp("elsewhere")
    assert find_paper(elsewhere) is None
    monkeypatch.setenv(PAPER_ENV, str(found))
    assert find_paper(elsewhere) == found
    monkeypatch.setenv(PAPER_ENV, str(elsewhere / "missing.tex"))
    with pytest.raises(ValueError, match=PAPER_ENV):
        find_paper(elsewhere)


def test_printed_expansions_are_read_from_the_paper(series, paper_tree):
    printed = printed_expansions(find_paper(paper_tree / "work"))
    no = printed["no"]
    assert no["amplitude_squared"](0.0, 0.0) == pytest.approx(0.25946)
    assert no["phase_velocity"](0.1, 1.0) == pytest.approx(
        -1 + 0.44934 + (1.877 - 4.320) * 0.01 - (3.439 - 10.128) * 1e-3
    )
    # the program's expansions reproduce the printed ones (eq. 38 to its printed digits)
    s = series["no"]
    for eps, q in ((0.1, 0.3), (0.2, -0.5)):
        assert s.amplitude_squared(eps, q) == pytest.approx(no["amplitude_squared"](eps, q), abs=2e-5)
        assert s.r2(eps, q) == pytest.approx(no["r2"](eps, q), abs=2e-5)
    # eq. (52) is printed with a stray "x" before 0.4443: reported, not guessed
    bad = printed["symmetric"]["theta2_over_pi"]
    assert bad.expression is None and "x0" in bad.error and np.isnan(bad(0.1, 0.1))


def test_cli_rejects_bad_options(capsys, tmp_path):
    assert main(["reproduce", "--workers", "0"]) == 2
    assert "workers" in capsys.readouterr().err
    assert main(["reproduce", "--out", str(tmp_path / "o"), "--paper", str(tmp_path / "none.tex")]) == 2
    err = capsys.readouterr().err
    assert "--paper must name the paper's TeX file" in err and len(err.strip().splitlines()) == 1
