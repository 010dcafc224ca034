"""The 2D (x, z, t) solver: breaking-wave formation (part 4 §1.4, fig. 9) and its steady state.

References from outside the solver:
- the exact steady breaking wave of part 4 §2 (segcore.waves, method of characteristics),
  compared in L1 in the wave frame after aligning the (neutral) wave position;
- the exact normally graded inflow solution of part 2 §6: an x-uniform column in a periodic
  box evolves exactly as (4.3) with ξ = t, ψ = z;
- the qualitative history of fig. 9: a monotone interface steepens and breaks, so that
  columns with large particles beneath small ones appear;
- the mass balance ∫φ = initial + net inflow, to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest

from segcore.flux import CubicFlux, QuadraticFlux
from segcore.inflow.graded import graded
from segcore.numerics import kernels
from segcore.numerics.problems import run_problem
from segcore.numerics.reference import cell_mean
from segcore.numerics.solver2d import solve_2d, wave_speed
from segcore.profiles import PROFILES, LinearProfile, make_profile

BACKENDS = ["numpy", "numba"] if kernels.HAVE_NUMBA else ["numpy"]


@pytest.fixture(autouse=True, params=BACKENDS)
def backend(request, monkeypatch):
    """Every test of this file runs on both kernel backends (``SEGCORE_KERNELS``)."""
    monkeypatch.setenv("SEGCORE_KERNELS", request.param)
    return request.param


def test_wave_speed_is_the_mean_speed_113():
    prof = LinearProfile(0.5)
    # u = 0.5 + z: mean over [0.1, 0.9] is 0.5 + 0.5
    assert wave_speed(prof, 0.9, 0.1) == pytest.approx(1.0, rel=1e-14)
    with pytest.raises(ValueError, match="Hdown"):
        wave_speed(prof, 0.2, 0.4)


def test_x_uniform_column_follows_exact_graded_solution():
    nz, nx, psiA, t = 200, 4, 0.5, 0.8
    phi0 = np.repeat(cell_mean(lambda z: (z > psiA).astype(float), nz, 0, 1)[:, None], nx, 1)
    r = solve_2d(CubicFlux(0.9), LinearProfile(0.5), 1.0, t, nx, nz, bc="periodic", phi0=phi0)
    ref = cell_mean(lambda z: graded(psiA, 1.0, gamma=0.9).phi(t, z), nz, 0, 1)
    for j in range(nx):
        # the semi-shock structure converges like Δz^0.85 (test_numerics_convergence)
        assert np.sum(np.abs(r.phi[:, j] - ref)) / nz < 5e-3
        np.testing.assert_allclose(r.phi[:, j], r.phi[:, 0], rtol=0, atol=1e-14)
    assert abs(r.mass_drift) < 1e-13


@pytest.mark.parametrize("bc", ["belt", "periodic"])
@pytest.mark.parametrize("name", sorted(PROFILES))
def test_mass_balance_and_bounds_for_every_profile(bc, name):
    prof = make_profile(name)  # every registered profile has default parameters
    r = solve_2d(QuadraticFlux(), prof, 1.0, 0.6, 40, 20, bc=bc, Dr=0.01)
    assert abs(r.mass_drift) < 1e-12
    assert r.min_phi >= 0.0 and r.max_phi <= 1.0  # exactly: the bounds of (1.1)
    assert np.all(np.isfinite(r.phi))


def test_breaking_wave_solve_stays_in_0_1_exactly_and_conserves_mass():
    # used to give min_phi = -4.5e-101 (round-off of the MUSCL reconstruction next to an
    # empty cell); 0 <= phi <= 1 holds for the exact equation, and mass = initial + inflow
    out = run_problem("breaking-wave", gamma=0.9, alpha=0.5, Sr=1.0, t=1.0, n=32)
    assert out["min_phi"] >= 0.0 and out["max_phi"] <= 1.0
    assert abs(out["mass_drift"]) <= 1e-12
    prof = LinearProfile(0.5)
    r = solve_2d(CubicFlux(0.9), prof, 1.0, 1.0, 64, 32, Hup=0.9, Hdown=0.1)
    assert r.min_phi >= 0.0 and r.max_phi <= 1.0
    assert abs(r.mass_drift) <= 1e-12
    assert abs(r.history["flushed"]) <= 1e-12 * r.mass0  # flushing is below round-off


def test_flush_leaves_real_bound_violations_visible():
    from segcore.numerics.solver2d import _flush_roundoff

    up = np.nextafter(1.0, 2.0)  # 1 + ε
    phi = np.array([-1e-113, -1e-3, 0.5, up, 1.0 + 1e-3])
    comp = np.full_like(phi, 1e-20)
    change = _flush_roundoff(phi, comp)
    assert phi.tolist() == [0.0, -1e-3, 0.5, 1.0, 1.0 + 1e-3]
    assert change == pytest.approx(1e-113 + (1.0 - up), abs=1e-30)
    assert comp.tolist() == [0.0, 1e-20, 1e-20, 0.0, 1e-20]


def test_monotone_interface_breaks():
    """Fig. 9: the interface steepens, breaks and forms a recirculation zone (t ≈ 1.5)."""
    r = solve_2d(QuadraticFlux(), LinearProfile(0.0), 1.0, 1.5, 120, 60, x0=-1, x1=1,
                 snapshots=3)  # fmt: skip
    phis = r.history["phi"]  # t = 0, 0.5, 1, 1.5

    def overturned(phi):  # some column has small particles above large ones by > 0.5
        return np.max(np.maximum.accumulate(phi[::-1], axis=0)[::-1] - phi) > 0.5

    # at t = 0 every column is small below, large above: φ never increases upwards
    assert not overturned(phis[0]) and np.all(np.diff(phis[0], axis=0) <= 1e-12)
    assert not overturned(phis[1])  # steepening, not yet broken
    assert overturned(phis[-1])


@pytest.mark.parametrize("gamma", [0.0, 0.9], ids=["convex-lens", "lens-tail"])
def test_long_time_state_is_the_exact_breaking_wave(gamma):
    r = run_problem("breaking-wave", n=24, gamma=gamma, alpha=0.5, Sr=1.0, t=40.0)
    assert r["structure"] == ("convex-lens" if gamma == 0 else "lens-tail")
    assert r["l1_error"] < 0.02
    assert abs(r["mass_drift"]) < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("gamma", [0.0, 0.65, 0.9])
def test_breaking_wave_error_falls_with_refinement(gamma):
    e = [run_problem("breaking-wave", n=n, gamma=gamma, alpha=0.5, Sr=1.0, t=60.0)["l1_error"]
         for n in (24, 48)]  # fmt: skip
    assert e[1] < e[0] / 1.6, e
