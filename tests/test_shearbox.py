"""Shear box (part 3 §3.2): segregation time, steady profile, displacements per cycle.

Checked against the printed formulas (3.7)–(3.10), (3.14)–(3.15) re-typed here, the
Gray & Chugunov closed form for the quadratic steady state, an independent first-order
Godunov solve of (3.6), finite differences of (3.12) and the integral constraint (3.16).
"""

from __future__ import annotations

import math
from decimal import Decimal, getcontext

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, optimize

from segcore.flux import FLUXES, CubicFlux, QuadraticFlux, QuarticFlux
from segcore.inflow.graded import transition_curve
from segcore.numerics.godunov import cell_averages, march_xi_first_order
from segcore.shearbox import (
    Phi_c,
    displacement_per_cycle,
    segregation_time,
    steady_profile,
)


def A_of(k: float) -> float:
    """A_κ from (3.5), κ > 0, in 50-digit decimal arithmetic (the printed form cancels)."""
    getcontext().prec = 50
    K = Decimal(k)
    den = -2 * K**3 + 3 * K**2 + 3 * K - 2 + 2 * (K**2 - K + 1) ** Decimal("1.5")
    return float(27 * K**2 / (4 * den))


def ts_37(Phi: float, k: float, Sr: float = 1.0) -> float:
    """(3.7) with φ_F from (3.8), solved here by Brent's method."""
    top = 1.0 if k <= 0.5 else 1.0 / (2 * k)

    def r(p):
        return p**2 * (1 + k - 2 * k * p) / ((1 - p) ** 2 * (1 - 2 * k * p)) - Phi / (1 - Phi)

    pF = optimize.brentq(r, 1e-14, top * (1 - 1e-14), xtol=1e-15)
    A = A_of(k) if k > 0 else 1.0
    return Phi / (Sr * A * pF**2 * (1 + k - 2 * k * pF))


def ts_310(Phi, Sr=1.0):
    return (np.sqrt(1 - np.asarray(Phi)) + np.sqrt(Phi)) ** 2 / Sr  # (3.10)


# ---------------------------------------------------------------------------------------
# segregation time
# ---------------------------------------------------------------------------------------


def test_quadratic_is_310_and_small_kappa_limit_of_37_38_recovers_it():
    P = np.linspace(0.0, 1.0, 21)
    assert segregation_time(P, 0.016, kappa=0.0) == pytest.approx(ts_310(P, 0.016), rel=1e-12)
    assert segregation_time(P, 1.0, flux=QuadraticFlux()) == pytest.approx(ts_310(P), rel=1e-12)
    inner = P[1:-1]
    for k in (1e-3, 1e-5, 1e-7):
        lim = np.array([ts_37(p, k) for p in inner])  # the printed (3.7)-(3.8)
        assert lim == pytest.approx(ts_310(inner), rel=3 * k)
        assert segregation_time(inner, 1.0, kappa=k) == pytest.approx(lim, rel=1e-9)


@pytest.mark.parametrize("k", [0.2, 0.35, 0.5, 0.65, 0.75, 0.89])
def test_37_38_branch_below_Phi_c(k):
    pc = Phi_c(k)
    top = 1.0 if pc is None else pc
    for P in np.linspace(0.02, top, 7)[:-1]:
        assert segregation_time(P, 0.03, kappa=k) == pytest.approx(ts_37(P, k, 0.03), rel=1e-9)


def test_Phi_c_is_39():
    for k in np.linspace(0.55, 1.0, 10):
        assert Phi_c(k) == pytest.approx(1 - transition_curve([k])[0], abs=1e-12)
        num = 8 * k**3 - 12 * k**2 + 6 * k - 1
        den = 11 * k**3 - 19 * k**2 + 11 * k - 2
        assert Phi_c(k) == pytest.approx(1 - num / den, abs=1e-12)
    assert Phi_c(0.3) is None and Phi_c(0.5) is None
    assert Phi_c(0.89) < Phi_c(0.75) < Phi_c(0.65)  # "as κ is increased, Φ_c decreases"


@pytest.mark.parametrize("k", [0.65, 0.75, 0.89])
def test_linear_above_Phi_c_and_continuous_at_it(k):
    # fig. 3.1: "for Φ > Φ_c there is a linear dependence on the initial concentration"
    pc = Phi_c(k)
    P = np.linspace(pc, 1.0, 9)[1:-1]
    t = segregation_time(P, 1.0, kappa=k)
    assert np.max(np.abs(np.diff(t, 2))) < 1e-10 * np.max(t)
    # (3.7) and the (6.24) branch meet at Φ_c
    eps = 1e-7
    lo, hi = segregation_time(np.array([pc - eps, pc + eps]), 1.0, kappa=k)
    assert lo == pytest.approx(hi, rel=1e-5)


def test_kappa_1_never_completes_above_Phi_c():
    # F′(1) = 0: a few large grains in fines do not rise (Φ_c(1) = 0)
    assert Phi_c(1.0) == pytest.approx(0.0, abs=1e-15)
    assert np.all(np.isinf(segregation_time([0.1, 0.5, 0.9], 1.0, kappa=1.0)))


