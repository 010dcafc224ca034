"""Finite-volume building blocks of the axisymmetric cone model (§5.4, part 5 of Gajjar's thesis).

The depth-averaged equations (5.73)–(5.74) with ∂_θ = 0 and ū_θ = 0 are written on annular cells
(per radian, area element r dr) as ::

    ∂_t h + (1/r) ∂_r (r q) = 0,
    ∂_t q + (1/r) ∂_r (r (q²/h + ½g'h²)) = ½g'h²/r + g'h tan ζ − g'h μ_b sgn(ū)
                                           + (1/r) ∂_r (ν h^{3/2} r ∂_r ū) − ν h^{3/2} ū/r²,

with q = hū, g' = g cos ζ and χ = 1.  The ½g'h²/r hoop term is the difference between the
divergence form (1/r)∂_r(r P) and the gradient ∂_r P of (5.74).  This module gives the HLL
numerical flux with a dry-bed treatment, the minmod (MUSCL) reconstruction of h and ū, the
viscous face fluxes of (5.70)–(5.72) and the hoop source integrated exactly over each annulus.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "gate_depth",
    "minmod",
    "reconstruct",
    "hll_flux",
    "physical_flux",
    "viscous_face_flux",
    "hoop",
]


def minmod(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The minmod limiter: the smaller one-sided difference when both share a sign, else 0."""
    return np.where(a * b > 0.0, np.where(np.abs(a) < np.abs(b), a, b), 0.0)


def reconstruct(
    h: np.ndarray, u: np.ndarray, order: int, h_dry: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Interface values at the n−1 interior faces and the h slopes (per cell).

    Returns ``hL, uL, hR, uR, sh`` where face j (between cells j and j+1) sees the left state
    (hL[j], uL[j]) from cell j and the right state (hR[j], uR[j]) from cell j+1, and ``sh`` is the
    limited increment of h across each cell (zero at first order).  Minmod keeps the face
    thicknesses non-negative; ū is reconstructed only inside the wet region.
    """
    if order == 1:
        sh = np.zeros_like(h)
        return h[:-1], u[:-1], h[1:], u[1:], sh
    dh = np.diff(h)
    du = np.diff(u)
    sh = np.zeros_like(h)
    su = np.zeros_like(u)
    sh[1:-1] = minmod(dh[:-1], dh[1:])
    wet = h > h_dry
    inner = wet[1:-1] & wet[:-2] & wet[2:]
    su[1:-1] = np.where(inner, minmod(du[:-1], du[1:]), 0.0)
    hL = h[:-1] + 0.5 * sh[:-1]
    hR = h[1:] - 0.5 * sh[1:]
    uL = u[:-1] + 0.5 * su[:-1]
    uR = u[1:] - 0.5 * su[1:]
    return hL, uL, hR, uR, sh


def physical_flux(h: np.ndarray, u: np.ndarray, gn: float) -> tuple[np.ndarray, np.ndarray]:
    """Physical flux (hū, hū² + ½g'h²) of the conservative part."""
    q = h * u
    return q, q * u + 0.5 * gn * h * h


def hll_flux(
    hL: np.ndarray,
    uL: np.ndarray,
    hR: np.ndarray,
    uR: np.ndarray,
    gn: float,
    h_dry: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """HLL flux (Toro 2001 §10) with the dry-bed wave speeds; returns (F_h, F_q, max speed).

    Wave speeds: S_L = min(ū_L − c_L, ū_R − c_R), S_R = max(ū_L + c_L, ū_R + c_R), with
    S_L = ū_R − 2c_R when the left side is dry and S_R = ū_L + 2c_L when the right is dry.
    """
    wetL = hL > h_dry
    wetR = hR > h_dry
    hL = np.where(wetL, hL, 0.0)
    hR = np.where(wetR, hR, 0.0)
    uL = np.where(wetL, uL, 0.0)
    uR = np.where(wetR, uR, 0.0)
    cL = np.sqrt(gn * hL)
    cR = np.sqrt(gn * hR)
    sL = np.minimum(uL - cL, uR - cR)
    sR = np.maximum(uL + cL, uR + cR)
    sL = np.where(wetL, sL, uR - 2.0 * cR)
    sR = np.where(wetR, sR, uL + 2.0 * cL)
    fhL, fqL = physical_flux(hL, uL, gn)
    fhR, fqR = physical_flux(hR, uR, gn)
    qL, qR = hL * uL, hR * uR
    denom = sR - sL
    safe = np.where(denom > 0, denom, 1.0)
    fh_mid = (sR * fhL - sL * fhR + sL * sR * (hR - hL)) / safe
    fq_mid = (sR * fqL - sL * fqR + sL * sR * (qR - qL)) / safe
    fh = np.where(sL >= 0, fhL, np.where(sR <= 0, fhR, fh_mid))
    fq = np.where(sL >= 0, fqL, np.where(sR <= 0, fqR, fq_mid))
    both_dry = ~(wetL | wetR)
    fh = np.where(both_dry, 0.0, fh)
    fq = np.where(both_dry, 0.0, fq)
    smax = np.maximum(np.abs(sL), np.abs(sR))
    return fh, fq, np.where(both_dry, 0.0, smax)


def viscous_face_flux(h: np.ndarray, u: np.ndarray, visc: float, dr: float) -> np.ndarray:
    """ν h_f^{3/2} ∂_r ū at the interior faces, (5.70)–(5.72) with h_f = min(h_j, h_{j+1}).

    Taking the smaller neighbour makes the flux vanish at a wet/dry edge.
    """
    hf = np.minimum(h[:-1], h[1:])
    return visc * hf * np.sqrt(hf) * np.diff(u) / dr


def hoop(h: np.ndarray, sh: np.ndarray, gn: float, dr: float) -> np.ndarray:
    """∫ ½g'h² dr over each cell for the linear reconstruction h + s·ξ, ξ ∈ (−½, ½).

    Exact for the reconstructed profile, so a uniform layer at rest is balanced exactly by the
    face pressures: r₊P − r₋P = P Δr.
    """
    return 0.5 * gn * dr * (h * h + sh * sh / 12.0)


def gate_depth(q: float, gn: float, h0: float, u0: float) -> float:
    """Depth at the gate carrying the unit flux q, keeping the Riemann invariant ū − 2c.

    Solves q/h − 2√(g'h) = ū₀ − 2√(g'h₀) for the interior state (h₀, ū₀) (the left side is
    decreasing and convex in h, so Newton from the left converges monotonically); a
    supercritical answer is replaced by the critical depth (q²/g')^{1/3}.
    """
    w0 = u0 - 2.0 * np.sqrt(gn * max(h0, 0.0))
    hc = (q * q / gn) ** (1.0 / 3.0)  # Fr = 1

    def f(x: float) -> float:
        return q / x - 2.0 * np.sqrt(gn * x) - w0

    x = max(h0, hc)
    while f(x) <= 0.0:
        x *= 0.5
    for _ in range(60):
        dx = f(x) / (q / (x * x) + np.sqrt(gn / x))
        x += dx
        if dx < 1e-13 * x:
            break
    return max(x, hc)
