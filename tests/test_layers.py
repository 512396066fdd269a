"""The package's layers, imports inside functions included (grimp, the graph under import-linter).

* no import cycle among the modules of saltation, imports inside functions included;
* only the study (saltation.reproduce) and the command line use the sweep engine and the
  report (the sweep engine and the report use each other's pieces too);
* the integrators import only the foundations;
* the sand presets' critical wavelength is linear theory's.
"""

from __future__ import annotations

import math

import grimp
import networkx as nx
import pytest

ORCHESTRATION = ("saltation.sweeps", "saltation.report")
ABOVE = ("saltation.reproduce", "saltation.cli", *ORCHESTRATION)


@pytest.fixture(scope="module")
def graph():
    return grimp.build_graph("saltation", include_external_packages=False, exclude_type_checking_imports=True)


def _inside(module: str, packages: tuple[str, ...]) -> bool:
    return any(module == p or module.startswith(p + ".") for p in packages)


def _cycles(graph) -> tuple[list[list[str]], list[str]]:
    """The strongly connected components of more than one module, and one closing path of each."""
    g = nx.DiGraph()
    for module in graph.modules:
        g.add_node(module)
        g.add_edges_from((module, imported) for imported in graph.find_modules_directly_imported_by(module))
    cycles = [sorted(c) for c in nx.strongly_connected_components(g) if len(c) > 1]
    found = [nx.find_cycle(g.subgraph(c)) for c in cycles]
    return cycles, [" -> ".join([*(edge[0] for edge in cycle), cycle[-1][1]]) for cycle in found]


def test_no_import_cycle_among_the_modules(graph):
    """Every import points down, inside functions too: the simulator's steady check solves the ripple from
    the simulated state with saltation._ripple, below it, and only saltation.travelling, above it, simulates
    (for a start without a guess, and the second location of a drift reversal)."""
    cycles, paths = _cycles(graph)
    assert not cycles, "import cycles:\n" + "\n".join(paths)


def test_only_the_study_and_the_command_line_use_the_sweep_engine_and_the_report(graph):
    users = {
        importer
        for package in ORCHESTRATION
        for module in {package, *graph.find_descendants(package)}
        for importer in graph.find_modules_that_directly_import(module)
        if not _inside(importer, ABOVE)
    }
    assert not users, f"modules below the study import the sweep engine or the report: {sorted(users)}"


def test_the_integrators_import_only_the_foundations(graph):
    allowed = ("saltation.integrate", "saltation.models", "saltation._fourier", "saltation._errors",
               "saltation._status", "saltation._validation", "saltation.limits", "saltation._lazy",
               "saltation._threads")  # fmt: skip
    imported = {
        m for module in {"saltation.integrate", *graph.find_descendants("saltation.integrate")}
        for m in graph.find_modules_directly_imported_by(module)
    }  # fmt: skip
    assert all(_inside(m, allowed) for m in imported), sorted(m for m in imported if not _inside(m, allowed))


def test_the_sand_presets_critical_wavelength_is_linear_theorys():
    from scipy.optimize import brentq

    from saltation._sand import NO_CRITICAL_WAVELENGTH
    from saltation.linear import critical_point
    from saltation.models import NishimoriOuchi

    # critical_point minimises the neutral flux to its own tolerance (1e-10 of k here)
    assert math.isclose(NO_CRITICAL_WAVELENGTH, critical_point(NishimoriOuchi(J=1.0)).wavelength_c, rel_tol=1e-10)
    # k_c is the first positive root of tan x = x: 2 pi / k_c to the solver's accuracy (1e-10 here).
    root = brentq(lambda x: math.sin(x) - x * math.cos(x), 4.0, 4.7, xtol=1e-14)
    assert math.isclose(NO_CRITICAL_WAVELENGTH, 2 * math.pi / root, rel_tol=1e-14)
