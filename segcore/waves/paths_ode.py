"""Particle paths by direct integration of the particle ODE through the concentration field.

Gajjar et al. (2016), J. Fluid Mech. 794 (part 4 of the reference), (3.1)–(3.3): in the wave
frame (2.1) a particle moves with

    dx̂/dt̂ = û(z),   dẑ/dt̂ = F(φ)/(1 − φ) (large)  or  −F(φ)/φ (small),

with φ = φ(x, z) read from the evaluated steady field (only through the
:class:`~segcore.solution.Solution` contract, ``phi_xz``).  This is the independent check of
the closed-form and implicit paths of :mod:`segcore.waves.paths`: it knows nothing of fans,
shocks or characteristics.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import integrate

from .._typing import FloatArray

__all__ = ["integrate_path"]


def integrate_path(
    sol: Any,
    species: str,
    z_enter: float,
    x_start: float,
    *,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    max_step: float = 0.05,
    t_max: float = 1e4,
) -> dict[str, Any]:
    """Integrate one particle from the start line ``x_start`` back to it.

    Parameters
    ----------
    sol : BreakingWaveSolution
        Anything with ``phi_xz(x, z)``, ``flux`` and ``frame`` (û, the scalings (2.1)).
    species : {"large", "small"}
        Which particle.
    z_enter : float
        Physical start height.
    x_start : float
        Start and finish line (physical x in the wave frame).

    Returns
    -------
    dict
        ``t`` (non-dimensional recirculation time), ``z_exit``, ``x``, ``z`` (the path),
        ``nfev``.
    """
    fr = sol.frame
    flux = sol.flux
    w = flux.w_large if species == "large" else flux.w_small
    xi0 = float(fr.xi_of_x(x_start))

    def rhs(_t: float, y: FloatArray) -> list[float]:
        xi, zh = y
        z = fr.Hdown + zh * fr.dH
        phi = float(sol.phi_xz(np.asarray(fr.x_of_xi(xi)), np.asarray(z)))
        return [float(fr.uhat(z)), float(w(np.asarray(phi)))]

    def back(_t: float, y: FloatArray) -> float:
        return float(y[0] - xi0)

    back.terminal = True  # type: ignore[attr-defined]  # solve_ivp reads event attributes
    back.direction = -1.0 if species == "small" else 1.0  # type: ignore[attr-defined]
    zh0 = (float(z_enter) - fr.Hdown) / fr.dH
    sol_ivp = integrate.solve_ivp(
        rhs,
        (0.0, t_max),
        [xi0, zh0],
        events=back,
        rtol=rtol,
        atol=atol,
        max_step=max_step,
        method="RK45",
    )
    if sol_ivp.status != 1:
        raise RuntimeError(f"particle did not return to x_start within t_hat = {t_max:g}")
    t_hat = float(sol_ivp.t_events[0][0])
    y_end = sol_ivp.y_events[0][0]
    return {
        "t": float(fr.t_of_that(t_hat)),
        "z_exit": float(fr.Hdown + y_end[1] * fr.dH),
        "x": fr.x_of_xi(sol_ivp.y[0]),
        "z": fr.Hdown + sol_ivp.y[1] * fr.dH,
        "nfev": int(sol_ivp.nfev),
    }
