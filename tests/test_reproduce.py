"""``saltation reproduce --quick``: datasets, figures and report, looked at, not only written.

Every test here reads the suite's one quick run (the session fixture ``reproduction`` of
conftest.py) and checks the report's sections against what their tasks stored.
"""

from __future__ import annotations

import html
import itertools
import os
import re
import shutil
import time

import matplotlib.image as mpimg
import numpy as np
import pytest
import xarray as xr

from _cf import check_cf_file
from saltation.cli import main
from saltation.figures import figure6, paper_figures
from saltation.figures._captions import FIGURE_CAPTIONS
from saltation.figures._paper import CURVE_POINTS, PAPER_FIGURES, jk_diagram
from saltation.report import fmt, fmt_dev
from saltation.reproduce import SECTIONS, find_paper, printed_values, read_paper, reproduce, select_sections
from saltation.reproduce._printed import PAPER_ENV, PAPER_NAME, printed_expansions
from saltation.reproduce._report import write_report
from saltation.reproduce.sections.paper import MODELS, deviation_orders, series_from
from saltation.weakly_nonlinear import appendix_constants

STEMS = (*PAPER_FIGURES, "fig6_a11", "stability_jk")
#: Every test of this module reads the suite's one quick run: one xdist worker runs them all.
pytestmark = pytest.mark.xdist_group("reproduce")


@pytest.fixture
def run(reproduction):
    return reproduction.out, reproduction.ds, reproduction.eckhaus


@pytest.fixture
def series(reproduction):
    """The weakly nonlinear expansions as the study stored them."""
    store = reproduction.store("paper")
    return {m: series_from(store.value(f"series-{m}")) for m in MODELS}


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


def test_paper_figures_have_the_expected_axes_and_series(run, series, reproduction):
    _, ds, eck = run
    store = reproduction.store("paper")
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
    f6 = figure6(MODELS, sides={m: store.value(f"a11-{m}") for m in MODELS})
    for ax in f6.axes:
        labels = [ln.get_label() for ln in ax.get_lines()]
        assert labels[:2] == ["left side of (A-11)", "right side of (A-11)"]
        assert ax.get_xlabel().startswith("X = Re Z")
    jk = jk_diagram(ds, eck, curves={m: store.value(f"jk-{m}") for m in MODELS})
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


def _section(md: str, heading: str) -> str:
    """The text of the level-2 section ``heading`` of the report."""
    return md.split(f"## {heading}", 1)[1].split("\n## ", 1)[0]


def test_report_numbers_are_the_stored_points(run, reproduction):
    out, ds, _ = run
    md = (out / "report.md").read_text(encoding="utf-8")
    store = reproduction.store("paper")
    points = store.grid("points")  # what the workers stored, not the dataset the renderer wrote
    series = {m: store.value(f"series-{m}") for m in MODELS}
    for i, (model, label) in enumerate((("no", "Nishimori–Ouchi"), ("symmetric", "symmetric"))):
        table = _md_table(md, f"### {label}: εM = a₁, v_ph")
        header, rows = table[0], table[1:]
        assert header[:5] == ["J", "k", "q", "εM = a₁ sim", "εM = a₁ tw"]
        assert len(rows) == points.sizes["J"] * points.sizes["band_fraction"]
        for row in rows:
            j = list(np.asarray(points.J)).index(float(row[0]))
            n = int(np.argmin(np.abs(points.wavenumber.sel(model=model).values[j] - float(row[1]))))
            p = points.sel(model=model).isel(J=j, band_fraction=n)
            cells = dict(zip(header, row, strict=True))
            assert cells["k"] == fmt(p.wavenumber)
            assert cells["q"] == fmt(series[model]["q"][j][n])
            assert cells["εM = a₁ sim"] == fmt(p.simulate_a1)
            assert cells["εM = a₁ tw"] == fmt(p.travelling_a1)
            assert cells["εM = a₁ wnl"] == fmt(series[model]["values"]["a1"][j][n])
            assert cells["v_ph sim"] == fmt(p.simulate_phase_velocity)
            assert float(cells["v_ph sim"]) == pytest.approx(float(p.simulate_phase_velocity), rel=1e-5)
            # and the dataset written beside the report holds the same numbers
            assert float(ds.simulate_a1.sel(model=model).values[j, n]) == float(p.simulate_a1)
        assert _md_table(md, "## Critical points")[1 + i] == [
            label, fmt(series[model]["critical"]["k_c"]), fmt(series[model]["critical"]["J_c"])
        ]  # fmt: skip
    orders = deviation_orders(ds)
    dev = _md_table(md, "### Nishimori–Ouchi")
    row = next(r for r in dev[1:] if r[0] == "θ₂")
    # deviations and their slopes to three digits: their own error is larger than the values'
    assert row[-2] == fmt_dev(orders["no"]["theta2"]["slope"])


