"""Contracts made explicit for the type checker: defined special points, the breaking-wave raster
budget, required frame/structure of a breaking wave, and the cone's friction law."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from segcore.budget import EXACT_POINT_COST
from segcore.cone.bidisperse import MixedFriction
from segcore.cone.material import table_a_material
from segcore.flux import FLUXES, CubicFlux, defined, make_flux
from segcore.waves.breaking import BreakingWaveSolution, breaking_wave


@pytest.mark.parametrize("gamma", [0.6, 0.8, 0.95])
def test_defined_gives_the_cubic_special_points(gamma):
    f = CubicFlux(gamma)
    # (3.8), (3.9) of part 2: φ_crit = 1/(2γ), φ_D = (1 − γ)/γ; φ_inf = (1 + γ)/(3γ) (F″ = 0)
    assert defined(f.phi_crit, "phi_crit") == pytest.approx(1.0 / (2.0 * gamma), abs=1e-12)
    assert defined(f.phi_D, "phi_D") == pytest.approx((1.0 - gamma) / gamma, abs=1e-12)
    assert defined(f.phi_inf, "phi_inf") == pytest.approx((1.0 + gamma) / (3.0 * gamma), abs=1e-9)


@pytest.mark.parametrize("family", sorted(FLUXES))
def test_defined_names_the_point_of_a_convex_flux(family):
    f = CubicFlux(0.3) if family == "cubic" else make_flux(family)
    if not f.convex:
        assert isinstance(defined(f.phi_D, "phi_D"), float)
        return
    with pytest.raises(ValueError, match="phi_D"):
        defined(f.phi_D, "phi_D")


def test_breaking_raster_is_checked_against_the_budget():
    sol = breaking_wave(0.7, 0.5)
    x, z, phi = sol.raster(8, 5, max_work=40 * EXACT_POINT_COST)
    assert phi.shape == (5, 8) and np.all((phi >= 0.0) & (phi <= 1.0))
    with pytest.raises(ValueError, match="nx and nz"):
        sol.raster(8, 6, max_work=40 * EXACT_POINT_COST)  # 48 points > 40


def test_breaking_solution_requires_its_frame_and_structure():
    sol = breaking_wave(0.7, 0.5)
    kw = {f.name: getattr(sol, f.name) for f in dataclasses.fields(sol)}
    for name in ("frame", "struct"):
        with pytest.raises(TypeError, match=name):
            BreakingWaveSolution(**{k: v for k, v in kw.items() if k != name})
    assert dataclasses.replace(sol).frame is sol.frame


def test_mixed_friction_is_the_material_law_for_equal_phases():
    m = table_a_material()
    h = np.array([1e-4, 1e-3, 5e-3])
    Fr = np.array([0.05, 0.3, 2.0])
    mixed = MixedFriction(m, m, np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(mixed.mu_start(h), m.mu_start(h), rtol=1e-14)
    np.testing.assert_allclose(mixed.mu_basal(h, Fr), m.mu_basal(h, Fr), rtol=1e-14)
