"""Flux functions against the reference's closed forms (part 2 §3, part 3 (3.5)) and invariants."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import optimize

from segcore.flux import FLUXES, CubicFlux, CustomFlux, Flux, QuadraticFlux, make_flux

mp.mp.dps = 40


def A_35(g: float) -> float:
    """Part 3 (3.5), evaluated in 40-digit arithmetic (no cancellation issue)."""
    g = mp.mpf(g)
    den = 4 * (-2 * g**3 + 3 * g**2 + 3 * g - 2 + 2 * (g**2 - g + 1) ** mp.mpf(1.5))
    return float(27 * g**2 / den)


ALL = [make_flux(name, **defaults) for name, (_, defaults) in FLUXES.items()]
IDS = list(FLUXES)


class _Wrapped(Flux):
    """The cubic through the generic numerical fallbacks only."""

    name = "wrapped"

    def __init__(self, gamma: float) -> None:
        super().__init__()
        self._c = CubicFlux(gamma)

    def F(self, phi):
        return self._c.F(phi)


@pytest.mark.parametrize("gamma", [1e-6, 1e-3, 0.1, 0.35, 0.5, 0.65, 0.9, 1.0])
def test_cubic_normalisation_matches_3_5(gamma):
    assert CubicFlux(gamma).A == pytest.approx(A_35(gamma), rel=1e-12)


def test_gamma_zero_is_quadratic_without_0_over_0():
    c = CubicFlux(0.0)
    phi = np.linspace(0, 1, 101)
    np.testing.assert_allclose(c.F(phi), phi * (1 - phi), rtol=0, atol=1e-15)
    assert c.A == 1.0
    # series: A_γ = 1 + γ/2 + O(γ²) (expansion of (3.5) about 0)
    for g in [1e-12, 1e-9, 1e-7]:
        assert CubicFlux(g).A == pytest.approx(1 + g / 2, rel=1e-12)
        assert math.isfinite(CubicFlux(g).phi_max)


@pytest.mark.parametrize("flux", ALL, ids=IDS)
def test_class_constraints(flux):
    """F(0) = F(1) = 0 (2.13), F > 0 inside, max 1/4 at φ_max ∈ (0, 1/2] (part 2 §3)."""
    phi = np.linspace(0, 1, 20001)
    F = flux.F(phi)
    assert abs(F[0]) < 1e-15 and abs(F[-1]) < 1e-15
    assert np.all(F[1:-1] > 0)
    res = optimize.minimize_scalar(
        lambda p: -float(flux.F(p)), bounds=(0, 1), method="bounded", options={"xatol": 1e-12}
    )
    assert -res.fun == pytest.approx(0.25, rel=1e-10)
    assert flux.phi_max == pytest.approx(res.x, abs=1e-6)
    assert 0 < flux.phi_max <= 0.5 + 1e-12
    # at most one inflexion in (φ_max, 1)
    d2 = flux.d2F(np.linspace(flux.phi_max, 1, 5001))
    assert np.count_nonzero(np.diff(np.sign(d2)) != 0) <= 1


@pytest.mark.parametrize("flux", ALL, ids=IDS)
def test_derivatives_match_finite_differences(flux):
    phi = np.linspace(0.01, 0.99, 97)
    h = 1e-6
    fd1 = (flux.F(phi + h) - flux.F(phi - h)) / (2 * h)
    np.testing.assert_allclose(flux.dF(phi), fd1, rtol=1e-7, atol=1e-8)
    fd2 = (flux.dF(phi + h) - flux.dF(phi - h)) / (2 * h)
    np.testing.assert_allclose(flux.d2F(phi), fd2, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("flux", ALL, ids=IDS)
def test_special_points_satisfy_their_definitions(flux):
    if flux.convex:
        assert flux.phi_crit is None and flux.phi_D is None
        return
    pc, pd, pi = flux.phi_crit, flux.phi_D, flux.phi_inf
    # (3.3): (1 − φ_crit) F′(φ_crit) + F(φ_crit) = 0
    assert (1 - pc) * flux.dF(pc) + flux.F(pc) == pytest.approx(0, abs=1e-12)
    # (3.9): the chord from φ_D to 1 is tangent at 1
    assert flux.chord(pd, 1.0) == pytest.approx(float(flux.dF(1.0)), abs=1e-11)
    assert abs(float(flux.d2F(pi))) < 1e-9
    assert flux.phi_max < pc < pi <= 1 and 0 <= pd < pc
    # (3.6) for a range of φ ∈ [φ_inf, 1]
    phi = np.linspace(pi, 1, 11)
    img = flux.image(phi)
    np.testing.assert_allclose(flux.dF(img), flux.chord(img, phi), atol=1e-11)


@pytest.mark.parametrize("gamma", [0.5, 0.51, 0.65, 0.9, 1.0])
def test_cubic_closed_forms_3_5_to_3_9(gamma):
    c = CubicFlux(gamma)
    assert c.phi_inf == pytest.approx((1 + gamma) / (3 * gamma), rel=1e-14)  # (3.5)
    assert c.phi_crit == pytest.approx(1 / (2 * gamma), rel=1e-14)  # (3.8)
    assert c.phi_D == pytest.approx((1 - gamma) / gamma, rel=1e-14, abs=1e-15)  # (3.9)
    phi = np.linspace(c.phi_inf, 1, 7)
    np.testing.assert_allclose(c.image(phi), 0.5 * ((1 + gamma) / gamma - phi), rtol=1e-14)


def test_reference_number_phi_inf_at_0_9():
    assert round(CubicFlux(0.9).phi_inf, 3) == 0.704  # part 2 §3 / fig. 3


@pytest.mark.parametrize("gamma", [0.55, 0.75, 0.9, 1.0])
def test_generic_fallbacks_reproduce_cubic_closed_forms(gamma):
    c, w = CubicFlux(gamma), _Wrapped(gamma)
    assert w.phi_max == pytest.approx(c.phi_max, abs=1e-12)
    assert w.phi_inf == pytest.approx(c.phi_inf, abs=1e-9)
    assert w.phi_crit == pytest.approx(c.phi_crit, abs=1e-9)
    assert w.phi_D == pytest.approx(c.phi_D, abs=1e-9)
    s = c.dF(np.linspace(0, c.phi_inf - 1e-3, 50))
    np.testing.assert_allclose(w.dF_inverse(s), c.dF_inverse(s), atol=1e-9)


def test_quadratic_velocities_3_2():
    q = QuadraticFlux()
    phi = np.linspace(0, 1, 51)
    np.testing.assert_allclose(q.w_large(phi, 2.0), 2.0 * phi, atol=1e-12)
    np.testing.assert_allclose(q.w_small(phi, 2.0), -2.0 * (1 - phi), atol=1e-12)


def test_custom_flux_normalises_and_validates():
    f = CustomFlux(lambda p: 3 * p * (1 - p) ** 2)
    assert float(f.F(f.phi_max)) == pytest.approx(0.25, rel=1e-10)
    with pytest.raises(ValueError, match="vanish"):
        CustomFlux(lambda p: p * (1 - p) + 0.1)
    with pytest.raises(ValueError, match="peak"):
        CustomFlux(lambda p: p**3 * (1 - p))


@pytest.mark.parametrize("bad", [-0.1, 1.1, float("nan"), "x"])
def test_bad_gamma_names_parameter_and_range(bad):
    with pytest.raises(ValueError, match=r"gamma.*\[0, 1\]"):
        CubicFlux(bad)


def test_unknown_family():
    with pytest.raises(ValueError, match="family must be one of"):
        make_flux("nope")


@settings(max_examples=60, deadline=None)
@given(st.floats(0.5, 1.0), st.floats(0, 1))
def test_property_image_is_a_tangent_chord(gamma, t):
    c = CubicFlux(gamma)
    phi = c.phi_inf + t * (1 - c.phi_inf)
    img = float(c.image(phi))
    assert c.phi_max <= img <= c.phi_inf + 1e-12
    # (3.6) multiplied out (well conditioned also when φ° → φ)
    resid = float(c.dF(img)) * (phi - img) - float(c.F(phi) - c.F(img))
    assert abs(resid) < 1e-14
