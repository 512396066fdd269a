"""A family of travelling ripples at fixed J, followed in k across the band, with its Floquet–Bloch stability.

Run: ``python examples/branch_and_stability.py`` (writes ``branch.nc`` and ``branch.png`` here).

The branch runs from one edge of the band of existing ripples to the other. Along it the
scaled growth rate (largest growth / mu^2, finite as mu -> 0) changes sign where the ripples
become Bloch-stable; the continuation locates those sign changes on the branch
(``branch.stability_changes``, each with its error estimate), and the exact Eckhaus boundary
(``eckhaus_boundary``, each edge a bracketed root with its error) gives the same edges of the
stable band, inside the band of existing ripples.
"""

import math

import numpy as np

import saltation as st
from saltation import io
from saltation.figures import branch_figure, save_figure
from saltation.travelling import continue_branch, eckhaus_boundary


def with_error(value, error):
    """``value ± error`` with the decimals the error supports (all of them below 1e-12)."""
    decimals = 12 if not error > 1e-12 else max(0, 1 - math.floor(math.log10(error)))
    return f"{value:.{decimals}f} ± {error:.1e}"


if __name__ == "__main__":
    model = st.get_model("symmetric", 4.75)
    band = st.unstable_bands(model)[0]
    branch = continue_branch(model, parameter="k")  # no n_points: across the whole band
    print(f"{len(branch)} ripples, k = {branch.k.min():.4f} .. {branch.k.max():.4f}; {branch.message}")
    print(f"band of existing ripples: {band.k_low:.4f} < k < {band.k_high:.4f}")
    low, high = sorted(branch.stability_changes, key=lambda e: e.value)  # located on the branch
    edges = eckhaus_boundary(model, n_modes=16, n_scan=10)
    print(f"Bloch-stable on the branch for {with_error(low.value, low.error_estimate)} < k "
          f"< {with_error(high.value, high.error_estimate)}")  # fmt: skip
    print(f"exact Eckhaus band:           {with_error(edges.k_low, edges.k_low_error)} < k "
          f"< {with_error(edges.k_high, edges.k_high_error)}")  # fmt: skip
    # Both are edges of one band of stable ripples, inside the band where ripples exist.
    for k in (low.value, high.value, edges.k_low, edges.k_high):
        assert band.k_low < k < band.k_high
    # The branch's points are up to a hundredth apart; the located edges agree with the exact
    # ones far closer than that (to the Bloch operator's truncation along a branch).
    error = max(abs(low.value - edges.k_low), abs(high.value - edges.k_high))
    print(f"(the branch's edges are within {error:.1e} of the exact ones)")
    assert error < 5e-5 < 0.01 * float(np.max(np.diff(branch.k)))
    io.write_dataset(branch.to_dataset(), "branch.nc", overwrite=True)
    save_figure(branch_figure(branch), "branch.png")
    print("wrote branch.nc, branch.png")
