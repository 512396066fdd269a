"""Transverse Floquet–Bloch stability of straight travelling ripples.

A straight ripple :math:`h = H(x - vt)` of the 2D model is perturbed by
:math:`\\delta h = e^{\\lambda t} e^{i\\mu x + i\\ell y} p(x)` with p of the ripple's
period. Grains hop along x within each row, so within a row the perturbation is
the 1D one times the constant :math:`e^{i\\ell y}`, and the linearised gain acts on
it as in 1D. The Bloch operator is the 1D one
(``bloch_matrices``) plus the y-part of the model's
linear operator on the diagonal:

.. math:: B(\\mu, \\ell) = B(\\mu) + \\mathrm{diag}\\,[C(K_n, \\ell) - C(K_n, 0)],
   \\qquad K_n = nk + \\mu,

with C the model's creep symbol (``model.creep_symbol(k, ky)``); for both
relations of the paper the y-part is :math:`-\\ell^2`. The spectrum is scanned over
``mu`` in [0, k/2] and ``ell`` in {0} and a geometric grid; at (0, 0) the two neutral
modes (translation, mean height) are excluded as in 1D.

Long-wave perturbations of the crest position obey phase diffusion,
:math:`\\lambda \\approx -D_\\parallel \\mu^2 - D_\\perp \\ell^2`: ``D_perp < 0`` is the
zigzag (bending) instability, ``D_parallel < 0`` the Eckhaus instability. The
scaled growth :math:`\\max \\mathrm{Re}\\,\\lambda / (\\mu^2 + \\ell^2)` over
:math:`\\ell > 0` stays finite as both go to 0, so its sign locates the transverse
boundary in (k, J) whether the instability is long-wave or not, as
``max_scaled_growth`` does for the Eckhaus boundary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._results import NetCDFResult, default_message, scalar_dataset, status_fields
from .._status import Outcome
from .._validation import check_integer, check_positive
from ..continuation._band_edges import BandEdges, band_edges
from ..models import SaltationModel, get_model
from ..travelling import TravellingRipple, TravellingRippleError, bloch_stability, travelling_ripple
from ..travelling._bloch import bloch_matrices

__all__ = [
    "TransverseStability",
    "transverse_stability",
    "transverse_spectrum",
    "transverse_boundary",
    "stability_region",
    "ell_grid",
]

#: Transverse wave numbers of the default grid (0 plus a geometric grid).
N_ELL = 16
#: The ell grid runs from this times k ...
ELL_MIN_FACTOR = 1e-3
#: ... to this times k (beyond, -ell^2 dominates every growth rate).
ELL_MAX_FACTOR = 1.0
#: Transverse wave number of the finite difference for D_perp, times k.
ELL_FD_FACTOR = 1e-2


def ell_grid(k: float, n_ell: int = N_ELL) -> np.ndarray:
    """Transverse wave numbers: 0 and a geometric grid from ``1e-3 k`` to ``k`` (1/L0)."""
    n_ell = check_integer("n_ell", n_ell, minimum=2)
    return np.concatenate([[0.0], np.geomspace(ELL_MIN_FACTOR * k, ELL_MAX_FACTOR * k, n_ell - 1)])


@dataclass(frozen=True)
class TransverseStability(NetCDFResult):
    """Floquet–Bloch spectrum of a straight ripple over (mu, ell).

    Attributes
    ----------
    mu, ell : arrays
        Bloch (along the wind) and transverse wave numbers (1/L0).
    growth : array (len(mu), len(ell))
        Largest Re(lambda), the two neutral modes excluded at (0, 0) (D/L0^2).
    max_growth : float
        Largest growth over all (mu, ell): the full 2D stability (ell = 0 included).
    max_transverse_growth : float
        Largest growth over ell > 0.
    max_scaled_transverse_growth : float
        Largest Re(lambda) / (mu^2 + ell^2) over ell > 0 (D, dimensionless): its sign
        is the transverse boundary.
    d_perp : float
        Transverse phase diffusion of the neutral modes, ``-Re lambda / ell^2`` at
        ``ell = 1e-2 k``, ``mu = 0`` (the smaller of the two): < 0 means zigzag.
    stable : bool
        ``max_growth <= growth_tol``.
    transverse_stable : bool
        ``max_transverse_growth <= growth_tol`` and ``d_perp > 0``.
    growth_tol : float
        Tolerance of the 1D Bloch analysis (round-off and the neutral-mode defect).
    bloch_1d : BlochStability
        The 1D analysis (the ell = 0 column).
    message : str
    """

    mu: np.ndarray
    ell: np.ndarray
    growth: np.ndarray
    max_growth: float
    mu_max: float
    ell_max: float
    max_transverse_growth: float
    max_scaled_transverse_growth: float
    d_perp: float
    stable: bool
    transverse_stable: bool
    growth_tol: float
    bloch_1d: object = field(repr=False)
    message: str = ""

    def __post_init__(self) -> None:
        default_message(self)

    @property
    def status(self) -> Outcome:
        """STABLE when the ripple is stable in 1D and to every transverse perturbation."""
        return Outcome.STABLE if self.stable and self.transverse_stable else Outcome.UNSTABLE

    def to_dataset(self):
        """The growth over (mu, ell) as a CF :class:`xarray.Dataset`, the scalars as 0-d variables."""
        import xarray as xr

        metadata = {
            "max_growth": ("largest growth rate over (mu, ell) (units of D/L0^2)", "1"),
            "max_transverse_growth": ("largest growth rate over ell > 0 (units of D/L0^2)", "1"),
            "max_scaled_transverse_growth": ("largest Re(lambda)/(mu^2 + ell^2) over ell > 0 (units of D)", "1"),
            "d_perp": ("transverse phase diffusion of the neutral modes (units of D)", "1"),
            "mu_max": ("Bloch wave number of the largest growth (units of 1/L0)", "1"),
            "ell_max": ("transverse wave number of the largest growth (units of 1/L0)", "1"),
            "growth_tol": ("growth rates below this count as zero (units of D/L0^2)", "1"),
        }
        ds = scalar_dataset(
            self.to_dict(),
            metadata,
            command="saltation.planform.transverse_stability",
            kind="transverse",
            status=self.status,
            message=self.message,
        )
        ds["growth_map"] = xr.Variable(
            ("mu", "ell"),
            np.asarray(self.growth, dtype=float),
            {"long_name": "largest Floquet-Bloch growth rate at (mu, ell) (units of D/L0^2)", "units": "1"},
        )
        return ds.assign_coords(
            mu=("mu", np.asarray(self.mu, float), {"long_name": "Bloch wave number mu (units of 1/L0)", "units": "1"}),
            ell=(
                "ell",
                np.asarray(self.ell, float),
                {"long_name": "transverse wave number ell (units of 1/L0)", "units": "1"},
            ),
        )

    def to_dict(self) -> dict[str, object]:
        """Scalars for ``--json``."""
        return {
            **status_fields(self.status, self.message),
            "stable": bool(self.stable),
            "transverse_stable": bool(self.transverse_stable),
            "max_growth": float(self.max_growth),
            "max_transverse_growth": float(self.max_transverse_growth),
            "max_scaled_transverse_growth": float(self.max_scaled_transverse_growth),
            "d_perp": float(self.d_perp),
            "mu_max": float(self.mu_max),
            "ell_max": float(self.ell_max),
            "growth_tol": float(self.growth_tol),
        }


def _transverse_part(model: SaltationModel, wave: np.ndarray, ell: float) -> np.ndarray:
    # The y-dependent part of the model's linear operator (creep: -ell^2 for both relations).
    return np.asarray(model.creep_symbol(wave, ell) - model.creep_symbol(wave, 0.0), dtype=complex)


def transverse_spectrum(ripple: TravellingRipple, mu: np.ndarray, ell: float, n_bloch_modes: int) -> np.ndarray:
    """Eigenvalues of :math:`B(\\mu, \\ell)` at each ``mu``, by decreasing real part."""
    mu = np.atleast_1d(np.asarray(mu, dtype=float))
    B = bloch_matrices(ripple, mu, n_bloch_modes=n_bloch_modes)
    nb = (B.shape[-1] - 1) // 2
    wave = np.arange(-nb, nb + 1)[None, :] * ripple.k + mu[:, None]
    d = np.arange(B.shape[-1])
    B = B.copy()
    B[:, d, d] += _transverse_part(ripple.model, wave, float(ell))
    lam = np.linalg.eigvals(B)
    order = np.argsort(-lam.real, axis=-1)
    return np.take_along_axis(lam, order, axis=-1)


def _neutral_pair(lam: np.ndarray) -> np.ndarray:
    return np.argsort(np.abs(lam))[:2]


def transverse_stability(
    ripple: TravellingRipple,
    *,
    ell: np.ndarray | None = None,
    n_ell: int = N_ELL,
    n_mu: int = 24,
    n_bloch_modes: int | None = None,
) -> TransverseStability:
    """Stability of the straight ripple against :math:`e^{i\\mu x + i\\ell y}p(x)` perturbations.

    Parameters
    ----------
    ripple : TravellingRipple
        A converged 1D ripple (:func:`saltation.travelling.travelling_ripple`).
    ell : array, optional
        Transverse wave numbers (1/L0, >= 0); default :func:`ell_grid`.
    n_ell : int
        Size of the default ell grid.
    n_mu : int
        Bloch wave numbers of the 1D analysis (its refined grid is used).
    n_bloch_modes : int, optional
        Fourier modes per sign (default the ripple's n_modes - 1).
    """
    if not isinstance(ripple, TravellingRipple):
        raise TypeError(f"ripple must be a TravellingRipple, got {type(ripple).__name__}")
    s1 = bloch_stability(ripple, n_mu=n_mu, n_bloch_modes=n_bloch_modes)
    nb = s1.n_bloch_modes
    ells = ell_grid(ripple.k, n_ell) if ell is None else np.unique(np.asarray(ell, dtype=float))
    if ells.size == 0 or np.any(~np.isfinite(ells)) or np.any(ells < 0):
        raise ValueError(f"ell must be finite and >= 0, got {ell!r}")
    if ells[0] != 0.0:
        ells = np.concatenate([[0.0], ells])
    mu = s1.mu
    growth = np.empty((mu.size, ells.size))
    growth[:, 0] = s1.growth
    scaled = -np.inf
    wave = np.arange(-nb, nb + 1)[None, :] * ripple.k + mu[:, None]
    # Largest Re(lambda) of B(mu) at ell = 0, the neutral modes included: the 1D analysis's spectrum.
    top0 = s1.spectrum[:, 0].real
    for jj, l in enumerate(ells[1:], start=1):
        part = _transverse_part(ripple.model, wave, float(l))
        shift = complex(np.mean(part))
        # Round-off of the difference of two creep symbols, each of size K^2 + ell^2.
        roundoff = 8.0 * np.finfo(float).eps * float(np.max(wave**2) + l * l)
        if float(np.max(np.abs(part - shift))) <= roundoff:
            # The y-part is a multiple of the identity (the creep's -ell^2 of both relations): the
            # spectrum of B(mu) - ell^2 is that of B(mu) shifted, so B(mu) is not solved again per ell.
            growth[:, jj] = top0 + shift.real
        else:
            growth[:, jj] = transverse_spectrum(ripple, mu, l, nb)[:, 0].real
        scaled = max(scaled, float(np.max(growth[:, jj] / (mu**2 + l**2))))
    # Transverse phase diffusion of the neutral modes by a finite difference in ell.
    ell_fd = ELL_FD_FACTOR * ripple.k
    lam0 = transverse_spectrum(ripple, np.array([0.0]), 0.0, nb)[0]
    lam1 = transverse_spectrum(ripple, np.array([0.0]), ell_fd, nb)[0]
    pair0 = lam0[_neutral_pair(lam0)]
    # Continue each neutral eigenvalue to the nearest one at ell_fd.
    d_perp = math.inf
    for z in pair0:
        near = lam1[int(np.argmin(np.abs(lam1 - (z - ell_fd**2))))]
        d_perp = min(d_perp, -float((near - z).real) / ell_fd**2)
    i, j = (int(v) for v in np.unravel_index(int(np.argmax(growth)), growth.shape))
    max_growth = float(growth[i, j])
    gt = growth[:, 1:]
    max_t = float(gt.max()) if gt.size else -math.inf
    tol = float(s1.growth_tol)
    stable = max_growth <= tol
    t_stable = bool(max_t <= tol and d_perp > 0)
    msg = (
        f"{'stable' if stable else 'unstable'} (largest growth {max_growth:.3e} at mu = {mu[i]:.4g}, "
        f"ell = {ells[j]:.4g}); transversely {'stable' if t_stable else 'unstable'}: largest growth at ell > 0 "
        f"{max_t:.3e}, transverse phase diffusion D_perp = {d_perp:.6g}"
    )
    return TransverseStability(
        mu=mu,
        ell=ells,
        growth=growth,
        max_growth=max_growth,
        mu_max=float(mu[i]),
        ell_max=float(ells[j]),
        max_transverse_growth=max_t,
        max_scaled_transverse_growth=scaled,
        d_perp=d_perp,
        stable=bool(stable),
        transverse_stable=t_stable,
        growth_tol=tol,
        bloch_1d=s1,
        message=msg,
    )


def transverse_boundary(
    model: SaltationModel | str,
    J: float | None = None,
    *,
    n_modes: int = 16,
    n_scan: int = 16,
    n_ell: int = 8,
    xtol: float = 1e-6,
) -> BandEdges:
    """Edges ``(k_low, k_high)`` of the band where ``max_scaled_transverse_growth < 0`` at flux J.

    A scan across the unstable band brackets the sign changes, Brent's method
    polishes them (:func:`saltation.continuation._band_edges.band_edges`, as for the
    Eckhaus edges). Returns a :class:`~saltation.continuation._band_edges.BandEdges`
    that unpacks as ``(k_low, k_high)`` and carries each edge's error as a root
    (``k_low_error``, ``k_high_error``); NaN where the scan finds no stable ripple.
    """
    from .. import linear as lin

    if not isinstance(model, SaltationModel):
        if J is None:
            raise TypeError("J is required when model is given by name")
        model = get_model(model, J)
    elif J is not None:
        model = model.with_flux(check_positive("J", J))
    n_scan = check_integer("n_scan", n_scan, minimum=4)
    bands = lin.unstable_bands(model)
    if not bands:
        raise ValueError(f"J = {model.J} must exceed J_c: no ripples exist")
    band = bands[0]
    ks = band.k_low + (band.k_high - band.k_low) * np.linspace(0.01, 0.99, n_scan)
    cache: dict[float, TravellingRipple] = {}

    def ripple_at(k: float) -> TravellingRipple:
        near = min(cache.values(), key=lambda r: abs(r.k - k)) if cache else None
        try:
            r = travelling_ripple(model, k, n_modes=n_modes, guess=near)
        except TravellingRippleError:
            # Near the existence band's edge a neighbour's ripple can lead Newton to the flat bed:
            # solve afresh from the small-amplitude branch instead.
            r = travelling_ripple(model, k, n_modes=n_modes)
        cache[k] = r
        return r

    def f(k: float) -> float:
        return transverse_stability(ripple_at(k), n_ell=n_ell).max_scaled_transverse_growth

    i0 = int(np.argmin(np.abs(ks - band.k_max)))
    order = [*range(i0, n_scan), *range(i0 - 1, -1, -1)]
    values = np.empty(n_scan)
    for i in order:
        if i == i0 - 1:
            cache = {ks[i0]: cache[ks[i0]]}
        values[i] = f(float(ks[i]))
    # scipy's default rtol (4 eps) as before; stable up to the scan's end: the existence band's edge.
    edges = band_edges(f, ks, values, xtol=xtol, limits=(band.k_low, band.k_high))
    if edges is None:
        return BandEdges(math.nan, math.nan, math.nan, math.nan)
    return edges


def stability_region(
    model: SaltationModel | str,
    J_values,
    *,
    n_modes: int = 16,
    n_scan: int = 12,
    progress: bool = False,
) -> dict[str, object]:
    """Existence band, exact Eckhaus band and transverse boundary of straight ripples at each J.

    Returns a dict of arrays over ``J``: ``k_low, k_high`` (linear band, σ > 0),
    ``eckhaus_low, eckhaus_high`` (:func:`saltation.travelling.eckhaus_boundary`),
    ``transverse_low, transverse_high`` (:func:`transverse_boundary`) and ``d_perp``
    (transverse phase diffusion at the band's most unstable k); plus ``label``.
    Ctrl-C stops and returns the fluxes done.
    """
    from .. import linear as lin
    from ..travelling import eckhaus_boundary

    J_values = np.atleast_1d(np.asarray(J_values, dtype=float))
    base = model if isinstance(model, SaltationModel) else get_model(model, float(J_values[0]))
    keys = ("k_low", "k_high", "eckhaus_low", "eckhaus_high", "transverse_low", "transverse_high", "d_perp")
    out: dict[str, list[float]] = {key: [] for key in keys}
    done: list[float] = []
    iterator = J_values
    if progress:
        from tqdm.auto import tqdm

        iterator = tqdm(J_values, desc=f"stability region {base.name}")
    try:
        for J in iterator:
            m = base.with_flux(float(J))
            band = lin.unstable_bands(m)[0]
            e = eckhaus_boundary(m, n_modes=n_modes)
            t = transverse_boundary(m, n_modes=n_modes, n_scan=n_scan)
            r = travelling_ripple(m, band.k_max, n_modes=n_modes)
            values = (band.k_low, band.k_high, e.k_low, e.k_high, t[0], t[1], transverse_stability(r, n_ell=4).d_perp)
            for key, value in zip(keys, values, strict=True):
                out[key].append(float(value))
            done.append(float(J))
    except KeyboardInterrupt:
        pass
    region: dict[str, object] = {key: np.asarray(v) for key, v in out.items()}
    region.update(J=np.asarray(done), model=base.name, label=base.label)
    return region
