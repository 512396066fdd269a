"""A family of travelling ripples at fixed J, followed in k across the band, with its Floquet–Bloch stability.

Run: ``python examples/branch_and_stability.py`` (writes ``branch.nc`` and ``branch.png`` here).

The branch runs from one edge of the band of existing ripples to the other. Along it the
scaled growth rate (largest growth / mu^2, finite as mu -> 0) changes sign where the ripples
become Bloch-stable; the continuation locates those sign changes on the branch
(``branch.stability_changes``), and interpolated between neighbouring points they give nearly
the same edges of the stable band, which the exact Eckhaus boundary (computed directly) confirms.
"""

import numpy as np

import saltation as st
from saltation import io
from saltation.figures import branch_figure, save_figure
from saltation.travelling import continue_branch, eckhaus_boundary


def stable_edges(branch):
    """k where the scaled growth along the branch changes sign, lowest and highest.

    Each crossing is located by inverse cubic interpolation through the two points on either
    side of it (k as a polynomial in the scaled growth, evaluated at zero).
    """
    k = branch.k
    g = np.array([s.max_scaled_growth for s in branch.stability])
    crossings = []
    for i in np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:])):
        near = slice(max(i - 1, 0), min(i + 3, len(k)))
        crossings.append(np.polyval(np.polyfit(g[near], k[near], len(k[near]) - 1), 0.0))
    return min(crossings), max(crossings)


if __name__ == "__main__":
    model = st.get_model("symmetric", 4.75)
    band = st.unstable_bands(model)[0]
    branch = continue_branch(model, parameter="k")  # no n_points: across the whole band
    print(f"{len(branch)} ripples, k = {branch.k.min():.4f} .. {branch.k.max():.4f}; {branch.message}")
    print(f"band of existing ripples: {band.k_low:.4f} < k < {band.k_high:.4f}")
    low, high = sorted(e.value for e in branch.stability_changes)  # located on the branch
    edges = eckhaus_boundary(model, n_modes=16, n_scan=10)
    print(f"Bloch-stable on the branch for {low:.5f} < k < {high:.5f}")
    print(f"exact Eckhaus band:           {edges.k_low:.5f} < k < {edges.k_high:.5f}")
    # The branch's points are up to a hundredth apart; the located edges agree to the Bloch
    # operator's truncation along a branch (12 modes per sign: 7e-6 here).
    error = max(abs(low - edges.k_low), abs(high - edges.k_high))
    print(f"(the branch's edges are within {error:.1e} of the exact ones)")
    assert error < 5e-5 < 0.01 * float(np.max(np.diff(branch.k)))
    interpolated = stable_edges(branch)  # the same from the points alone
    print(f"interpolated between the points: {interpolated[0]:.4f} < k < {interpolated[1]:.4f}")
    io.write_dataset(branch.to_dataset(), "branch.nc", overwrite=True)
    save_figure(branch_figure(branch), "branch.png")
    print("wrote branch.nc, branch.png")
