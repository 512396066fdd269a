"""Captions of the reproduced figures: which figure of the paper each one redraws, and what it shows.

The report (:mod:`saltation.reproduce`) prints these under the figures. They
describe the program's figures as drawn by :mod:`saltation.figures._paper`:
the points are the program's steady states, the curves its own expansions.
"""

from __future__ import annotations

from typing import NamedTuple

from ._paper import A11_Q, A11_QPRIME

__all__ = ["FIGURE_CAPTIONS", "FigureCaption", "figure_caption"]


class FigureCaption(NamedTuple):
    """A figure's label, the paper's figure it redraws (None for the program's own) and its caption."""

    label: str
    paper_figure: int | None
    text: str


_POINTS = (
    "Points: the steady ripples of the study, one colour per flux J — filled circles from the time "
    "integration of the full model started from a sinusoid, open squares from the travelling-ripple "
    "solver (Newton) at the same J and k."
)
_PANELS = "Left panel: Nishimori–Ouchi relation; right panel: symmetric relation."
_BAND = (
    "Each curve is drawn only where its ripple exists: where the expansion's M² is positive, around k_c, "
    "inside the band of wave numbers that grow on the flat bed at that J."
)

#: Figure file stem -> caption (the stems of :func:`~saltation.figures.paper_figures`,
#: :func:`~saltation.figures.figure6` and ``jk_diagram`` in the report).
FIGURE_CAPTIONS: dict[str, FigureCaption] = {
    "fig2_amplitude": FigureCaption(
        "Figure 2",
        2,
        "Redraws Figure 2 of the paper: the amplitude εM = a₁ of the fundamental against the wave number k. "
        f"{_PANELS} {_POINTS} Curves: ε times the square root of the program's first-order M² "
        f"(eq. 38, resp. 49) at each J. {_BAND}",
    ),
    "fig3_phase_velocity": FigureCaption(
        "Figure 3",
        3,
        "Redraws Figure 3 of the paper: the drift speed v_ph of the ripple pattern against k, in units of "
        f"D/L0 (negative values drift upwind). {_PANELS} {_POINTS} Curves: the program's expansion of the "
        f"phase velocity to third order in ε (eq. 39, resp. 50), one per J. {_BAND}",
    ),
    "fig4a_r2": FigureCaption(
        "Figure 4a",
        4,
        "Redraws panel (a) of Figure 4 of the paper: the second harmonic's relative size R₂ = M₂/M² against "
        f"k. {_PANELS} {_POINTS} Curve: the program's first-order R₂ (eq. 41, resp. 52); it depends on k only "
        "through εq = k − k_c, so one black curve serves every J, drawn wherever the ripple of one of them "
        "exists (the bands of Figure 2).",
    ),
    "fig4b_r3": FigureCaption(
        "Figure 4b",
        4,
        "Redraws panel (b) of Figure 4 of the paper: the third harmonic's relative size R₃ = M₃/M³ against "
        f"k. {_PANELS} {_POINTS} Curve: the program's first-order R₃ (eq. 42, resp. 53), one black curve "
        "for every J as in Figure 4a.",
    ),
    "fig5a_theta2": FigureCaption(
        "Figure 5a",
        5,
        "Redraws panel (a) of Figure 5 of the paper: the phase θ₂/π of the second harmonic relative to the "
        f"fundamental, h = Σ aₙ cos(n(kx − φ) + θₙ), against k. {_PANELS} {_POINTS} Phases are defined "
        "modulo 2π; each point is shown in the branch nearest its curve. Curve: the program's first-order "
        "θ₂ (eq. 41, resp. 52), the same for every J.",
    ),
    "fig5b_theta3": FigureCaption(
        "Figure 5b",
        5,
        "Redraws panel (b) of Figure 5 of the paper: the phase θ₃/π of the third harmonic against k, in the "
        f"convention of Figure 5a. {_PANELS} {_POINTS} Curve: the program's first-order θ₃ "
        "(eq. 42, resp. 53), the same for every J.",
    ),
    "fig6_a11": FigureCaption(
        "Figure 6",
        6,
        "Redraws Figure 6 of the paper: the two sides of the fixed-point condition (A-11) of the Appendix "
        "as functions of X = Re Z, evaluated with the program's constants for a ripple at "
        f"q = {A11_Q:g} q0 with its leading-order amplitude and a sideband at q' = {A11_QPRIME:g} q0. No points: "
        "blue curve, the left side; red curve, the right side; dotted line, the axis about which both are "
        "symmetric; dashed line, X = −Σ₋/α, where the decay condition is read off. "
        f"{_PANELS}",
    ),
    "stability_jk": FigureCaption(
        "Stability diagram",
        None,
        "The J–k plane of each relation (not a figure of the paper). Black curve: the neutral curve σ = 0; "
        "the flat bed is unstable above it. Dashed: the Eckhaus band of the Appendix's formulas evaluated "
        "with the program's constants (absent where they do not give one). Dash-dotted: the program's "
        "rederived weakly nonlinear Eckhaus band. Red points joined by lines: the exact edges of the band of "
        "Bloch-stable travelling ripples at the study's fluxes. Grey ticks: the wave numbers of the study "
        f"at each J. {_PANELS}",
    ),
}


def figure_caption(stem: str) -> FigureCaption:
    """The caption of the figure saved as ``<stem>.png``.

    Raises
    ------
    ValueError
        If ``stem`` is not one of :data:`FIGURE_CAPTIONS`.
    """
    if stem not in FIGURE_CAPTIONS:
        raise ValueError(f"stem must be one of {', '.join(map(repr, FIGURE_CAPTIONS))}; got {stem!r}")
    return FIGURE_CAPTIONS[stem]
