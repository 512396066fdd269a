"""Ripples grow from a noisy bed and drift upwind: a kymograph and a NetCDF file [KBH Sec. V].

Run: ``python examples/ripples_from_noise.py`` (writes ``noise.nc`` and ``noise.png`` here).
"""

import saltation as st
from saltation.figures import save_figure, simulation_figure
from saltation.simulation import InitialBed, Output, simulate

if __name__ == "__main__":
    model = st.get_model("no", 4.7)
    k = st.critical_point(model).k_c
    run = simulate(
        model,
        k,
        wavelengths=4,
        t_end=40.0,
        init=InitialBed("noise", amplitude=1e-3, seed=7),
        output=Output(snapshot_interval=0.25),
    )
    print(run.message)
    print(f"a1 = {run.diagnostics['a1']:.5f}, phase velocity = {run.diagnostics['phase_velocity']:.4f} (upwind < 0)")
    run.to_netcdf("noise.nc")
    save_figure(simulation_figure(run), "noise.png")
    print("wrote noise.nc, noise.png")
