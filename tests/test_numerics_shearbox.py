"""The time-dependent shear-box solver against part 3 (van der Vaart et al. 2015), §3.2.

- the long-time state against the steady segregation–remixing balance (3.12), computed here
  independently by shooting on the ODE S_r F(φ) + D_r φ_ẑ = 0 with the mass constraint
  (3.16), for the quadratic and the cubic of the paper (κ = 0.89, S_r/D_r = 29.6);
- the closed form (3.14) used by ``segcore.numerics.reference`` against the same ODE;
- the non-diffuse limit against the segregation time (3.10) and the exact graded solution
  ((3.6) of part 3 is (4.3) of part 2 with ξ = t̂/H, ψ = ẑ/H);
- conservation of ∫ φ dẑ (3.16) to 1e-12 over long runs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, optimize

from segcore.flux import CubicFlux, QuadraticFlux
from segcore.inflow.graded import graded
from segcore.numerics import kernels
from segcore.numerics.reference import cell_mean, steady_profile_cells
from segcore.numerics.shearbox import box_height, solve_shearbox

BACKENDS = ["numpy", "numba"] if kernels.HAVE_NUMBA else ["numpy"]


@pytest.fixture(autouse=True, params=BACKENDS)
def backend(request, monkeypatch):
    """Every test of this file runs on both kernel backends (``SEGCORE_KERNELS``)."""
    monkeypatch.setenv("SEGCORE_KERNELS", request.param)
    return request.param


H = box_height(30.0)


def test_box_height_is_one_over_tan_theta():
    assert H == pytest.approx(math.sqrt(3.0), rel=1e-15)
    with pytest.raises(ValueError, match="theta_max"):
        box_height(90.0)


def ode_steady(flux, Sr, Dr, Phi, n):
    """Cell averages of the steady state by shooting on φ(0) (independent reference)."""

    def solve(pb):
        return integrate.solve_ivp(
            lambda z, p: -(Sr / Dr) * flux.F(p), [0, H], [pb], rtol=1e-12, atol=1e-14,
            dense_output=True,
        )  # fmt: skip

    z = np.linspace(0, H, 4001)

    def mass(pb):
        return integrate.simpson(solve(pb).sol(z)[0], x=z) - Phi * H

    pb = optimize.brentq(mass, 0.3, 1 - 1e-13, xtol=1e-15)
    sol = solve(pb)
    return cell_mean(lambda zz: sol.sol(zz.ravel())[0].reshape(zz.shape), n, 0.0, H, sub=2)


@pytest.mark.parametrize("flux", [QuadraticFlux(), CubicFlux(0.89)], ids=["quadratic", "cubic"])
def test_closed_form_steady_profile_matches_ode(flux):
    Sr, Dr, Phi = 0.03, 0.03 / 29.6, 0.5
    a = steady_profile_cells(flux, Sr, Dr, Phi, H, 80)
    b = ode_steady(flux, Sr, Dr, Phi, 80)
    assert np.max(np.abs(a - b)) < 1e-6


@pytest.mark.parametrize(
    ("flux", "Sr_over_Dr"), [(QuadraticFlux(), 20.9), (CubicFlux(0.89), 29.6)],
    ids=["quadratic", "cubic"],
)  # fmt: skip
def test_long_time_state_is_the_steady_profile(flux, Sr_over_Dr):
    """Second-order convergence of the t̂ → ∞ state to the balance (3.12)."""
    Sr = 0.03
    Dr = Sr / Sr_over_Dr
    errs = []
    for n in (40, 80):
        r = solve_shearbox(flux, Sr, Dr, 0.5, 2500.0, n)
        ref = ode_steady(flux, Sr, Dr, 0.5, n)
        errs.append(np.sum(np.abs(r.phi - ref)) * H / n)
        assert abs(r.mass_drift) < 1e-13
        assert r.min_phi >= 0.0 and r.max_phi <= 1.0
    assert errs[1] < 1.5e-3
    assert errs[0] / errs[1] > 3.0, errs  # second order on the smooth steady profile


def test_nondiffuse_box_is_graded_inflow_and_segregates_at_ts():
    """D_r = 0, quadratic: t̂_s = H (√(1−Φ) + √Φ)²/S_r ((3.10), box of height H)."""
    Sr, Phi = 0.5, 0.3
    ts = H * (math.sqrt(1 - Phi) + math.sqrt(Phi)) ** 2 / Sr
    n = 400
    sol = graded(1.0 - Phi, Sr, gamma=0.0)
    final = cell_mean(lambda z: (z < Phi * H).astype(float), n, 0.0, H)
    dist = []
    for t in (0.8 * ts, 1.2 * ts):
        r = solve_shearbox(QuadraticFlux(), Sr, 0.0, Phi, t, n)
        ref = cell_mean(lambda z, t=t: sol.phi(t / H, z / H), n, 0.0, H)
        assert np.sum(np.abs(r.phi - ref)) * H / n < 2e-3
        dist.append(np.sum(np.abs(r.phi - final)) * H / n)
    assert dist[0] > 0.01  # not yet segregated
    assert dist[1] < 1e-3  # segregated (the step smeared over a few cells)


def _long_box(steps: int):
    flux, Sr, Dr, n = CubicFlux(0.89), 1.0, 0.05, 8
    dz = H / n
    t_end = steps * 0.5 * dz / (Sr * flux.max_abs_dF)  # the step is CFL-limited at ν = 0.5
    return solve_shearbox(flux, Sr, Dr, 0.4, t_end, n, cfl=0.5, initial="graded")


def test_mass_conserved_over_2e4_steps():
    r = _long_box(20_000)
    assert r.steps >= 20_000
    assert abs(r.mass_drift) < 1e-12
    assert r.min_phi >= 0.0 and r.max_phi <= 1.0


@pytest.mark.slow
def test_mass_conserved_over_1e6_steps():
    r = _long_box(1_000_000)
    assert r.steps >= 1_000_000
    assert abs(r.mass_drift) < 1e-12
    assert np.all(np.isfinite(r.phi))


@pytest.mark.parametrize("kappa", [0.0, 0.89])
def test_agrees_with_segcore_shearbox_after_rescaling_the_height(kappa):
    """segcore.shearbox works on 0 ≤ ẑ ≤ 1 as (3.3) is printed; the box here is H = 1/tan θ_max.

    With ẑ = H ẑ′ the balance (3.12) becomes S_r F + (D_r/H) φ_ẑ′ = 0, so the steady profile
    on [0, H] is the unit-height one with D_r/H, and the non-diffuse t̂_s scales with H.
    """
    from segcore import shearbox as sb

    Sr, Dr, Phi, n = 0.03, 0.03 / 29.6, 0.5, 80
    r = solve_shearbox(CubicFlux(kappa), Sr, Dr, Phi, 2500.0, n)
    z1, phi1, _ = sb.steady_profile(Phi, Sr, Dr / H, kappa=kappa, n=4001)
    ref = np.interp(r.history["z"] / H, z1, phi1)  # point values at the cell centres
    assert np.sum(np.abs(r.phi - ref)) * H / n < 2e-3
    # unit height: t̂_s(Φ) = ξ_F(ψ_A = 1 − Φ) ((3.6) is (4.3)); the box here needs H t̂_s
    ts = sb.segregation_time(0.3, 0.5, kappa=kappa)
    assert ts == pytest.approx(graded(0.7, 0.5, gamma=kappa).values["xi_F"], rel=1e-9)
