"""One answer per quantity: root finders live only where the quantity they find is owned.

Every band edge, onset and reversal has one function that computes it with its error;
a root finder anywhere else (scipy's, or a hand-written bisection) is a second way of
computing one of them. The source is read with ``ast``, nothing is imported.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "saltation"

#: scipy.optimize's scalar and vector root finders.
ROOT_FINDERS = frozenset({"brentq", "brenth", "bisect", "ridder", "newton", "root_scalar", "fsolve", "root", "toms748"})

#: Where a root finder belongs (paths relative to the package; a folder ends in "/"), and why.
ALLOWED = {
    "continuation/": "the continuation engine: its events, and the one band-edge function (_band_edges.band_edges)",
    "linear.py": "linear theory's onset (k_c where dσ/dk = 0) and the band of growing modes (σ = 0)",
    "weakly_nonlinear/_eckhaus.py": "the amplitude equation's Eckhaus fraction q_E/q0 (a number of the leading-order "
    "theory, eqs. A-15/16), the one function of that quantity",
}

#: Modules that still find one of these quantities a second way, each with what it finds. The list
#: only shrinks: a test below fails once an entry holds no root finder any more (drop it then), and
#: no module may be added to it.
PENDING = {
    "travelling/_start.py": "the start at small amplitude: a secant in a1^2 from the neutral flux with step halving, "
    "beside saltation.continuation",
}


def _allowed(rel: str) -> bool:
    return any(rel.startswith(owner) if owner.endswith("/") else rel == owner for owner in ALLOWED)


def _optimize_aliases(tree: ast.AST) -> tuple[set[str], set[str], set[str]]:
    """(names bound to root finders, names bound to scipy.optimize, names bound to scipy)."""
    finders: set[str] = set()
    modules: set[str] = set()
    scipy: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module == "scipy.optimize":
            finders |= {a.asname or a.name for a in node.names if a.name in ROOT_FINDERS}
        elif isinstance(node, ast.ImportFrom) and node.module == "scipy":
            modules |= {a.asname or a.name for a in node.names if a.name == "optimize"}
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "scipy.optimize":
                    (modules if a.asname else scipy).add(a.asname or "scipy")
                elif a.name == "scipy":
                    scipy.add(a.asname or "scipy")
    return finders, modules, scipy


def _is_midpoint(node: ast.expr) -> tuple[str, str] | None:
    """The two names of ``(a + b) / 2``, ``0.5 * (a + b)`` or ``(a + b) * 0.5``, else None."""

    def pair(e: ast.expr) -> tuple[str, str] | None:
        if isinstance(e, ast.BinOp) and isinstance(e.op, ast.Add):
            if isinstance(e.left, ast.Name) and isinstance(e.right, ast.Name):
                return e.left.id, e.right.id
        return None

    def half(e: ast.expr, op: type) -> bool:
        return isinstance(e, ast.Constant) and ((op is ast.Div and e.value == 2) or (op is ast.Mult and e.value == 0.5))

    if not isinstance(node, ast.BinOp):
        return None
    if isinstance(node.op, ast.Div) and half(node.right, ast.Div):
        return pair(node.left)
    if isinstance(node.op, ast.Mult):
        if half(node.left, ast.Mult):
            return pair(node.right)
        if half(node.right, ast.Mult):
            return pair(node.left)
    return None


def _bisection_loops(tree: ast.AST) -> list[int]:
    """Lines of loops that halve a bracket: a midpoint of two names assigned back to one of them."""
    lines = []
    for loop in ast.walk(tree):
        if not isinstance(loop, ast.While | ast.For):
            continue
        midpoints: dict[str, tuple[str, str]] = {}
        assigns = [n for n in ast.walk(loop) if isinstance(n, ast.Assign) and len(n.targets) == 1]
        for n in assigns:
            target = n.targets[0]
            ends = _is_midpoint(n.value)
            if ends and isinstance(target, ast.Name):
                if target.id in ends:  # a = (a + b) / 2
                    lines.append(loop.lineno)
                    break
                midpoints[target.id] = ends
        else:
            for n in assigns:
                target = n.targets[0]
                if isinstance(target, ast.Name) and isinstance(n.value, ast.Name) and n.value.id in midpoints:
                    if target.id in midpoints[n.value.id]:  # m = (a + b) / 2; ...; a = m
                        lines.append(loop.lineno)
                        break
    return sorted(set(lines))


def root_finders(source: str) -> list[str]:
    """``"line: what"`` for each call of a scipy root finder and each hand-written bisection loop."""
    tree = ast.parse(source)
    finders, modules, scipy = _optimize_aliases(tree)
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        if isinstance(f, ast.Name) and f.id in finders:
            found.append(f"{node.lineno}: {f.id}")
        elif isinstance(f, ast.Attribute) and f.attr in ROOT_FINDERS:
            base = f.value
            if isinstance(base, ast.Name) and base.id in modules:
                found.append(f"{node.lineno}: {base.id}.{f.attr}")
            elif (
                isinstance(base, ast.Attribute)
                and base.attr == "optimize"
                and isinstance(base.value, ast.Name)
                and base.value.id in scipy
            ):
                found.append(f"{node.lineno}: scipy.optimize.{f.attr}")
    found += [f"{line}: a bisection loop" for line in _bisection_loops(tree)]
    return found


def test_root_finders_only_in_their_owners():
    outside = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        if _allowed(rel) or rel in PENDING:
            continue
        hits = root_finders(path.read_text(encoding="utf-8"))
        if hits:
            outside[rel] = hits
    assert not outside, (
        "root finders outside the functions that own their quantities (call the owner, e.g. "
        f"continuation._band_edges.band_edges, or list a new owner in ALLOWED with its reason): {outside}"
    )


def test_every_allowed_owner_exists():
    for owner in ALLOWED:
        assert (PACKAGE / owner).exists(), owner


@pytest.mark.parametrize("rel", sorted(PENDING))
def test_a_pending_module_still_finds_a_root(rel):
    """An entry of PENDING whose root finder is gone must leave the list (it only shrinks)."""
    path = PACKAGE / rel
    assert path.exists() and root_finders(path.read_text(encoding="utf-8")), (
        f"{rel} no longer finds a root of its own: remove it from PENDING"
    )


@pytest.mark.parametrize(
    "source",
    [
        "from scipy.optimize import brentq\nx = brentq(f, 0, 1)\n",
        "from scipy.optimize import brentq as bq\nx = bq(f, 0, 1)\n",
        "from scipy import optimize\nx = optimize.root_scalar(f, bracket=(0, 1))\n",
        "import scipy.optimize as so\nx = so.fsolve(f, 0.5)\n",
        "import scipy\nx = scipy.optimize.newton(f, 0.5)\n",
        "def g(f, a, b):\n    while b - a > 1e-9:\n        m = 0.5 * (a + b)\n"
        "        if f(m) < 0:\n            a = m\n        else:\n            b = m\n    return a\n",
        "def g(f, a, b):\n    for _ in range(60):\n        if f((a + b) / 2) > 0:\n            b = (a + b) / 2\n"
        "        else:\n            a = (a + b) / 2\n    return a\n",
    ],
    ids=["brentq", "alias", "module", "module-alias", "scipy-attribute", "bisection", "bisection-in-place"],
)
def test_the_scan_finds_a_root_finder(source):
    assert root_finders(source)


def test_the_scan_fails_on_a_module_with_a_root_finder(tmp_path, monkeypatch):
    """The package scan itself fails once a module outside the owners finds a root."""
    package = tmp_path / "saltation"
    (package / "travelling").mkdir(parents=True)
    (package / "continuation").mkdir()
    (package / "continuation" / "_band_edges.py").write_text("from scipy import optimize\noptimize.brentq(f, 0, 1)\n")
    (package / "travelling" / "_edge.py").write_text("from scipy.optimize import brentq\nk = brentq(f, 4.2, 4.4)\n")
    monkeypatch.setitem(globals(), "PACKAGE", package)
    with pytest.raises(AssertionError, match=r"travelling/_edge\.py"):
        test_root_finders_only_in_their_owners()
    (package / "travelling" / "_edge.py").unlink()
    test_root_finders_only_in_their_owners()  # the owner's own call passes


def test_the_scan_passes_what_is_no_root_finder():
    clean = (
        "from scipy import optimize\nres = optimize.minimize_scalar(f)\n"
        "def newton(p):\n    return p\nz = newton(1)\n"
        "def g(x1, x2):\n    for _ in range(8):\n        x2 = 2 * x2\n    return x2\n"
    )
    assert root_finders(clean) == []
