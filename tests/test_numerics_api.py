"""The finite-volume building blocks: exact Godunov flux, bounds, conservation, input checks.

The Godunov flux is checked against its definition (Osher 1984: the minimum of f over
[u_l, u_r] if u_l ≤ u_r, else the maximum over [u_r, u_l]) evaluated by brute-force dense
sampling, for every flux in the registry.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segcore.flux import FLUXES, CubicFlux, make_flux
from segcore.numerics import godunov_flux, kernels, march_xi_first_order
from segcore.numerics.godunov import GodunovKernel
from segcore.numerics.march import inflow_cells, march_xi
from segcore.numerics.schemes import SCHEME_NAMES, parse_scheme

BACKENDS = ["numpy", "numba"] if kernels.HAVE_NUMBA else ["numpy"]


@pytest.fixture(autouse=True, params=BACKENDS)
def backend(request, monkeypatch):
    """Every test of this file runs on both kernel backends (``SEGCORE_KERNELS``)."""
    monkeypatch.setenv("SEGCORE_KERNELS", request.param)
    return request.param


FAMILIES = sorted(FLUXES)


def _brute(flux, Sr, ul, ur, m=4001):
    t = np.linspace(0.0, 1.0, m)
    lo, hi = np.minimum(ul, ur), np.maximum(ul, ur)
    f = -Sr * flux.F(lo[:, None] + t[None, :] * (hi - lo)[:, None])
    return np.where(ul <= ur, f.min(axis=1), f.max(axis=1))


@pytest.mark.parametrize("family", FAMILIES)
def test_godunov_kernel_is_the_osher_extremum(family):
    flux = make_flux(family)
    rng = np.random.default_rng(1)
    ul, ur = rng.random(400), rng.random(400)
    ul[:5], ur[:5] = [0, 1, 0, 1, 0.3], [1, 0, 0, 1, 0.3]
    ref = _brute(flux, 0.7, ul, ur)
    k = GodunovKernel(flux, 0.7)
    np.testing.assert_allclose(k(ul, ur), ref, atol=1e-7)
    np.testing.assert_allclose(godunov_flux(flux, 0.7, ul, ur), ref, atol=1e-7)


@pytest.mark.parametrize("family", FAMILIES)
def test_wall_fluxes_vanish_and_speed_bounds_the_hull(family):
    flux = make_flux(family)
    k = GodunovKernel(flux, 1.3)
    p = np.linspace(0, 1, 101)
    assert np.all(k(np.ones_like(p), p) == 0.0) and np.all(k(p, np.zeros_like(p)) == 0.0)
    ext = np.array([1.0, 0.2, 0.95, 0.0])
    grid = np.linspace(0, 1, 20001)
    assert k.speed(ext) >= 1.3 * np.max(np.abs(flux.dF(grid))) * (1 - 1e-9)


def test_scheme_names_and_errors():
    for name in SCHEME_NAMES:
        s = parse_scheme(name)
        assert s.cfl_max in (0.5, 1.0) and s.order in (1, 2)
    with pytest.raises(ValueError, match="scheme must be one of"):
        parse_scheme("weno-z")
    phi0 = inflow_cells("homogeneous", 0.5, 10)
    with pytest.raises(ValueError, match=r"cfl must lie in \(0, 0.5\]"):
        march_xi(CubicFlux(0.5), 1.0, phi0, 1.0, "muscl-mc", cfl=0.51)
    with pytest.raises(ValueError, match="Sr"):
        march_xi(CubicFlux(0.5), 0.0, phi0, 1.0)
    with pytest.raises(ValueError, match="xi"):
        march_xi(CubicFlux(0.5), 1.0, phi0, -1.0)
    with pytest.raises(ValueError, match="phi0 must lie in"):
        march_xi(CubicFlux(0.5), 1.0, phi0 + 1.0, 1.0)
    with pytest.raises(ValueError, match="n must be an integer"):
        inflow_cells("graded", 0.5, 1)
    with pytest.raises(ValueError, match="psiA"):
        inflow_cells("graded", 1.5, 10)


def test_graded_inflow_cells_are_exact_averages():
    c = inflow_cells("graded", 0.25, 8)  # ψ_A on a face
    np.testing.assert_array_equal(c, [0, 0, 1, 1, 1, 1, 1, 1])
    c = inflow_cells("graded", 0.3, 10)  # ψ_A inside cell 3 (0.3 is 2.9999… cells)
    assert c.sum() / 10 == pytest.approx(0.7, abs=1e-15)


def test_legacy_first_order_march_conserves():
    phi, steps = march_xi_first_order(CubicFlux(0.9), 1.0, np.full(64, 0.6), 2.0)
    assert steps > 0
    assert phi.mean() == pytest.approx(0.6, abs=1e-14)
    assert phi.min() >= 0.0 and phi.max() <= 1.0


@settings(max_examples=25, deadline=None)
@given(
    gamma=st.floats(0.0, 1.0),
    data=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=40),
    scheme=st.sampled_from(
        ["godunov", "muscl-minmod", "muscl-vanleer", "muscl-mc", "muscl-superbee", "muscl-mc-rk3"]
    ),  # fmt: skip
)
def test_bounds_and_mass_at_the_cfl_limit(gamma, data, scheme):
    """Any data in [0, 1], any γ, the largest admissible CFL number: bounds and mass hold."""
    phi0 = np.array(data)
    sch = parse_scheme(scheme)
    r = march_xi(CubicFlux(gamma), 1.0, phi0, 0.5, scheme, cfl=sch.cfl_max)
    assert np.all(np.isfinite(r.phi))
    assert r.min_phi >= -1e-14 and r.max_phi <= 1.0 + 1e-14
    assert abs(r.mass - r.mass0) <= 1e-14
