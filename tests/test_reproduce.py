"""``saltation reproduce --quick``: dataset, figures and report, looked at, not only written."""

from __future__ import annotations

import html
import os
import re

import matplotlib.image as mpimg
import numpy as np
import pytest
import xarray as xr

from _cf import check_cf_file
from saltation.cli import main
from saltation.figures import FIGURE_CAPTIONS, figure6, jk_diagram, paper_figures
from saltation.figures._paper import CURVE_POINTS, PAPER_FIGURES, theory_series
from saltation.reproduce import (
    deviation_orders,
    find_paper,
    printed_expansions,
    printed_values,
    read_paper,
    reproduce,
    write_report,
)
from saltation.reproduce._printed import PAPER_ENV, PAPER_NAME
from saltation.reproduce._report import fmt, fmt_dev
from saltation.weakly_nonlinear import appendix_constants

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
            # CURVE_POINTS wave numbers, and the edges of every J's existence band that fall among them
            sizes = [ln.get_xdata().size for ln in theory]
            assert len(theory) == n_theory and all(CURVE_POINTS <= n <= CURVE_POINTS + 2 * ds.sizes["J"] for n in sizes)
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
        assert ax.get_xlabel().startswith("X = Re Z")
    jk = jk_diagram(ds, eck)
    for ax in jk.axes:
        labels = [ln.get_label() for ln in ax.get_lines()]
        assert "neutral curve σ = 0" in labels and "Eckhaus, exact (Bloch)" in labels
        assert "Eckhaus, weakly nonlinear (rederived)" in labels
        assert ax.get_ylabel().startswith("flux J")


def _md_table(text: str, heading: str) -> list[list[str]]:
    """The first table under ``heading`` (paragraphs before it skipped): header and rows."""
    lines: list[str] = []
    for line in text.split(heading + "\n", 1)[1].splitlines():
        if line.startswith("|"):
            lines.append(line)
        elif lines or line.startswith("#"):
            break
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in lines]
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
    assert sorted(name for name, _ in images) == sorted(FIGURE_CAPTIONS[stem].label for stem in STEMS)
    assert all(src.startswith("data:image/png;base64,") for _, src in images)
    assert "<table>" in page and "Errata" in page


def test_html_report_has_contents_captions_and_errata_tables(run):
    out, _, _ = run
    page = (out / "report.html").read_text(encoding="utf-8")
    toc = page.split('<nav class="toc"', 1)[1].split("</nav>", 1)[0]
    anchors = re.findall(r'href="#([^"]+)"', toc)
    assert len(anchors) >= 10 and all(f'id="{a}"' in page for a in anchors)
    assert "Errata" in toc and "Figures" in toc
    # each figure's own caption under it: the paper's figure it redraws, what the points and curves are
    captions = re.findall(r"<figcaption>(.*?)</figcaption>", page, re.DOTALL)
    assert len(captions) == len(STEMS)
    for stem in STEMS:
        c = FIGURE_CAPTIONS[stem]
        (mine,) = [x for x in captions if x.startswith(f"<strong>{c.label}.</strong>")]
        assert c.text in html.unescape(mine)
        assert (f"Figure {c.paper_figure} of the paper" in c.text) == (c.paper_figure is not None)
        assert "Points:" in c.text or "No points" in c.text or "not a figure of the paper" in c.text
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


def _tex_of_printed_values() -> str:
    """A TeX file holding the packaged expansions as the paper sets them (``$$ ... \\eqno (n)$$``), no prose.

    Test data for the parser that does not depend on where the paper's source lies:
    two quantities of one equation number share it as the paper does (the first
    block unnumbered).
    """
    blocks = []
    for exps in printed_values().expansions.values():
        by_equation: dict[int, list] = {}
        for e in exps.values():
            by_equation.setdefault(e.equation, []).append(e)
        for number, group in by_equation.items():
            for e in group[:-1]:
                blocks.append(f"$$  {e.lhs} =\n{e.tex}, \\nonumber \\\\$$")
            blocks.append(f"$$  {group[-1].lhs} = {group[-1].tex}. \\eqno ({number})$$")
    return "\nand\n".join(blocks) + "\n"


