"""Linear stability of the flat bed: critical point, unstable band, and the figure [KBH Sec. III].

Run: ``python examples/linear_stability.py`` (writes ``linear_stability.png`` here).
"""

import saltation as st
from saltation.figures import save_figure, stability_diagram

if __name__ == "__main__":
    for name in ("no", "symmetric"):
        crit = st.critical_point(name)
        print(
            f"{name}: k_c = {crit.k_c:.6f}, J_c = {crit.J_c:.6f}, phase velocity at onset {crit.phase_velocity_c:.4f}"
        )
    model = st.get_model("no", 4.7)
    (band,) = st.unstable_bands(model)
    print(f"J = 4.7: unstable band {band.k_low:.4f} < k < {band.k_high:.4f}")
    save_figure(stability_diagram("no", J=4.7), "linear_stability.png")
    print("wrote linear_stability.png")