def test_eckhaus_tables_are_the_stored_bands(run, reproduction):
    out, _, _ = run
    md = (out / "report.md").read_text(encoding="utf-8")
    store = reproduction.store("paper")
    exact = store.grid("eckhaus")
    eckhaus = _section(md, "Stability diagram and Eckhaus boundaries")
    for m, label in (("no", "Nishimori–Ouchi"), ("symmetric", "symmetric")):
        theory = store.value(f"eckhaus-theory-{m}")
        table = _md_table(eckhaus, f"### {label}")
        assert len(table) - 1 == len(theory["rows"]) == exact.sizes["J"]
        for row, t in zip(table[1:], theory["rows"], strict=True):
            assert row[0] == fmt(t["J"])
            assert row[1:3] == [fmt(v) for v in t["unstable"]]
            assert row[5:9] == [fmt(v) for v in (*t["a13"], *t["rederived"])]
            p = exact.sel(model=m, J=t["J"]).isel(band_fraction=0)
            assert row[9:] == [fmt(p.eckhaus_k_low), fmt(p.eckhaus_k_high)]
        assert f"rederived {fmt(theory['rederived_stable_fraction'])}." in eckhaus


def test_field_section_is_the_stored_tasks(run, reproduction):
    out, _, _ = run
    md = (out / "report.md").read_text(encoding="utf-8")
    store = reproduction.store("field")
    text = _section(md, "Drift in physical units: the laws beside the field speeds")
    table = _table_with(text, "| law | J | v [D/L0] |")
    rows = {(r[0], r[1]): r for r in table[1:]}
    speeds = [store.value(k) for k in store.keys if k.startswith("speed-")]
    assert speeds and all(v is not None for v in speeds)
    shown = [v for v in speeds if (f"`{v['law']}`", fmt(v["J"])) in rows]
    assert len(shown) == len(rows) >= 6  # every row of the table is a stored task (twins are not repeated)
    for v in shown:
        row = rows[(f"`{v['law']}`", fmt(v["J"]))]
        assert row[2] == fmt(v["v"], abs(v["v"]) * v["error_estimate"]) and row[4] == fmt(v["v_linear"])
        assert row[6] == f"{v['speed']:+.3g}" and row[8] == fmt(v["wavelength"], digits=3)
    no = store.value("reversal-no")
    if no["reversal"] is not None:
        assert "`no` at its defaults turns" in text and f"J = {fmt(no['reversal'])}" in text
    sweeps = [store.value(k) for k in store.keys if k.startswith("sweep-")]
    done = [v["sweep"] for v in sweeps if v["sweep"] is not None]
    reversal_table = _table_with(text, "| law | parameter | J | swept |")
    assert len(reversal_table) - 1 == len(done)
    for row, sw in zip(reversal_table[1:], done, strict=True):
        assert row[:3] == [f"`{sw['law']}`", sw["parameter"], fmt(sw["J"])]
        assert row[5] == ("—" if sw["reversal"] is None else sw["reversal_text"])
    ds = check_cf_file(out / "field_speeds.nc", "field_speeds", law=False)  # one dataset of every law
    assert float(ds.v.sel(law="no", J=no_J(speeds))) == next(v["v"] for v in speeds if v["law"] == "no")