@pytest.fixture
def paper_tree(tmp_path):
    """A directory tree holding shared/paper/<name> with the expansions, as a checkout would."""
    path = tmp_path / "shared" / "paper" / PAPER_NAME
    path.parent.mkdir(parents=True)
    path.write_text(_tex_of_printed_values(), encoding="utf-8")
    (tmp_path / "work").mkdir()
    return tmp_path


def test_paper_is_found_only_where_named(paper_tree, tmp_path_factory, monkeypatch):
    monkeypatch.delenv(PAPER_ENV, raising=False)
    # nothing is searched by default: not the working directory, not the package's tree
    monkeypatch.chdir(paper_tree / "work")
    assert find_paper() is None
    found = find_paper(paper_tree / "work")  # a folder handed in explicitly is searched
    assert found is not None and found.samefile(paper_tree / "shared" / "paper" / PAPER_NAME)
    elsewhere = tmp_path_factory.mktemp("elsewhere")
    assert find_paper(elsewhere) is None
    monkeypatch.setenv(PAPER_ENV, str(found))
    assert find_paper() == found
    monkeypatch.setenv(PAPER_ENV, str(elsewhere / "missing.tex"))
    with pytest.raises(ValueError, match=PAPER_ENV):
        find_paper()


def test_printed_expansions_are_read_from_a_tex_source(series, paper_tree):
    printed = printed_expansions(paper_tree / "shared" / "paper" / PAPER_NAME)
    shipped = printed_values().expansions
    for model, exps in shipped.items():
        assert set(printed[model]) == set(exps)
        for name, e in exps.items():
            p = printed[model][name]
            assert (p.equation, p.lhs, p.tex) == (e.equation, e.lhs, e.tex)
            if p.expression is not None:
                for eps, q in ((0.1, 0.3), (0.2, -0.5), (0.0, 1.0)):
                    assert p(eps, q) == pytest.approx(e(eps, q), rel=1e-12, abs=1e-14)
    # eq. (52) is printed with a stray "x" before 0.4443: the parser reports it, it does not guess
    bad = printed["symmetric"]["theta2_over_pi"]
    assert bad.expression is None and "x0" in bad.error and np.isnan(bad(0.1, 0.1))
    assert [name for exps in printed.values() for name, p in exps.items() if p.expression is None] == ["theta2_over_pi"]
    # the program's expansions reproduce the printed ones (eqs. 38 and 41 to their printed digits)
    s, no = series["no"], shipped["no"]
    for eps, q in ((0.1, 0.3), (0.2, -0.5)):
        assert s.amplitude_squared(eps, q) == pytest.approx(no["amplitude_squared"](eps, q), abs=2e-5)
        assert s.r2(eps, q) == pytest.approx(no["r2"](eps, q), abs=2e-5)


def test_a_file_without_printed_expansions_is_refused(tmp_path, rng):
    empty = tmp_path / "empty.tex"
    empty.write_bytes(b"")
    noise = tmp_path / "noise.tex"
    noise.write_bytes(rng.integers(0, 256, 4096, dtype=np.uint8).tobytes())
    for bad in (empty, noise):
        with pytest.raises(ValueError, match="none was found"):
            read_paper(bad)
        with pytest.raises(ValueError, match=r"^paper must name"):
            reproduce(tmp_path / "never", quick=True, workers=1, progress=False, paper=bad)
    assert not (tmp_path / "never").exists()


