"""The selection table as text: its headers, its rows and the Markdown table."""

from __future__ import annotations

import math
from collections.abc import Sequence

from ._selection_result import WavelengthSelection

__all__ = ["TABLE_HEADERS", "format_table", "table_rows"]


TABLE_HEADERS = ("law", "J", "fastest k", "exact band", "final k (mean ± s.d.)", "in band", "verdict")


def table_rows(studies: Sequence[WavelengthSelection]) -> list[list[str]]:
    """The selection table's rows (see :data:`TABLE_HEADERS`): law, J, fastest k, band, final k, verdict."""
    rows = []
    for s in studies:
        row = s.row()
        lo, hi = row["band"]
        band = "none" if not (math.isfinite(lo) and math.isfinite(hi)) else f"[{lo:.4f}, {hi:.4f}]"
        if row["verdict"] == "coarsening":
            verdict = f"coarsening, n = {row['exponent']:.3f}"
        elif row["verdict"] == "frozen":
            verdict = f"frozen ({row['evidence']})"
        else:
            verdict = f"{row['verdict']} at t = {row['t_end']:.0f}"
        rows.append(
            [
                str(row["law"]) + (f" (the runs of {s.runs_of})" if s.runs_of else ""),
                f"{row['J']:.4f}",
                f"{row['k_fastest']:.4f}",
                band,
                f"{row['k_final_mean']:.4f} ± {row['k_final_spread']:.4f}",
                f"{100 * row['in_band']:.0f}%",
                verdict,
            ]
        )
    return rows


def format_table(studies: Sequence[WavelengthSelection]) -> str:
    """The selection table as Markdown (:func:`table_rows`)."""
    lines = ["| " + " | ".join(TABLE_HEADERS) + " |", "|" + "---|" * len(TABLE_HEADERS)]
    lines += ["| " + " | ".join(row) + " |" for row in table_rows(studies)]
    return "\n".join(lines)
