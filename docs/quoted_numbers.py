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
import re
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


def _onset(model: str, quantity: str) -> tuple[float, float]:
    """``J_c`` or ``k_c`` of linear theory [KBH eq. 16], to the tolerance of its root finder."""
    from saltation import critical_point

    value = getattr(critical_point(model), quantity)
    return value, 1e-9 * abs(value)


def _shadowing_reversal() -> tuple[float, float]:
    """The impact angle where the shadowing ripple at J = 6 reverses its drift, with its error."""
    from saltation.travelling import drift_reversal

    result = drift_reversal("shadowing", "impact_angle", (90.0, 85.0), 6.0, max_modes=128, eckhaus=False,
                            simulation_check=False)  # fmt: skip
    return result.reversal, result.reversal_error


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
    "onset_J_c_no_4": (lambda: _onset("no", "J_c"), 4),
    "onset_J_c_no_5": (lambda: _onset("no", "J_c"), 5),
    "onset_k_c_no_5": (lambda: _onset("no", "k_c"), 5),
    # digits 0: printed with the digits its error supports, and the error
    "shadowing_reversal_J6": (_shadowing_reversal, 0),
}

#: Where README.md quotes a number (it is read on GitHub, where no substitution runs): the fragment
#: around it, ``{}`` standing for the number's text; ``python docs/quoted_numbers.py`` rewrites them.
README_QUOTES: dict[str, str] = {
    "onset_J_c_no_4": "Above J_c ≈ {} the flat bed",
    "onset_k_c_no_5": "(k_c = {}, J_c",
    "onset_J_c_no_5": "J_c = {},\n  λ_c",
    "eckhaus_rederived_no": "f = {} (NO)",
    "eckhaus_rederived_symmetric": "and {} (symmetric), not",
    "eckhaus_printed_no": "not {} and",
    "eckhaus_printed_symmetric": "and {}; the exact",
    "shadowing_reversal_J6": "an impact angle of {}° or above",  # the value ± its error, in degrees
}
README = HERE.parent / "README.md"
#: A number as the README prints it: a value, and optionally `` ± error``.
_NUMBER = r"[-+−]?[0-9][0-9.]*(?:e[-+][0-9]+)?(?: ± [0-9.]+(?:e[-+][0-9]+)?)?"


def compute(names: list[str] | None = None) -> dict[str, dict]:
    """``{name: {"value", "error", "text"}}`` of the quantities (all of :data:`QUANTITIES` by default)."""
    sys.path.insert(0, str(HERE.parent / "src"))
    from saltation._numbers import format_number

    out: dict[str, dict] = {}
    for name in names or list(QUANTITIES):
        function, digits = QUANTITIES[name]
        value, error = function()
        if isinstance(value, str):
            text = value
        elif digits == 0:
            text = format_number(value, error)
        else:
            text = format_number(value, digits=digits)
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
        shown_text = held["text"].split(" ± ")[0]
        shown = float(shown_text)
        decimals = len(shown_text.partition(".")[2])
        allowed = 0.5 * 10.0**-decimals + (now["error"] or 0.0)
        if abs(shown - now["value"]) > allowed * (1 + 1e-9):
            problems.append(
                f"{name}: the docs say {held['text']}, the program computes {now['value']!r} ± {now['error']}"
            )
    return problems


def _fragment(name: str) -> str:
    before, after = README_QUOTES[name].split("{}")
    return re.escape(before) + f"({_NUMBER})" + re.escape(after)


def readme_problems(numbers: dict[str, dict], text: str | None = None) -> list[str]:
    """The README's quotes that are not the numbers' texts (``text``: the README's, read by default)."""
    text = README.read_text(encoding="utf-8") if text is None else text
    problems = []
    for name in README_QUOTES:
        found = re.search(_fragment(name), text)
        if found is None:
            problems.append(f"{name}: the README has no {README_QUOTES[name]!r}")
        elif found.group(1) != numbers[name]["text"]:
            problems.append(f"{name}: the README says {found.group(1)}, the program {numbers[name]['text']}")
    return problems


def write_readme(numbers: dict[str, dict]) -> None:
    text = README.read_text(encoding="utf-8")
    for name in README_QUOTES:
        found = re.search(_fragment(name), text)
        if found is not None:
            text = text[: found.start(1)] + numbers[name]["text"] + text[found.end(1) :]
    README.write_text(text, encoding="utf-8")


def main() -> None:
    numbers = compute()
    NUMBERS_FILE.write_text(json.dumps(numbers, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    write_readme(numbers)
    print(f"wrote {NUMBERS_FILE} ({len(numbers)} numbers) and the README's {len(README_QUOTES)} quotes")


if __name__ == "__main__":
    main()