def _table_with(text: str, header: str) -> list[list[str]]:
    """The table of ``text`` whose header line starts with ``header``: header and rows."""
    lines = text.split("\n" + header, 1)[1].splitlines()
    body = [header + lines[0]] + [ln for ln in itertools.takewhile(lambda ln: ln.startswith("|"), lines[1:])]
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in body]
    return [rows[0], *rows[2:]]


def no_J(speeds):
    """The first flux of the Nishimori–Ouchi rows."""
    return next(v["J"] for v in speeds if v["law"] == "no")


def test_quick_report_names_the_commands_of_the_2d_and_lattice_sections(run):
    out, _, _ = run
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "Not computed in a --quick run" in _section(md, "Ripples in two dimensions")
    assert "`saltation reproduce` without `--quick`" in _section(md, "Lattice model")
    assert not (out / "sweeps" / "planform").exists() and not (out / "sweeps" / "lattice").exists()


def test_run_table_is_true(reproduction):
    md = (reproduction.out / "report.md").read_text(encoding="utf-8")
    table = _md_table(md, "## Run")
    stages = {row[0]: row for row in table[1:]}
    total = float(stages["total (the command's wall time)"][1])
    # the command, timed from outside: the table's total is its wall time (within the listing it prints after)
    assert total == pytest.approx(reproduction.wall, abs=0.5 + 0.02 * reproduction.wall)
    parts = [float(r[1]) for name, r in stages.items() if not r[2] and not name.startswith("total")]
    assert sum(parts) == pytest.approx(total, abs=0.05 * total + 0.05)
    for section in select_sections(None):  # the default run: the sections not on request
        assert f"render: {section.name}" in stages and f"compute: {section.name}" in stages
    paper = stages["compute: paper"]
    assert paper[4].startswith(f"{len(SECTIONS[0].tasks(True)) - 2 + 4 * 3 + 4} done, 0 failed")


def test_listing_names_every_file_written(reproduction):
    out = reproduction.out
    lines = reproduction.stdout.splitlines()
    named = {line.removeprefix("wrote ") for line in lines if line.startswith("wrote ")}
    for name in ("reproduction.nc", "eckhaus.nc", "field_speeds.nc", "report.md", "report.html"):
        assert str(out / name) in named
    (figures,) = [line for line in lines if line.startswith("figures in ")]
    on_disk = sorted(p.name for p in (out / "figures").iterdir() if not p.name.startswith("."))
    assert sorted(figures.split(": ", 1)[1].split(", ")) == on_disk and len(on_disk) == 2 * len(STEMS)
    # and one summary line per section on stderr
    for section in select_sections(None):
        assert re.search(rf"^{section.name}: \d+ tasks: \d+ done, 0 failed", reproduction.stderr, re.M)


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


def _without_timings(md: str) -> str:
    """The report without what differs between runs: the date, the task counts and the Run table."""
    head, rest = md.split("## Run", 1)
    rest = rest.split("\n## ", 1)[1]
    lines = [ln for ln in head.splitlines() if not re.match(r"^(saltation \S+, written|\w+: \d+ tasks:)", ln)]
    return "\n".join(lines) + "\n## " + rest


