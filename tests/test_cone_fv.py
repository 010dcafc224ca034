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
