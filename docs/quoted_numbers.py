"""The numbers the documentation quotes about results, computed by the program.

Each entry of :data:`QUANTITIES` computes one quoted number with its error estimate;
``python docs/quoted_numbers.py`` writes them, formatted, to ``docs/_numbers.json``, which the
Sphinx configuration turns into MyST substitutions (``{{ eckhaus_exact_no_461 }}`` in a
page). ``tests/test_docs_numbers.py`` computes them again and fails where the stored
text differs from the computation by more than the error and the printed rounding.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: The file the docs' substitutions are read from.
NUMBERS_FILE = HERE / "_numbers.json"


def _eckhaus_half_width(model: str, J: float) -> tuple[float, float]:
    """The exact (Bloch) stable half-width at ``J`` in units of the existence band's ``q0 sqrt(J - J_c)``."""
    from saltation import critical_point, get_model
    from saltation.travelling import eckhaus_boundary
    from saltation.weakly_nonlinear import eckhaus_rederived

    edges = eckhaus_boundary(get_model(model, J))
    unit = eckhaus_rederived(model).q0 * math.sqrt(J - critical_point(model).J_c)
    half = (edges.k_high - edges.k_low) / 2.0
    return half / unit, (edges.k_low_error + edges.k_high_error) / 2.0 / unit


def _rederived_fraction(model: str) -> tuple[float, float]:
    """The amplitude equation's stable fraction q_E/q0, to the tolerance of its bisection."""
    from saltation.weakly_nonlinear import eckhaus_rederived

    r = eckhaus_rederived(model)
    return r.stable_fraction, 1e-9


def _printed_fraction(model: str) -> tuple[str, None]:
    """The paper's printed stable fraction, from the package's data file (text, as printed)."""
    from saltation.reproduce import printed_values

    return printed_values().number("stable_fraction", model).printed, None


#: name -> (what computes it, significant digits the docs show). The value's own error is far
#: smaller than the shown digits' rounding for all of these; the check allows both.
QUANTITIES: dict[str, tuple[Callable[[], tuple[float | str, float | None]], int]] = {
    "eckhaus_exact_no_461": (lambda: _eckhaus_half_width("no", 4.61), 4),
    "eckhaus_exact_no_462": (lambda: _eckhaus_half_width("no", 4.62), 4),
    "eckhaus_exact_symmetric_461": (lambda: _eckhaus_half_width("symmetric", 4.61), 4),
    "eckhaus_exact_symmetric_462": (lambda: _eckhaus_half_width("symmetric", 4.62), 4),
    "eckhaus_rederived_no": (lambda: _rederived_fraction("no"), 4),
    "eckhaus_rederived_symmetric": (lambda: _rederived_fraction("symmetric"), 4),
    "eckhaus_printed_no": (lambda: _printed_fraction("no"), 0),
    "eckhaus_printed_symmetric": (lambda: _printed_fraction("symmetric"), 0),
}


def compute(names: list[str] | None = None) -> dict[str, dict]:
    """``{name: {"value", "error", "text"}}`` of the quantities (all of :data:`QUANTITIES` by default)."""
    sys.path.insert(0, str(HERE.parent / "src"))
    from saltation._numbers import format_number

    out: dict[str, dict] = {}
    for name in names or list(QUANTITIES):
        function, digits = QUANTITIES[name]
        value, error = function()
        text = value if isinstance(value, str) else format_number(value, digits=digits)
        out[name] = {"value": value, "error": error, "text": text}
    return out


def check(stored: dict[str, dict], computed: dict[str, dict]) -> list[str]:
    """The entries where the stored text is not the computed value to within its error and rounding."""
    problems = []
    for name, now in computed.items():
        held = stored.get(name)
        if held is None:
            problems.append(f"{name}: not in {NUMBERS_FILE.name}")
            continue
        if isinstance(now["value"], str):
            if held["text"] != now["value"]:
                problems.append(f"{name}: the docs say {held['text']}, the data file {now['value']}")
            continue
        shown = float(held["text"])
        decimals = len(held["text"].partition(".")[2])
        allowed = 0.5 * 10.0**-decimals + (now["error"] or 0.0)
        if abs(shown - now["value"]) > allowed * (1 + 1e-9):
            problems.append(
                f"{name}: the docs say {held['text']}, the program computes {now['value']!r} ± {now['error']}"
            )
    return problems


def main() -> None:
    numbers = compute()
    NUMBERS_FILE.write_text(json.dumps(numbers, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    print(f"wrote {NUMBERS_FILE} ({len(numbers)} numbers)")


if __name__ == "__main__":
    main()
