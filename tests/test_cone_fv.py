"""Finite-volume pieces of the cone model: HLL consistency, dry states, gate inflow state."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segcore.cone.fv import gate_depth, hll_flux, hoop, minmod, physical_flux, reconstruct

GN = 9.81 * np.cos(np.radians(28.6))


@settings(max_examples=40, deadline=None)
@given(st.floats(1e-5, 5e-3), st.floats(-0.3, 0.3))
def test_hll_consistent(h, u):
    a = np.array([h])
    b = np.array([u])
    fh, fq, _ = hll_flux(a, b, a, b, GN, 1e-9)
    ph, pq = physical_flux(a, b, GN)
    assert fh[0] == pytest.approx(ph[0], rel=1e-12, abs=1e-18)
    assert fq[0] == pytest.approx(pq[0], rel=1e-12, abs=1e-18)


def test_hll_dry_states():
    z = np.zeros(1)
    fh, fq, s = hll_flux(z, z, z, z, GN, 1e-9)
    assert fh[0] == 0.0 and fq[0] == 0.0 and s[0] == 0.0
    # a layer at rest next to a dry cell spills mass into it (dam break, left to right)
    fh, _, _ = hll_flux(np.array([1e-3]), z, z, z, GN, 1e-9)
    assert fh[0] > 0


def test_minmod_and_reconstruction_positive():
    assert minmod(np.array([1.0, -1.0, 2.0]), np.array([2.0, 1.0, 0.5])).tolist() == [1.0, 0.0, 0.5]
    h = np.array([0.0, 0.0, 1e-3, 2e-3, 0.5e-3, 0.0])
    u = np.zeros_like(h)
    hL, _, hR, _, _ = reconstruct(h, u, 2, 1e-9)
    assert np.all(hL >= 0) and np.all(hR >= 0)


def test_hoop_exact_for_linear_profile():
    # ∫ ½g'(h + sξ)² dξ over ξ ∈ (−½, ½), times Δr
    h, s, dr = 1.2e-3, 0.3e-3, 2e-3
    xi = np.linspace(-0.5, 0.5, 20001)
    ref = np.trapezoid(0.5 * GN * (h + s * xi) ** 2, xi) * dr
    assert hoop(np.array([h]), np.array([s]), GN, dr)[0] == pytest.approx(ref, rel=1e-8)


@settings(max_examples=30, deadline=None)
@given(st.floats(1e-6, 1e-4), st.floats(1e-4, 4e-3), st.floats(0.0, 0.1))
def test_gate_depth_keeps_invariant(q, h0, u0):
    hb = gate_depth(q, GN, h0, u0)
    hc = (q * q / GN) ** (1 / 3)
    assert hb >= hc * (1 - 1e-12)
    if hb > hc * (1 + 1e-9):  # subcritical: the outgoing invariant is carried to the gate
        lhs = q / hb - 2 * np.sqrt(GN * hb)
        assert lhs == pytest.approx(u0 - 2 * np.sqrt(GN * h0), abs=1e-10)


def _viscous_part(n, a):
    """Relative max error of the discrete viscous term for u ∝ r^a on a uniform layer."""
    from segcore.cone.simulation import ConeSimConfig, ConeSimulation

    sims = [
        ConeSimulation(ConeSimConfig(Q=1e-5, t_end=1.0, n=n, viscous=v), source=False)
        for v in (True, False)
    ]
    out = []
    for sim in sims:
        h = np.full(n, 1e-3)
        q = h * 0.01 * (sim.rc / 0.1) ** a
        frozen = np.zeros(n - 1, dtype=bool)
        out.append(sim._rhs(h, q, frozen, False)[1])
    sim = sims[0]
    # (5.74) with ∂_θ = 0: (1/r)∂_r(ν h^{3/2} r ∂_r u) − ν h^{3/2} u/r² = ν h^{3/2}(a² − 1) u/r²
    u = 0.01 * (sim.rc / 0.1) ** a
    exact = sim.visc * 1e-3**1.5 * (a * a - 1) * u / sim.rc**2
    inner = slice(2, -2)
    return np.abs(out[0] - out[1] - exact)[inner].max() / np.abs(exact[inner]).max()


def test_viscous_term_second_order():
    # observed orders 1.57, 1.75, 1.86, 1.93 for n = 50 → 800 (the limit is 2)
    e1, e2 = _viscous_part(200, 2.5), _viscous_part(400, 2.5)
    assert e2 < 1e-4
    assert np.log2(e1 / e2) == pytest.approx(2.0, abs=0.25)