@pytest.mark.parametrize("k", [0.0, 0.5, 0.9, 0.999, 1.0 - 1e-9, 1.0])
def test_Phi_0_is_the_limit_of_37_38(k):
    """Φ → 0 in (3.7)–(3.8): φ_F² ≈ Φ/(1+κ), so t̂_s → 1/(S_r A_κ); 16/27 at κ = 1 (A = 27/16).
    Φ = 0 lies on the shock branch for every κ (Φ_c(1) = 0), so the value is finite."""
    Sr = 0.7
    A = A_of(k) if k > 0 else 1.0
    t0 = segregation_time(0.0, Sr, kappa=k)
    assert t0 == pytest.approx(1.0 / (Sr * A), rel=1e-12)
    if k == 1.0:
        assert t0 == pytest.approx(16.0 / 27.0 / Sr, rel=1e-14)
        # κ → 1 at Φ = 0 is continuous
        assert segregation_time(0.0, Sr, kappa=1.0 - 1e-9) == pytest.approx(t0, rel=1e-8)
    pc = Phi_c(k)
    if pc is None or pc > 1e-12:  # Φ → 0⁺ along (3.7)–(3.8) where that branch exists
        P = 1e-14 if pc is None else min(1e-14, 0.5 * pc)  # approach is O(√Φ)
        assert ts_37(P, k, Sr) == pytest.approx(t0, rel=1e-6)
        assert segregation_time(P, Sr, kappa=k) == pytest.approx(t0, rel=1e-6)


def _fv_time(f, P, ts, n, delta, chunks=200):
    phi = cell_averages(lambda p: np.where(p >= 1 - P, 1.0, 0.0), n)  # small on top
    final = cell_averages(lambda p: np.where(p < P, 1.0, 0.0), n)
    t, dt = 0.0, ts / chunks
    while t < 1.3 * ts:
        phi, _ = march_xi_first_order(f, 1.0, phi, dt)
        t += dt
        if np.mean(np.abs(phi - final)) < delta:
            return t
    return math.inf


@pytest.mark.parametrize("k,P", [(0.0, 0.3), (0.35, 0.5), (0.65, 0.1), (0.75, 0.5)])
def test_t_s_against_fv_complete_segregation_shock_branch(k, P):
    f = CubicFlux(k)
    ts = float(segregation_time(P, 1.0, kappa=k))
    t_fv = _fv_time(f, P, ts, 1600, 1e-3)
    assert t_fv == pytest.approx(ts, rel=0.012)


@pytest.mark.parametrize("k,P", [(0.89, 0.5), (0.75, 0.9)])
def test_t_s_against_fv_complete_segregation_624_branch(k, P):
    # the last large grains rise through nearly pure fines (φ° → 1): a slow approach, so the
    # first-order FV needs a small threshold and a fine grid; agreement to a few per cent
    f = CubicFlux(k)
    assert P > Phi_c(k)
    ts = float(segregation_time(P, 1.0, kappa=k))
    t_fv = _fv_time(f, P, ts, 3200, 1e-4)
    assert t_fv == pytest.approx(ts, rel=0.04)


def test_segregation_time_general_flux_and_bad_input():
    f = QuarticFlux(0.7)
    t = segregation_time(np.linspace(0, 1, 11), 1.0, flux=f)
    assert np.all(np.isfinite(t)) and np.all(t > 0)
    with pytest.raises(ValueError, match="Phi"):
        segregation_time(1.2, 1.0, kappa=0.5)
    with pytest.raises(ValueError, match="Sr"):
        segregation_time(0.5, 0.0, kappa=0.5)
    with pytest.raises(ValueError, match="kappa"):
        segregation_time(0.5, 1.0, kappa=1.5)


# ---------------------------------------------------------------------------------------
# steady segregation–remixing profile (3.12)–(3.18)
# ---------------------------------------------------------------------------------------


def _quad_mass(prof) -> float:
    v, _ = integrate.quad(
        lambda z: float(prof(np.array([z]))[0]), 0.0, 1.0, epsabs=1e-13, epsrel=1e-12, limit=200
    )
    return v


@pytest.mark.parametrize(
    "P,lam", [(0.3, 0.1), (0.5, 1 / 20.9), (0.8, 0.01), (0.5, 2.0), (0.3, 1e-4), (0.6, 1e-5)]
)
def test_quadratic_steady_state_gray_chugunov(P, lam):
    z, phi, prof = steady_profile(P, 1.0, lam, kappa=0.0, n=101)
    # (3.15) inverted, φ = 1/(1 + e^{(z−C)/λ}), with C from ∫φ dz = Φ in closed form
    # C = λ ln[(e^{Φ/λ} − 1)/(1 − e^{(Φ−1)/λ})], written without overflow
    C = P + lam * (math.log(-math.expm1(-P / lam)) - math.log1p(-math.exp((P - 1) / lam)))
    assert prof.C == pytest.approx(C, rel=1e-10, abs=1e-12)
    with np.errstate(over="ignore", under="ignore"):
        expected = 1 / (1 + np.exp((z - C) / lam))
    # |dφ/dz| ≤ 1/(4λ): allow a round-off shift of C (≈ 1e-16) at the steepest point
    assert phi == pytest.approx(expected, abs=max(1e-12, 1e-15 / lam))


