"""The bracketed root finders (segcore.flux.vbisect, segcore.roots) against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import optimize

from segcore.flux import vbisect
from segcore.roots import anderson_bjorck


def test_vbisect_square_roots_to_rounding():
    c = np.linspace(0.0, 4.0, 1001)
    x = vbisect(lambda x: x * x - c, np.zeros_like(c), np.full_like(c, 2.0))
    assert np.max(np.abs(x - np.sqrt(c))) <= 2e-15  # xtol = 1e-15 (1 + |x|) plus rounding


def test_vbisect_agrees_with_brentq_on_a_nonlinear_family():
    k = np.linspace(0.1, 5.0, 50)
    f = lambda x: np.tanh(k * (x - 0.3)) + 0.2 * x**3 - 0.1  # noqa: E731
    x = vbisect(f, np.full_like(k, -2.0), np.full_like(k, 2.0))
    ref = [optimize.brentq(lambda t, kk=kk: np.tanh(kk * (t - 0.3)) + 0.2 * t**3 - 0.1, -2, 2,
                           xtol=1e-15) for kk in k]  # fmt: skip
    assert np.max(np.abs(x - ref)) < 1e-14


def test_anderson_bjorck_few_evaluations_and_the_index_interface():
    calls = []

    def g(s, idx):
        calls.append(idx.size)
        return np.exp(s) - 2.0 - 0.0 * idx

    x = anderson_bjorck(g, np.zeros(100), np.ones(100), xtol=1e-15)
    assert np.allclose(x, np.log(2.0), atol=1e-15, rtol=0)
    assert len(calls) <= 14  # superlinear: bisection would need about 50


def test_waves_use_the_same_solver():
    from segcore.waves._roots import illinois

    assert illinois is anderson_bjorck
    x = illinois(lambda s, i: s**3 - 0.5, np.zeros(3), np.ones(3))
    assert x == pytest.approx(np.full(3, 0.5 ** (1 / 3)), abs=1e-13)