def test_rerun_computes_nothing_and_gives_the_same_report(reproduction, tmp_path, capsys):
    out = tmp_path / "again"
    shutil.copytree(reproduction.out, out)  # the shared folder stays as the other tests read it
    before = (out / "report.md").read_text(encoding="utf-8")
    figures = {p.name: p.stat().st_mtime_ns for p in (out / "figures").iterdir()}
    start = time.perf_counter()
    assert main(["reproduce", "--quick", "--out", str(out), "--workers", "2", "--no-progress"]) == 0
    wall = time.perf_counter() - start
    err = capsys.readouterr().err
    for section in select_sections(None):
        assert re.search(rf"^{section.name}: \d+ tasks: 0 done, 0 failed, \d+ skipped", err, re.M), err
    # no figure drawn again, the same report apart from the run's timings
    assert {p.name: p.stat().st_mtime_ns for p in (out / "figures").iterdir()} == figures
    assert _without_timings((out / "report.md").read_text(encoding="utf-8")) == _without_timings(before)
    again = xr.open_dataset(out / "reproduction.nc", engine="h5netcdf").load()
    a, b = again.drop_vars("elapsed"), reproduction.ds.drop_vars("elapsed")
    assert a.attrs.pop("history") != "" and b.attrs.pop("history") != ""
    xr.testing.assert_identical(a, b)
    # nothing computed, nothing drawn: the rerun is quick (5 s on an idle 2-core machine; a loaded one gets slack)
    assert wall < 30


def test_sections_picks_a_subset_and_refuses_unknown_names(reproduction, tmp_path, capsys):
    out = tmp_path / "paper-only"
    shutil.copytree(reproduction.out, out)
    assert main(["reproduce", "--quick", "--out", str(out), "--sections", "field,paper", "--no-progress"]) == 0
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "## Critical points" in md and "## Drift in physical units" in md
    assert "## Ripples in two dimensions" not in md and "## Lattice model" not in md
    # the report's order, not the option's
    assert md.index("## Critical points") < md.index("## Drift in physical units")
    capsys.readouterr()
    assert main(["reproduce", "--quick", "--out", str(tmp_path / "x"), "--sections", "paper,dunes"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "--sections" in line and "paper, planform, field, lattice" in line and "'paper,dunes'" in line
    assert not (tmp_path / "x").exists()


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
    found = paper_tree / "shared" / "paper" / PAPER_NAME
    elsewhere = tmp_path_factory.mktemp("elsewhere")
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
    # the Nishimori–Ouchi does give one, re-evaluated to the printed fraction's digits
    no = _md_table(eckhaus, "### Nishimori–Ouchi")
    assert all(row[5] != "—" and row[6] != "—" for row in no[1:])
    printed_no = pv.number("stable_fraction", "no")
    found = re.search(r"Nishimori–Ouchi: stable fraction q_E/q0 — .*?\(A-13\) re-evaluated ([0-9.]+)", eckhaus)
    assert found, "the (A-13) re-evaluation of the Nishimori–Ouchi band is missing"
    digits = len(printed_no.printed.split(".")[1])
    assert round(float(found.group(1)), digits) == float(printed_no.printed)


def test_report_has_the_shipped_errata_and_printed_values(run, monkeypatch):
    out, _, _ = run
    md = (out / "report.md").read_text(encoding="utf-8")
    errata = md.split("## Errata", 1)[1]
    assert "| eq. | quantity | printed | program | agrees |" in errata and "not available" not in md
    printed = _section(md, "Printed expansions")
    if os.environ.get(PAPER_ENV) is None:
        assert "shipped with saltation" in printed
    assert printed.count("| Nishimori–Ouchi | (") == 8 and "### Other printed numbers" in printed
    # the printed values are in the comparison tables, and the printed Eckhaus band of both relations
    assert "εM = a₁ printed" in md
    assert _section(md, "Stability diagram and Eckhaus boundaries").count("| printed low | printed high |") == 2
    page = (out / "report.html").read_text(encoding="utf-8")
    assert html.escape(FIGURE_CAPTIONS["fig2_amplitude"].text.split(":")[0]) in page


def test_report_reads_the_expansions_from_a_named_tex_source(run, paper_tree, tmp_path, monkeypatch):
    monkeypatch.delenv(PAPER_ENV, raising=False)
    tex = paper_tree / "shared" / "paper" / PAPER_NAME
    out = run[0]
    files = write_report(out, paper=tex, target=tmp_path / "report", figures=False)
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
