"""A lattice run with measurements: :func:`run_lattice`."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .._errors import SaltationError
from .._status import Outcome
from .._validation import check_integer, check_positive
from ..limits import check_memory, lattice_memory
from ._linear import creep_diffusivity, creep_only_rms
from ._measure import measure_bed, rms_height, structure_factor
from ._model import LatticeParameters, bed_steps, check_bed, make_rng
from ._result import LatticeResult

__all__ = ["run_lattice", "initial_bed", "DEFAULT_SAMPLES", "DEFAULT_SNAPSHOTS", "DEFAULT_AMPLITUDE"]

#: Measurement samples over a run, by bed dimension (2D samples cost a skeletonisation each).
DEFAULT_SAMPLES = {1: 400, 2: 100}
#: Stored snapshots of the bed, by dimension (a 512 x 512 snapshot is 1 MB as float32).
DEFAULT_SNAPSHOTS = {1: 200, 2: 24}
#: R.m.s. of the initial random bed (lattice height units).
DEFAULT_AMPLITUDE = 0.1
#: Drift lag, as a fraction of the continuum time unit L0^2/D_c: short enough that the
#: pattern moves well under half a wavelength (|v| up to ~10 D_c/L0 moves 0.5 L0).
DRIFT_LAG_FRACTION = 0.05
#: A run counts as rippled when its final rms exceeds this many times the rms that creep
#: alone would have left of the initial bed (see creep_only_rms).
RIPPLE_FACTOR = 2.0


def _shape(size: Any) -> tuple[int, ...]:
    if isinstance(size, int | np.integer) and not isinstance(size, bool):
        size = (int(size),)
    if not isinstance(size, tuple | list) or len(size) not in (1, 2):
        raise ValueError(f"size must be nx or (nx, ny) cells (along, across the wind), got {size!r}")
    dims = tuple(check_integer("size", int(s) if isinstance(s, np.integer) else s, minimum=3) for s in size)
    return dims if len(dims) == 1 else (dims[1], dims[0])


def initial_bed(shape: tuple[int, ...], amplitude: float, rng: np.random.Generator) -> np.ndarray:
    """Gaussian random heights of r.m.s. ``amplitude`` about zero mean (a flat bed at h = 0 plus noise)."""
    h = rng.standard_normal(shape)
    h -= h.mean()
    scale = float(np.sqrt(np.mean(h**2)))
    return h * (amplitude / scale) if scale > 0 else h


def run_lattice(
    size: int | tuple[int, ...] | None = None,
    *,
    L0: float,
    b: float,
    q: float,
    D: float,
    jump: str = "split",
    update: str = "parallel",
    steps: int,
    seed: int | None = None,
    amplitude: float = DEFAULT_AMPLITUDE,
    bed: np.ndarray | None = None,
    samples: int | None = None,
    snapshots: int | None = None,
    drift_lag: int | None = None,
    progress: bool = False,
) -> LatticeResult:
    """Run the lattice model and measure the pattern as it forms.

    Parameters
    ----------
    size : int or (nx, ny)
        Cells along the wind (and across it, for a 2D bed). Give ``size`` or ``bed``.
    L0, b, q, D, jump, update
        See :class:`saltation.lattice.LatticeParameters`.
    steps : int
        Steps to take, >= 1.
    seed : int, optional
        Seed of the initial bed and of the random-sequential updates.
    amplitude : float
        R.m.s. height of the initial random bed (lattice height units), > 0.
    bed : array, optional
        The initial bed instead of a random one (shape ``(nx,)`` or ``(ny, nx)``).
    samples : int, optional
        Measurement samples over the run (default 400 in 1D, 100 in 2D).
    snapshots : int, optional
        Stored beds (default 200 in 1D, 24 in 2D), evenly among the samples.
    drift_lag : int, optional
        Steps between the two beds whose cross-correlation gives the drift at
        a sample; default ``0.05 L0^2/D_c`` (at least 1, at most the sample
        interval), so that the pattern moves much less than half a wavelength.
    progress : bool
        Show a tqdm bar over the steps (on stderr).

    Returns
    -------
    LatticeResult
        Ctrl-C ends the run early with status ``INTERRUPTED`` and the samples so far.

    Raises
    ------
    SaltationError
        If the bed becomes non-finite.
    """
    p = LatticeParameters(L0=L0, b=b, q=q, D=D, jump=jump, update=update)
    steps = check_integer("steps", steps)
    amplitude = check_positive("amplitude", amplitude)
    if seed is not None:
        seed = check_integer("seed", seed, minimum=0)
    rng = make_rng(seed)
    if bed is not None:
        if size is not None:
            raise ValueError("give size or bed, not both")
        h = check_bed(bed, "bed")
    elif size is None:
        raise ValueError("give size (cells) or an initial bed")
    else:
        shape = _shape(size)
        planned = DEFAULT_SNAPSHOTS[len(shape)] if snapshots is None else check_integer("snapshots", snapshots)
        planned = min(planned, steps)  # at most one stored bed per step
        n_sampled = min(DEFAULT_SAMPLES[len(shape)] if samples is None else check_integer("samples", samples), steps)
        need = lattice_memory(math.prod(shape), snapshots=planned, samples=n_sampled)
        check_memory(need, label="size", value=" ".join(map(str, shape[::-1])), what="the lattice")
        h = initial_bed(shape, amplitude, rng)
    ndim = h.ndim
    samples = DEFAULT_SAMPLES[ndim] if samples is None else check_integer("samples", samples)
    n_snap = DEFAULT_SNAPSHOTS[ndim] if snapshots is None else check_integer("snapshots", snapshots)
    interval = max(1, steps // samples)
    if drift_lag is None:
        Dc = creep_diffusivity(p.D, ndim)
        natural = DRIFT_LAG_FRACTION * p.L0**2 / Dc if Dc > 0 else interval
        drift_lag = int(max(1, min(interval, math.floor(natural))))
    else:
        drift_lag = min(check_integer("drift_lag", drift_lag), interval)
    n_samples = math.ceil(steps / interval)
    snap_every = max(1, math.ceil(n_samples / n_snap))
    seq_rng = rng if p.update == "sequential" else None

    series: dict[str, list] = {
        key: []
        for key in (
            "times",
            "wavelength",
            "wavelength_peak",
            "drift_velocity",
            "rms",
            "mass",
            "crest_count",
            "orientation",
            "orientation_order",
            "y_junctions",
            "crest_ends",
        )
    }
    S_rows: list = []
    snap_t: list[int] = []
    snaps: list[np.ndarray] = []
    k_axis = structure_factor(h)[0]

    def measure(t: int, bed_now: np.ndarray, before: np.ndarray | None, lag: int, index: int) -> None:
        values = measure_bed(bed_now, before, lag)
        series["times"].append(t)
        for key in series:
            if key != "times":
                series[key].append(values[key])
        S_rows.append(values["S"])
        if index % snap_every == 0 or t == steps:
            snap_t.append(t)
            snaps.append(bed_now.astype(np.float32))

    start = time.perf_counter()
    initial = h.copy()
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=steps, unit="step", desc=f"lattice {p.jump}/{p.update} {'x'.join(map(str, h.shape))}")
    t = 0
    status = None
    try:
        measure(0, h, None, 1, 0)
        index = 0
        while t < steps:
            chunk = min(interval, steps - t)
            lag = min(drift_lag, chunk)
            h = bed_steps(h, chunk - lag, p, seq_rng)
            before = h
            h = bed_steps(h, lag, p, seq_rng)
            t += chunk
            index += 1
            if not np.all(np.isfinite(h)):
                raise SaltationError(
                    f"run_lattice: the bed became non-finite at step {t}; lower q or b "
                    f"(L0 = {p.L0}, b = {p.b}, q = {p.q}, D = {p.D})"
                )
            measure(t, h, before, lag, index)
            if bar is not None:
                bar.update(chunk)
    except KeyboardInterrupt:
        status = Outcome.INTERRUPTED
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - start
    rms = np.asarray(series["rms"])
    creep_rms = creep_only_rms(initial, p.D, t)
    if status is None:
        # Saltation built a pattern if the bed is well above what creep alone would have left.
        rippled = rms[-1] > RIPPLE_FACTOR * creep_rms
        status = Outcome.RIPPLED if rippled else Outcome.FLAT
    if not snap_t or snap_t[-1] != t:
        snap_t.append(t)
        snaps.append(h.astype(np.float32))
    result = LatticeResult(
        status=status,
        message="",
        parameters=p,
        shape=tuple(int(s) for s in initial.shape),
        steps=t,
        seed=seed,
        amplitude=amplitude if bed is None else rms_height(initial),
        times=np.asarray(series["times"], dtype=float),
        wavelength=np.asarray(series["wavelength"]),
        wavelength_peak=np.asarray(series["wavelength_peak"]),
        drift_velocity=np.asarray(series["drift_velocity"]),
        rms=rms,
        mass=np.asarray(series["mass"]),
        crest_count=np.asarray(series["crest_count"]),
        orientation=np.asarray(series["orientation"]),
        orientation_order=np.asarray(series["orientation_order"]),
        y_junctions=np.asarray(series["y_junctions"], dtype=float),
        crest_ends=np.asarray(series["crest_ends"], dtype=float),
        k=k_axis,
        structure_factor=np.asarray(S_rows),
        snapshot_times=np.asarray(snap_t, dtype=float),
        snapshots=np.asarray(snaps),
        initial=initial,
        final=h,
        drift_lag=drift_lag,
        steps_requested=steps,
        creep_only_rms=creep_rms,
        wall_time=wall,
    )
    return _with_message(result)


def _with_message(r: LatticeResult) -> LatticeResult:
    import dataclasses

    v, err = r.mean_drift_velocity
    lam = r.wavelength[-1]
    if r.status == Outcome.INTERRUPTED:
        head = f"interrupted after {r.steps} of {r.steps_requested} steps"
    else:
        head = f"{r.steps} steps"
    if r.status == Outcome.FLAT:
        text = f"{head}: the bed flattened (rms {r.rms[0]:.3g} -> {r.rms[-1]:.3g}); no ripples at these parameters" + (
            " (the floor/round rules ignore perturbations too small to move a grain by one cell: raise `amplitude`)"
            if r.parameters.jump != "split"
            else ""
        )
    else:
        text = (
            f"{head}: wavelength {lam:.4g} cells, rms {r.rms[-1]:.3g}, drift {v:+.4g} ± {err:.2g} cells/step "
            f"({r.direction})"
        )
    return dataclasses.replace(r, message=text)
