"""Synthetic measured fields from the finite-volume solver (a route independent of the exact code).

Gajjar (2016, thesis), part 2 §5–6: the inflow problem is marched in ξ with the
finite-volume scheme of :mod:`segcore.numerics.march` from the inflow cells to every
station in turn (the ξ-march is autonomous, so each leg starts from the previous profile),
and the cell averages are interpolated at ψ(z) of the velocity profile (4.2).  Optional
Gaussian noise is added and the result clipped to [0, 1], like a measured concentration.
Used by the tests, the coverage study and to make the bundled example data set.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import FloatArray
from ..flux import make_flux
from ..numerics.march import inflow_cells, march_xi
from ..profiles import parse_profile
from .data import FitData
from .model import INFLOW_PARAM

__all__ = ["fv_profiles", "fv_data", "add_noise"]


def fv_profiles(
    problem: str,
    params: dict[str, float],
    family: str,
    stations: Any,
    n_cells: int = 400,
) -> tuple[FloatArray, FloatArray]:
    """Cell-centre ψ and FV cell averages at each station: (ψ[n], φ[len(stations), n])."""
    if problem not in INFLOW_PARAM:
        raise ValueError(f"problem must be one of {', '.join(INFLOW_PARAM)}, got {problem!r}")
    fkw = {k: v for k, v in params.items() if k in ("gamma", "r")}
    flux = make_flux(family, **fkw)
    xs = np.asarray(stations, dtype=float)
    if xs.ndim != 1 or np.any(np.diff(xs) <= 0) or xs[0] < 0:
        raise ValueError("stations must be increasing numbers >= 0")
    phi = inflow_cells(problem, params[INFLOW_PARAM[problem]], n_cells)
    out = np.empty((xs.size, n_cells))
    here = 0.0
    for i, xi in enumerate(xs):
        if xi > here:
            phi = np.clip(march_xi(flux, params["Sr"], phi, xi - here).phi, 0.0, 1.0)
            here = xi
        out[i] = phi
    psi = (np.arange(n_cells) + 0.5) / n_cells
    return psi, out


def fv_data(
    problem: str,
    params: dict[str, float],
    family: str,
    stations: Any,
    z: Any,
    profile: str = "plug",
    n_cells: int = 400,
) -> FitData:
    """Noise-free FV φ at every (station, z) pair, as :class:`FitData`."""
    prof = parse_profile(profile)
    zz = np.asarray(z, dtype=float)
    psi_c, prof_phi = fv_profiles(problem, params, family, stations, n_cells)
    psi = prof.psi(zz)
    rows = [np.interp(psi, psi_c, p) for p in prof_phi]
    xs = np.repeat(np.asarray(stations, dtype=float), zz.size)
    return FitData(xs, np.tile(zz, len(rows)), np.concatenate(rows), "synthetic (finite volume)")


def add_noise(data: FitData, sigma: float, rng: np.random.Generator) -> FitData:
    """``data`` plus Gaussian noise of standard deviation ``sigma``, clipped to [0, 1]."""
    phi = np.clip(data.phi + sigma * rng.standard_normal(data.n), 0.0, 1.0)
    return FitData(data.x, data.z, phi, data.name)
