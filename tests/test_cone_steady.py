"""Steady axisymmetric cone theory §5.3: (5.53), (5.56)–(5.64) checked independently."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from segcore.cone.material import table_a_material
from segcore.cone.steady import SteadyCone, bagnold_velocity, h_crit_from_slope, theory_slope

M = table_a_material()


def test_bagnold_depth_average_is_U0_h32():
    # (5.53) averaged over the depth by quadrature gives (5.56)
    for h in (0.5e-3, 1.2e-3, 3e-3):
        f = lambda z, h=h: float(bagnold_velocity(M, h, z))  # noqa: E731
        avg = quad(f, 0.0, h, epsabs=0.0, epsrel=1e-13, limit=200)[0] / h
        assert avg == pytest.approx(M.U0 * h**1.5, rel=1e-10)


def test_bagnold_profile_has_constant_inertial_number():
    # I = 2|D| d / sqrt(p/ρ*) with |D| = u_z/2 and p/ρ* = ν g cos ζ (h − z) equals I_ζ (5.50)
    h = 1.5e-3
    z = np.linspace(0.0, 0.9 * h, 9)
    eps = 1e-9
    uz = (bagnold_velocity(M, h, z + eps) - bagnold_velocity(M, h, z)) / eps
    I = uz * M.d / np.sqrt(M.nu * M.g * np.cos(M.zeta) * (h - z))
    np.testing.assert_allclose(I, M.I_zeta, rtol=1e-5)


@settings(max_examples=30, deadline=None)
@given(st.floats(1.0, 60.0), st.floats(0.02, 0.5))
def test_559_satisfies_steady_mass_balance(Q_cm3s, r):
    s = SteadyCone(Q_cm3s * 1e-6)
    h, u = float(s.h(r)), float(s.u(r))
    assert r * u * h == pytest.approx(Q_cm3s * 1e-6 / (2 * np.pi), rel=1e-12)  # (5.58)
    assert u == pytest.approx(M.U0 * h**1.5, rel=1e-12)  # (5.56)
    assert float(s.Fr(r)) == pytest.approx(u / np.sqrt(M.g * np.cos(M.zeta) * h), rel=1e-12)


def test_far_field_power_law():
    s = SteadyCone(20e-6)
    r = np.geomspace(0.05, 0.5, 50)
    slope_h = np.gradient(np.log(s.h(r)), np.log(r))
    slope_u = np.gradient(np.log(s.u(r)), np.log(r))
    np.testing.assert_allclose(slope_h, -0.4, atol=1e-10)
    np.testing.assert_allclose(slope_u, -0.6, atol=1e-10)


def test_r_crit_563_and_h_crit_erratum():
    s = SteadyCone(15e-6)
    hc = 1.1e-3
    rc = s.r_crit(hc)
    assert float(s.h(rc)) == pytest.approx(hc, rel=1e-12)
    assert 2 * np.pi * M.U0 * hc**2.5 * rc == pytest.approx(15e-6, rel=1e-12)
    # erratum 1: k = 5.485 mm/(cm³/s) gives h_crit ≈ 1.08 mm
    assert h_crit_from_slope(5.485e3, M) * 1e3 == pytest.approx(1.08, abs=0.005)
    # slope and h_crit are inverse maps of each other
    assert h_crit_from_slope(theory_slope(M, hc), M) == pytest.approx(hc, rel=1e-12)
    # Fr ≥ β exactly where h ≥ h_stop (end of validity of (5.59), §5.3.2)
    assert float(s.Fr(s.r_stop())) == pytest.approx(M.beta, rel=1e-12)


def test_profiles_consistent():
    s = SteadyCone(25e-6)
    r = np.linspace(0.04, 0.5, 20)
    p = s.profiles(r)
    np.testing.assert_allclose(p["h"], s.h(r), rtol=1e-14)
    np.testing.assert_allclose(p["u"], s.u(r), rtol=1e-12)
    np.testing.assert_allclose(p["Fr"], s.Fr(r), rtol=1e-12)


@pytest.mark.parametrize("Q", [0.0, -1e-6, np.nan])
def test_bad_flux(Q):
    with pytest.raises(ValueError, match="Q"):
        SteadyCone(Q)


def test_bad_radius_and_height():
    s = SteadyCone(1e-5)
    with pytest.raises(ValueError, match="r"):
        s.h(-0.1)
    with pytest.raises(ValueError, match="h"):
        s.r_at_height(0.0)
    with pytest.raises(ValueError, match="z"):
        bagnold_velocity(M, 1e-3, 2e-3)


def test_559_balances_gravity_and_basal_friction():
    # leading-order steady momentum (5.49): μ_b(h, Fr) = tan ζ along the whole profile where
    # Fr ≥ β (i.e. h ≥ h_stop, §5.3.2)
    s = SteadyCone(22e-6)
    r = np.linspace(0.04, s.r_stop(), 40)
    p = s.profiles(r)
    assert np.all(p["Fr"] >= M.beta * (1 - 1e-12))
    np.testing.assert_allclose(M.mu_basal(p["h"], p["Fr"]), np.tan(M.zeta), rtol=1e-12)


def test_conical_metric_variant():
    # with M = r cos ζ (5.6b) the flux through the circle of slant radius r is 2π r cos ζ ū h
    s = SteadyCone(18e-6, M, "cone")
    r = np.linspace(0.05, 0.5, 9)
    np.testing.assert_allclose(2 * np.pi * r * np.cos(M.zeta) * s.u(r) * s.h(r), 18e-6, rtol=1e-12)
    # the printed (5.59) is the same profile in the plan-view radius r cos ζ
    np.testing.assert_allclose(s.h(r), SteadyCone(18e-6, M).h(r * np.cos(M.zeta)), rtol=1e-12)
    k = 5.485e3
    hc = h_crit_from_slope(k, M, "cone")
    assert hc == pytest.approx((2 * np.pi * k * M.U0 * np.cos(M.zeta)) ** -0.4, rel=1e-12)
    assert theory_slope(M, hc, "cone") == pytest.approx(k, rel=1e-12)
    with pytest.raises(ValueError, match="metric"):
        SteadyCone(1e-5, M, "flat")
