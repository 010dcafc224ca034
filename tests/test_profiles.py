"""Velocity profiles and the map (4.2): closed forms, inverses to 1e-10, reference numbers."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

from segcore.profiles import (
    PROFILES,
    BagnoldProfile,
    CallableProfile,
    ExponentialProfile,
    LinearProfile,
    SampledProfile,
    make_profile,
    parse_profile,
)

ALL = [make_profile(name, **d) for name, (_, d) in PROFILES.items()] + [
    LinearProfile(0.0),
    LinearProfile(1 - 1e-12),
    ExponentialProfile(1e-6),
    ExponentialProfile(50.0),
    SampledProfile(np.linspace(0, 1, 41), 0.2 + np.linspace(0, 1, 41) ** 0.5),
    CallableProfile(lambda z: 1 + np.sin(3 * z) ** 2),
]
IDS = [f"{p.name}-{i}" for i, p in enumerate(ALL)]


@pytest.mark.parametrize("prof", ALL, ids=IDS)
def test_psi_is_integral_of_u(prof):
    z = np.linspace(0, 1, 11)
    quad = [integrate.quad(lambda s: float(prof.u(s)), 0, zz, epsabs=1e-13)[0] for zz in z]
    np.testing.assert_allclose(prof.psi(z), quad, atol=1e-9)
    assert prof.psi(np.array(1.0)) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("prof", ALL, ids=IDS)
def test_inverse_is_accurate_and_monotone(prof):
    psi = np.linspace(0, 1, 2001)
    z = prof.z_of_psi(psi)
    assert np.all(np.diff(z) > 0)
    np.testing.assert_allclose(prof.psi(z), psi, atol=1e-10)
    zz = np.linspace(0, 1, 2001)
    np.testing.assert_allclose(prof.z_of_psi(prof.psi(zz)), zz, atol=1e-10)


def test_bagnold_reference_value():
    # part 2 fig. 10/13 captions: ψ_A = 0.50 maps to z_A = 0.676 on the Bagnold profile (6.34)
    assert round(float(BagnoldProfile().z_of_psi(0.5)), 3) == 0.676


def test_exponential_erratum_3():
    # (6.30) with β = 3.3 maps z_A = 0.7 to ψ_A = 0.3475 (ERRATA item 3), not 0.374
    assert float(ExponentialProfile(3.3).psi(0.7)) == pytest.approx(0.3475, abs=5e-5)


def test_linear_alpha_to_one_is_plug():
    p = LinearProfile(1 - 1e-14)
    z = np.linspace(0, 1, 5)
    np.testing.assert_allclose(p.z_of_psi(z), z, atol=1e-12)


@pytest.mark.parametrize(
    "spec,msg",
    [
        ("linear:1", "alpha"),
        ("linear:x", "number"),
        ("exponential:-1", "beta"),
        ("zzz", "profile"),
        ("plug:3", "no parameter"),
        ("exponential:", "needs a number after the colon"),
        ("linear:", "needs a number after the colon"),
        ("linear: ", "after the colon"),
        ("bagnold:", "no parameter"),
    ],
)
def test_parse_profile_errors(spec, msg):
    with pytest.raises(ValueError, match=msg):
        parse_profile(spec)


def test_parse_profile_roundtrip():
    for spec in ["plug", "bagnold", "linear:0.25", "exponential:3.3"]:
        assert parse_profile(spec).spec() == spec


@settings(max_examples=50, deadline=None)
@given(st.floats(0, 0.999999), st.floats(0, 1, allow_subnormal=False))
def test_property_linear_inverse(alpha, psi):
    p = LinearProfile(alpha)
    assert float(p.psi(p.z_of_psi(psi))) == pytest.approx(psi, abs=1e-12)
