"""The bracketed root finder (segcore.roots) against closed forms and scipy's brentq."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import optimize

from segcore.flux import vbisect
from segcore.roots import anderson_bjorck, bracketed_root


def test_square_roots_to_rounding():
    c = np.linspace(0.0, 4.0, 1001)
    x = bracketed_root(lambda x: x * x - c, np.zeros_like(c), np.full_like(c, 2.0))
    assert np.max(np.abs(x - np.sqrt(c))) <= 2e-15  # xtol = 1e-15 plus rounding


def test_agrees_with_brentq_on_a_nonlinear_family():
    k = np.linspace(0.1, 5.0, 50)
    f = lambda x: np.tanh(k * (x - 0.3)) + 0.2 * x**3 - 0.1  # noqa: E731
    x = vbisect(f, np.full_like(k, -2.0), np.full_like(k, 2.0))
    ref = [optimize.brentq(lambda t, kk=kk: np.tanh(kk * (t - 0.3)) + 0.2 * t**3 - 0.1, -2, 2,
                           xtol=1e-15) for kk in k]  # fmt: skip
    assert np.max(np.abs(x - ref)) < 1e-14


def test_few_evaluations_and_the_index_interface():
    calls = []

    def g(s, idx):
        calls.append(idx.size)
        return np.exp(s) - 2.0 - 0.0 * idx

    x = anderson_bjorck(g, np.zeros(100), np.ones(100), xtol=1e-15)
    assert np.allclose(x, np.log(2.0), atol=1e-15, rtol=0)
    assert len(calls) <= 14  # superlinear: bisection would need about 50


def test_ends_without_a_sign_change_and_infinite_residuals():
    # ψ(1) − 1 = −1e-16 by rounding: the end with the smaller residual is returned
    x = bracketed_root(lambda z: z - 1.0 - 1e-16, np.array([0.0]), np.array([1.0]))
    assert x[0] == 1.0
    # an infinite residual at one end (only its sign is usable): the root is still found
    with np.errstate(divide="ignore"):
        x = bracketed_root(lambda p: np.where(p < 1.0, 1.0 / (1.0 - p), np.inf) - 4.0,
                           np.array([0.0]), np.array([1.0]))  # fmt: skip
    assert x[0] == pytest.approx(0.75, abs=1e-14)
    # exact zeros at the ends
    assert bracketed_root(lambda z: z, np.array([0.0]), np.array([1.0]))[0] == 0.0