FLUX_CASES = [CubicFlux(0.5), CubicFlux(0.89), CubicFlux(1.0), CubicFlux(0.9995), QuarticFlux(0.9)]
FLUX_CASES += [FLUXES[name][0](**FLUXES[name][1]) for name in sorted(FLUXES)]


@pytest.mark.parametrize("f", FLUX_CASES, ids=lambda f: repr(f))
@pytest.mark.parametrize("P,SrDr", [(0.5, 29.6), (0.25, 5.0), (0.9, 100.0)])
def test_steady_profile_satisfies_312_and_mass(f, P, SrDr):
    Sr = 0.03
    z, phi, prof = steady_profile(P, Sr, Sr / SrDr, flux=f, n=2001)
    assert _quad_mass(prof) == pytest.approx(P, abs=1e-10)  # (3.16)
    assert np.all(np.diff(phi) <= 0) and phi.min() >= 0 and phi.max() <= 1

    # (3.12) S_r F + D_r φ' = 0, by fourth-order finite differences: the residual is at the
    # truncation level and falls as h⁴ (or is already at round-off)
    def residual(n):
        z, phi, _ = steady_profile(P, Sr, Sr / SrDr, flux=f, n=n)
        h = z[1] - z[0]
        d = (-phi[4:] + 8 * phi[3:-1] - 8 * phi[1:-3] + phi[:-4]) / (12 * h)
        return np.max(np.abs(Sr * f.F(phi[2:-2]) + (Sr / SrDr) * d)) / (Sr * 0.25)

    r1, r2 = residual(1001), residual(2001)
    assert r2 < 1e-4
    assert r2 < 1e-9 or r1 / r2 > 10.0, (r1, r2)


def test_cubic_steady_profile_is_314():
    k, P, lam = 0.89, 0.5, 1 / 29.6
    z, phi, prof = steady_profile(P, 1.0, lam, kappa=k, n=41)
    A = A_of(k)
    inner = (phi > 1e-12) & (phi < 1 - 1e-12)
    ph = phi[inner]
    zz = prof.C - lam / (A * (1 - k)) * np.log(ph ** (1 - k) * (1 - k * ph) ** k / (1 - ph))
    assert zz == pytest.approx(z[inner], abs=1e-9)


@settings(max_examples=25, deadline=None)
@given(
    k=st.one_of(st.sampled_from([0.0, 0.5, 1.0]), st.floats(0, 1)),
    P=st.one_of(st.sampled_from([0.0, 1.0]), st.floats(0.01, 0.99)),
    lam=st.floats(0.005, 5.0),
)
def test_property_steady_profile_mass(k, P, lam):
    z, phi, prof = steady_profile(P, 1.0, lam, kappa=k, n=51)
    assert np.all(np.isfinite(phi))
    if P in (0.0, 1.0):
        assert np.all(phi == P)
    else:
        assert _quad_mass(prof) == pytest.approx(P, abs=1e-9)


def test_steady_profile_bad_input():
    for kw, name in [
        (dict(Dr=0.0), "Dr"),
        (dict(Sr=-1.0), "Sr"),
        (dict(n=1), "n"),
        (dict(Phi=1.5), "Phi"),
    ]:
        args = dict(Phi=0.5, Sr=1.0, Dr=0.1, n=11)
        args.update(kw)
        with pytest.raises(ValueError, match=name):
            steady_profile(args["Phi"], args["Sr"], args["Dr"], kappa=0.5, n=args["n"])


# ---------------------------------------------------------------------------------------
# displacements per cycle (eq. 5 of the letter)
# ---------------------------------------------------------------------------------------


def test_displacement_per_cycle_eq5():
    k, Sr = 0.89, 0.015
    phi = np.linspace(0.0, 1.0, 101)
    dl, ds = displacement_per_cycle(phi, Sr, kappa=k)
    A = A_of(k)
    F = A * phi * (1 - phi) * (1 - k * phi)
    inner = slice(1, -1)
    assert dl[inner] == pytest.approx(Sr * F[inner] / (1 - phi[inner]), rel=1e-12)
    assert ds[inner] == pytest.approx(Sr * F[inner] / phi[inner], rel=1e-12)
    # limits: a lone large grain in fines rises at S_r A(1−κ); a lone fine falls at S_r A
    assert dl[-1] == pytest.approx(Sr * A * (1 - k), rel=1e-6)
    assert ds[0] == pytest.approx(Sr * A, rel=1e-6)
    # Fig. 4(c): the large-grain displacement peaks at an intermediate φ for the cubic
    assert 0.2 < phi[np.argmax(dl)] < 0.8
    # ... and is monotone for the quadratic (peak at φ = 1)
    dlq, _ = displacement_per_cycle(phi, Sr, kappa=0.0)
    assert np.all(np.diff(dlq) >= -1e-15)
