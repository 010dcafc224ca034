"""Material model of part 5: Table A's h_stop and h_start, μ(I) identities, friction regimes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segcore.cone.data import load_parameters
from segcore.cone.material import Material, table_a_material

TABLE_A = load_parameters()


def test_table_a_critical_heights():
    m = table_a_material()
    # Table A's measured values (0.52 mm, 1.09 mm) and erratum 2's formula values
    assert m.h_start * 1e3 == pytest.approx(TABLE_A["h_start"].value, abs=0.005)
    assert m.h_stop * 1e3 == pytest.approx(TABLE_A["h_stop"].value, rel=0.015)
    assert m.h_stop * 1e3 == pytest.approx(0.525, abs=5e-4)
    assert m.h_start * 1e3 == pytest.approx(1.09, abs=5e-3)


def test_U0_erratum_value():
    assert table_a_material().U0 == pytest.approx(759.7, abs=0.05)


def test_mu_of_I_zeta_is_tan_zeta():
    # (5.49): steady flow has μ(I_ζ) = tan ζ, with I_ζ from (5.50)
    m = table_a_material()
    assert float(m.mu_of_I(m.I_zeta)) == pytest.approx(np.tan(m.zeta), rel=1e-13)
    assert float(m.mu_of_I(0.0)) == pytest.approx(m.mu1)
    assert float(m.mu_of_I(1e12)) == pytest.approx(m.mu2, rel=1e-9)


def test_stop_start_inverse_laws():
    m = table_a_material()
    assert float(m.mu_stop(m.h_stop)) == pytest.approx(m.tan_zeta, rel=1e-13)
    assert float(m.mu_start(m.h_start)) == pytest.approx(m.tan_zeta, rel=1e-13)
    assert m.h_start > m.h_stop


def test_bagnold_state_satisfies_pouliquen_flow_rule():
    # ū = U₀ h^{3/2} (5.56) must be the flow rule Fr = β h/h_stop (Pouliquen 1999)
    m = table_a_material()
    h = np.linspace(0.6e-3, 3e-3, 7)
    Fr = m.U0 * h**1.5 / np.sqrt(m.g * np.cos(m.zeta) * h)
    np.testing.assert_allclose(Fr, m.beta * h / m.h_stop, rtol=1e-12)
    # and the dynamic friction of that state balances gravity exactly
    np.testing.assert_allclose(m.mu_basal(h, Fr), m.tan_zeta, rtol=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.floats(1e-5, 5e-3))
def test_friction_continuous_and_regimes(h):
    m = table_a_material()
    lo = float(m.mu_basal(h, m.beta * (1 - 1e-12)))
    hi = float(m.mu_basal(h, m.beta))
    assert lo == pytest.approx(hi, abs=1e-9)
    assert float(m.mu_basal(h, 0.0)) == pytest.approx(float(m.mu_start(h)))
    assert hi == pytest.approx(float(m.mu_stop(h)), rel=1e-12)
    # the static threshold exceeds the dynamic friction at the same thickness
    assert float(m.mu_start(h)) >= float(m.mu_stop(h))


def test_viscosity_5_72():
    m = table_a_material()
    t = np.tan(m.zeta)
    expect = (
        (2 * m.L * np.sqrt(9.81) / (9 * m.beta) * np.sin(m.zeta) / np.sqrt(np.cos(m.zeta)))
        * (np.tan(m.zeta2) - t)
        / (t - np.tan(m.zeta1))
    )
    assert m.viscosity == pytest.approx(expect, rel=1e-14)
    assert m.viscosity > 0


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"zeta": 40.0}, "zeta"),
        ({"zeta": 23.0}, "zeta"),
        ({"L_mm": -0.5}, "L"),
        ({"d_mm": 0.0}, "d"),
        ({"nu": 1.5}, "nu"),
        ({"beta": -1.0}, "beta"),
        ({"zeta2": 20.0}, "zeta2"),
    ],
)
def test_bad_material_raises(kw, name):
    base = dict(
        zeta=28.6, zeta1=23.25, zeta2=33.69, zeta3=25.21, L_mm=0.5, d_mm=0.225, beta=0.136, nu=0.55
    )
    base.update(kw)
    with pytest.raises(ValueError, match=name):
        Material.from_degrees(**base)


def test_angle_functions_validate():
    m = table_a_material()
    with pytest.raises(ValueError, match="zeta"):
        m.h_stop_of(np.radians(20.0))
    with pytest.raises(ValueError, match="zeta"):
        m.h_start_of(np.radians(24.0))
    # h_stop decreases with inclination, diverging at ζ₁ and vanishing at ζ₂
    z = np.radians(np.linspace(23.5, 33.5, 11))
    assert np.all(np.diff(m.h_stop_of(z)) < 0)
