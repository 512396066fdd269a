"""A family of travelling ripples at fixed J, followed in k, with its Floquet–Bloch stability.

Run: ``python examples/branch_and_stability.py`` (writes ``branch.nc`` and ``branch.png`` here).
"""

import numpy as np

import saltation as st
from saltation._output import write_dataset
from saltation.figures import branch_figure, save_figure
from saltation.travelling import continue_branch, eckhaus_boundary

if __name__ == "__main__":
    model = st.get_model("symmetric", 4.75)
    branch = continue_branch(model, parameter="k", n_points=25)
    print(f"{len(branch)} ripples; {branch.message}")
    stable = branch.k[branch.stable.astype(bool)]
    if stable.size:
        print(f"Bloch-stable for {stable.min():.4f} <= k <= {stable.max():.4f} (on this branch's points)")
    edges = eckhaus_boundary(model, n_modes=16, n_scan=10)
    print(f"exact Eckhaus band: {edges.k_low:.4f} < k < {edges.k_high:.4f}")
    assert np.isfinite(edges.k_low)
    write_dataset(branch.to_dataset(), "branch.nc")
    save_figure(branch_figure(branch), "branch.png")
    print("wrote branch.nc, branch.png")