def test_report_carries_the_printed_values_and_the_printed_eckhaus_bands(run):
    out, _, _ = run
    md = (out / "report.md").read_text(encoding="utf-8")
    pv = printed_values()
    # the printed columns, filled from the package data (eq. 52 read with its misprint's reading)
    for label in ("Nishimori–Ouchi", "symmetric"):
        table = _md_table(md, f"### {label}: M₂/M², θ₂")
        assert "θ₂ printed" in table[0]
        col = table[0].index("θ₂ printed")
        assert all(row[col] != "—" for row in table[1:])
    printed = md.split("## Printed expansions", 1)[1].split("\n## ", 1)[0]
    assert pv.provenance.sha256[:12] in printed and "x0.4443" in printed
    assert printed.count("| Nishimori–Ouchi | (") == 8 and printed.count("| symmetric | (") == 8
    numbers = [ln for ln in printed.split("### Other printed numbers", 1)[1].splitlines() if ln.startswith("|")]
    assert len(numbers) - 2 == len(pv.numbers) and all(f"| {n.printed} |" in printed for n in pv.numbers)
    # the Appendix's band as printed, k_c ± f ε q0, for both relations beside the others
    eckhaus = md.split("## Stability diagram and Eckhaus boundaries", 1)[1].split("\n## ", 1)[0]
    for model, label in (("no", "Nishimori–Ouchi"), ("symmetric", "symmetric")):
        table = _md_table(eckhaus, f"### {label}")
        header = table[0]
        assert header[3:] == [
            "printed low", "printed high", "(A-13) low", "(A-13) high",
            "rederived low", "rederived high", "exact low", "exact high",
        ]  # fmt: skip
        c = appendix_constants(model)
        f = pv.value("stable_fraction", model)
        for row in table[1:]:
            half = f * np.sqrt(float(row[0]) - c.J_c) * c.q0
            assert row[3:5] == [fmt(c.k_c - half), fmt(c.k_c + half)]
        assert f"printed {pv.number('stable_fraction', model).printed} (Sec. IV, A-1" in eckhaus
    # the symmetric gives no band; the printed one is there all the same
    sym = _md_table(eckhaus, "### symmetric")
    assert all(row[5] == "—" and row[3] != "—" for row in sym[1:])


def test_report_reads_the_expansions_from_a_named_tex_source(run, paper_tree, tmp_path, monkeypatch):
    _, ds, eck = run
    monkeypatch.delenv(PAPER_ENV, raising=False)
    tex = paper_tree / "shared" / "paper" / PAPER_NAME
    files = write_report(ds, tmp_path / "report", eckhaus=eck, paper=tex)
    md = files["report.md"].read_text(encoding="utf-8")
    printed = md.split("## Printed expansions", 1)[1].split("\n## ", 1)[0]
    assert f"read from {PAPER_NAME}" in printed and "does not parse" in printed
    # the misprinted coefficient is not guessed: its printed column is empty, the others are filled
    table = _md_table(md, "### symmetric: M₂/M², θ₂")
    col = table[0].index("θ₂ printed")
    assert all(row[col] == "—" for row in table[1:])
    assert all(row[table[0].index("M₂/M² printed")] != "—" for row in table[1:])
    assert os.environ.get(PAPER_ENV) is None


def test_cli_rejects_bad_options(capsys, tmp_path):
    assert main(["reproduce", "--workers", "0"]) == 2
    assert "workers" in capsys.readouterr().err
    assert main(["reproduce", "--out", str(tmp_path / "o"), "--paper", str(tmp_path / "none.tex")]) == 2
    err = capsys.readouterr().err
    assert "--paper must name the paper's TeX file" in err and len(err.strip().splitlines()) == 1
    # a file that is not the paper (empty, or random bytes) is bad input, refused before any work
    empty = tmp_path / "empty.tex"
    empty.write_bytes(b"")
    noise = tmp_path / "noise.bin"
    noise.write_bytes(bytes(range(256)) * 16)
    for bad in (empty, noise):
        assert main(["reproduce", "--quick", "--out", str(tmp_path / "o"), "--paper", str(bad)]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "--paper must name the paper's TeX source" in err
        assert "none was found" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
