"""Axisymmetric depth-averaged cone simulation (§5.4 made time-dependent): invariants and limits."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from segcore.cone.material import table_a_material
from segcore.cone.simulation import ConeSimConfig, ConeSimulation, simulate
from segcore.cone.steady import SteadyCone

M = table_a_material()


@pytest.mark.parametrize("order", [1, 2])
def test_mass_conservation_and_positivity(order):
    Q = 20e-6
    V = 40e-6  # the hopper empties at t = 2 s, inside the run
    res = simulate(Q, 4.0, n=120, order=order, V=V, dt_out=0.25)
    assert res.mass_error < 1e-12
    # the gate delivered exactly the hopper's volume (per radian)
    assert res.mass_in == pytest.approx(V / (2 * np.pi), rel=1e-12)
    assert res.mass + res.mass_out == pytest.approx(V / (2 * np.pi), rel=1e-12)
    assert res.min_h >= 0.0
    assert np.all(np.isfinite(res.h)) and np.all(np.isfinite(res.u))
    assert np.all(np.diff(res.r_front) >= -1e-12)  # the front never retreats


def test_mass_in_before_switch_off():
    res = simulate(15e-6, 1.5, n=80, dt_out=0.5)
    assert res.mass_in == pytest.approx(15e-6 * 1.5 / (2 * np.pi), rel=1e-12)
    assert res.mass == pytest.approx(res.mass_in - res.mass_out, rel=1e-12)


def test_convergence_with_refinement():
    rf = [simulate(20e-6, 8.0, n=n, R=0.3).r_front[-1] for n in (50, 100, 200)]
    d1, d2 = abs(rf[1] - rf[0]), abs(rf[2] - rf[1])
    assert d2 < d1 / 1.5  # errors shrink at better than first order... observed ≈ 2.4
    p = np.log2(d1 / d2)
    richardson = d2 / (2**p - 1)  # error estimate of the finest run
    assert richardson / rf[2] < 0.01


def test_far_field_steady_state_matches_559():
    Q = 30e-6
    res = simulate(Q, 45.0, n=150, V=1.0, dt_out=5.0)
    s = SteadyCone(Q)
    r = res.r
    h_end, h_prev = res.h[-1], res.h[-2]
    far = (r > 0.25) & (r < 0.47)
    np.testing.assert_allclose(h_end[far], h_prev[far], rtol=1e-6)  # steady
    np.testing.assert_allclose(h_end[far], s.h(r[far]), rtol=0.015)
    # the departure from (5.59) is an O(h/r) correction: it shrinks downstream
    dev = np.abs(h_end / s.h(r) - 1)
    assert (
        dev[np.searchsorted(r, 0.45)] < dev[np.searchsorted(r, 0.3)] < dev[np.searchsorted(r, 0.15)]
    )
    slope = np.polyfit(np.log(r[far]), np.log(h_end[far]), 1)[0]
    assert slope == pytest.approx(-0.4, abs=0.02)
    flux = r * h_end * res.u[-1]
    np.testing.assert_allclose(flux[far], Q / (2 * np.pi), rtol=0.005)


def _released_layer(h0, u0, n=200):
    sim = ConeSimulation(ConeSimConfig(Q=1e-6, t_end=1.0, n=n, R=0.3), source=False)
    sel = (sim.rc > 0.1) & (sim.rc < 0.2)
    sim.h[sel] = h0
    sim.q[sel] = h0 * u0
    return sim


def test_layer_below_h_stop_stops_and_stays_stopped():
    h0 = 0.8 * M.h_stop
    sim = _released_layer(h0, 0.03)
    m0 = sim.mass()
    sim.run(t_end=2.0)
    assert np.all(sim.q == 0.0)
    frozen_h = sim.h.copy()
    res = sim.run(t_end=5.0)
    np.testing.assert_array_equal(sim.h, frozen_h)  # exactly, not approximately
    assert np.all(sim.q == 0.0)
    assert sim.mass() == pytest.approx(m0, rel=1e-13)
    assert np.all(res.u == 0.0)


def test_static_threshold_between_h_stop_and_h_start():
    # a uniform layer at rest covering the whole cone, thinner than h_start: friction holds it
    # exactly (a finite layer in this metastable range is unzipped from its edges instead)
    for h0, moves in ((0.5 * (M.h_stop + M.h_start), False), (1.3 * M.h_start, True)):
        sim = ConeSimulation(ConeSimConfig(Q=1e-6, t_end=1.0, n=100, R=0.3), source=False)
        sim.h[:] = h0
        sim.run(t_end=0.5)
        if moves:
            assert np.abs(sim.q).max() > 0
        else:
            assert np.all(sim.q == 0.0)
            np.testing.assert_array_equal(sim.h, h0)


def test_progress_and_cancel():
    seen = []
    ev = threading.Event()

    def progress(f):
        seen.append(f)
        if f >= 0.3:
            ev.set()

    res = simulate(20e-6, 10.0, n=80, dt_out=0.5, progress=progress, cancel=ev.is_set)
    assert res.cancelled
    assert res.t[-1] < 10.0
    assert seen and seen == sorted(seen)


def test_r_thin_brackets_steady_theory():
    # the simulated thinning radius lies within 15% of (5.63) with h_start
    Q = 25e-6
    res = simulate(Q, 12.0, n=150)
    rc = SteadyCone(Q).r_crit()
    assert res.r_thin is not None
    assert abs(res.r_thin - rc) / rc < 0.15


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"Q": 0.0}, "Q"),
        ({"Q": -1e-6}, "Q"),
        ({"t_end": -1.0}, "t"),
        ({"n": 5}, "n"),
        ({"r0": -0.01}, "r0"),
        ({"R": 0.01}, "R"),
        ({"V": 0.0}, "V"),
        ({"cfl": 0.9}, "cfl"),
    ],
)
def test_bad_config(kw, name):
    base = {"Q": 1e-5, "t_end": 1.0}
    base.update(kw)
    with pytest.raises(ValueError, match=name):
        ConeSimConfig(**base)


def test_conical_metric_delivers_the_hopper_volume():
    V = 30e-6
    res = simulate(20e-6, 2.5, n=80, V=V, metric="cone")
    # per-radian volumes in r dr; the cone surface element is r cos ζ dr dθ
    assert 2 * np.pi * np.cos(M.zeta) * res.mass_in == pytest.approx(V, rel=1e-12)
    assert res.mass_error < 1e-12
    with pytest.raises(ValueError, match="metric"):
        ConeSimConfig(Q=1e-5, t_end=1.0, metric="flat")
