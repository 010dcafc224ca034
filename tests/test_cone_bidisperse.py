"""Bidisperse spreading on a cone, (5.84)–(5.85): invariants, limits and an exact steady state."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

from segcore.cone.bidisperse import (
    MAX_WORK,
    BidisperseConfig,
    BidisperseSimulation,
    MixedFriction,
    simulate_bidisperse,
    small_flux_fraction,
    steady_concentration,
    work_estimate,
)
from segcore.cone.material import table_a_material
from segcore.cone.simulation import ConeSimConfig, ConeSimulation

BASE = ConeSimConfig(Q=15e-6, t_end=2.0, n=50, R=0.2, dt_out=1.0)


@lru_cache(maxsize=16)
def _run(alpha=0.0, dzeta_deg=2.0, phi0=0.7, base=BASE):
    cfg = BidisperseConfig(base, phi0, alpha, float(np.radians(dzeta_deg)))
    return BidisperseSimulation(cfg).run_bidisperse()


@lru_cache(maxsize=1)
def _mono():
    return ConeSimulation(BASE).run()


@pytest.mark.parametrize(("alpha", "order"), [(0.0, 2), (0.5, 2), (0.0, 1)])
def test_each_phase_conserved_and_bounded(alpha, order):
    from dataclasses import replace

    res = _run(alpha, base=replace(BASE, order=order))
    assert res.mass_error_small < 1e-13
    assert res.mass_error_large < 1e-13
    phi = res.phi[np.isfinite(res.phi)]
    assert phi.min() >= 0.0 and phi.max() <= 1.0
    wet = res.h > 1e-9
    # each phase's volume: η ≥ 0 and h − η ≥ 0 in every wet cell
    eta = np.where(wet, res.phi, 0.0) * res.h
    assert eta.min() >= 0.0 and (res.h - eta).min() >= 0.0


def test_monodisperse_limit_gives_the_monodisperse_thickness():
    """Equal phases (Δζ = 0): h and ū are those of ConeSimulation, bit for bit."""
    res = _run(alpha=0.0, dzeta_deg=0.0)
    mono = _mono()
    np.testing.assert_array_equal(res.t, mono.t)
    np.testing.assert_array_equal(res.h, mono.h)
    np.testing.assert_array_equal(res.u, mono.u)
    # the concentration is then passive but still segregates: large grains lead
    assert res.phi_front[-1] < res.phi_source[-1]


@pytest.mark.parametrize("alpha", [0.0, 0.3, 0.6])
def test_gate_region_reaches_the_exact_steady_concentration(alpha):
    """r q w(φ̄) = const behind the front: w(φ̄) = φ₀ (independent of the solver)."""
    res = _run(alpha)
    target = steady_concentration(0.7, alpha)
    assert small_flux_fraction(target, alpha) == pytest.approx(0.7, rel=1e-12)
    assert target > 0.7  # the slower small grains are enriched in the depth average
    assert res.phi_source[-1] == pytest.approx(target, abs=2e-3)


def test_large_grains_at_a_more_frictional_front():
    res = _run(alpha=0.0, dzeta_deg=2.0)
    mono = _mono()
    assert np.all(res.phi_front[1:] < 0.5 * res.phi_source[1:])
    assert np.all(res.mu_front[1:] > res.mu_source[1:])
    # the frictional front lags the monodisperse one
    assert res.r_front[-1] < mono.r_front[-1]
    # more fines through the gate → φ̄ at the source follows
    rich = _run(alpha=0.0, phi0=0.9)
    assert rich.phi_source[-1] > res.phi_source[-1]


def test_mixed_friction_interpolates_the_two_laws():
    s = table_a_material()
    big = s.with_(zeta1=s.zeta1 + 0.03, zeta2=s.zeta2 + 0.03, zeta3=s.zeta3 + 0.03)
    h = np.array([2e-4, 8e-4, 2e-3, 3e-3])
    Fr = np.array([0.0, 0.05, 0.3, 1.0])
    for phi in (0.0, 1.0):
        mix = MixedFriction(s, big, np.full(4, phi))
        ref = s if phi == 1.0 else big
        np.testing.assert_allclose(mix.mu_basal(h, Fr), ref.mu_basal(h, Fr), rtol=1e-14)
        np.testing.assert_allclose(mix.mu_start(h), ref.mu_start(h), rtol=1e-14)
    half = MixedFriction(s, big, np.full(4, 0.5)).mu_basal(h, Fr)
    np.testing.assert_allclose(half, 0.5 * (s.mu_basal(h, Fr) + big.mu_basal(h, Fr)), rtol=1e-12)


def test_work_is_declared_and_respected():
    cells, steps = work_estimate(BidisperseConfig(BASE))
    res = _run()
    assert res.work == (cells, steps) and cells == BASE.n
    assert res.steps <= steps and not res.cancelled
    big = ConeSimConfig(Q=15e-6, t_end=200.0, n=4000)
    with pytest.raises(ValueError, match="t_end"):
        BidisperseSimulation(BidisperseConfig(big))
    assert work_estimate(BidisperseConfig(big))[1] * 4000 > MAX_WORK


@pytest.mark.parametrize(
    ("kw", "name"),
    [({"phi0": 1.5}, "phi0"), ({"alpha": 1.0}, "alpha"), ({"dzeta_deg": 7.0}, "dzeta"),
     ({"dzeta_deg": 4.9}, "dzeta")],
)  # fmt: skip
def test_bad_mixture_parameters(kw, name):
    with pytest.raises(ValueError, match=name):
        simulate_bidisperse(15e-6, 1.0, n=40, **kw)
