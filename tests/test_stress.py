"""Stress suite of the finite-volume solvers (numerics lab, section D).

Extreme and degenerate parameters: γ at and around 0, 1/2, Γ = (5+√5)/10 and 1; inflow
concentrations and interface heights at 0, 1 and on the structure boundaries (φ_D, φ_inf,
the (6.26) curve); basal slip α → 1; the largest admissible CFL numbers; Péclet numbers from
0.1 to 10⁴; very long runs.  Every run must give finite values, 0 ≤ φ ≤ 1 (to round-off),
no mass drift and no exception; out-of-range input must be refused with a message naming
the parameter, by the API and by the CLI.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from segcore.cli import main
from segcore.flux import CubicFlux, QuadraticFlux
from segcore.inflow.graded import transition_psiA
from segcore.numerics.march import inflow_cells, march_xi
from segcore.numerics.problems import run_problem
from segcore.numerics.schemes import SCHEME_NAMES, parse_scheme
from segcore.numerics.shearbox import solve_shearbox
from segcore.numerics.solver2d import solve_2d
from segcore.profiles import LinearProfile

GAMMA_T = (5 + math.sqrt(5)) / 10
GAMMAS = [0.0, 1e-9, 0.5 - 1e-9, 0.5, 0.5 + 1e-9, GAMMA_T - 1e-9, GAMMA_T + 1e-9, 1 - 1e-9, 1.0]


def _sane(r, tol_mass=1e-12):
    assert np.all(np.isfinite(r["profile"]["phi"] if "profile" in r else r["field"]["phi"]))
    assert r["min_phi"] >= -1e-14 and r["max_phi"] <= 1.0 + 1e-14
    assert abs(r["mass_drift"]) < tol_mass
    if r["l1_error"] is not None:
        assert math.isfinite(r["l1_error"])


def _phi0_values(gamma):
    f = CubicFlux(gamma)
    vals = [0.0, 1.0, 0.5]
    if f.phi_D is not None:
        vals += [f.phi_D, min(f.phi_inf, 1.0)]
    return vals


@pytest.mark.parametrize("gamma", GAMMAS)
def test_homogeneous_extremes(gamma):
    for phi0 in _phi0_values(gamma):
        r = run_problem("homogeneous", n=64, gamma=gamma, phi0=phi0, Sr=1.0, xi=0.7)
        _sane(r)
        assert r["l1_error"] < 0.01, (gamma, phi0, r["l1_error"])


@pytest.mark.parametrize("gamma", GAMMAS)
def test_graded_extremes(gamma):
    vals = [0.0, 1.0, 0.5]
    t = transition_psiA(gamma=gamma)
    if t is not None and 0.0 <= t <= 1.0:
        vals.append(t)
    for psiA in vals:
        r = run_problem("graded", n=64, gamma=gamma, psiA=psiA, Sr=1.0, xi=0.7)
        _sane(r)
        assert r["l1_error"] < 0.02, (gamma, psiA, r["l1_error"])


@pytest.mark.parametrize("scheme", SCHEME_NAMES)
def test_cfl_at_the_stability_limit(scheme):
    """Discontinuous graded data, non-convex flux, ν = ν_max: no overshoot, no drift."""
    nu = parse_scheme(scheme).cfl_max
    r = march_xi(CubicFlux(0.9), 2.0, inflow_cells("graded", 0.37, 90), 1.3, scheme, cfl=nu)
    assert r.min_phi >= -1e-14 and r.max_phi <= 1 + 1e-14
    assert abs(r.mass_drift) < 1e-13
    with pytest.raises(ValueError, match="cfl must lie"):
        march_xi(CubicFlux(0.9), 2.0, inflow_cells("graded", 0.37, 9), 0.1, scheme, cfl=nu * 1.01)


@pytest.mark.parametrize("Pe", [0.1, 1.0, 10.0, 100.0, 1e3, 1e4])
def test_peclet_range_shear_box(Pe):
    """S_r/D_r from 0.1 (diffusion dominated) to 10⁴ (a near-shock): bounds, mass, steady."""
    Sr = 1.0
    Dr = Sr / Pe
    r = run_problem("shearbox", n=60, gamma=0.89, Phi=0.5, Sr=Sr, Dr=Dr, t=60.0)
    _sane(r, 1e-13)
    # the long-time state approaches the exact steady profile (3.14)
    assert r["l1_steady"] < (0.02 if Pe >= 1e3 else 5e-3), r["l1_steady"]


@pytest.mark.parametrize("alpha", [0.9, 1 - 1e-6, 1 - 1e-9])
def test_basal_slip_to_one(alpha):
    """α → 1: the shear vanishes (plug flow limit); the belt solve stays sane."""
    r = solve_2d(QuadraticFlux(), LinearProfile(alpha), 1.0, 1.0, 40, 20, Dr=1e-3)
    assert np.all(np.isfinite(r.phi))
    assert r.min_phi >= -1e-14 and r.max_phi <= 1 + 1e-14
    assert abs(r.mass_drift) < 1e-12


def test_pure_states_stay_pure_for_long():
    for phi0 in (0.0, 1.0):
        r = march_xi(CubicFlux(0.9), 1.0, np.full(16, phi0), 50.0)
        assert np.all(r.phi == phi0)


@pytest.mark.parametrize(
    "argv",
    [
        ["solve", "homogeneous", "--gamma", "1.5", "--phi0", "0.5", "--xi", "1"],
        ["solve", "homogeneous", "--gamma", "0.5", "--phi0", "-0.1", "--xi", "1"],
        ["solve", "graded", "--gamma", "0.5", "--psiA", "2", "--xi", "1"],
        ["solve", "graded", "--gamma", "0.5", "--psiA", "0.5", "--xi", "1", "--Sr", "0"],
        ["solve", "graded", "--gamma", "0.5", "--psiA", "0.5", "--xi", "1", "--n", "1"],
        ["solve", "graded", "--gamma", "0.5", "--psiA", "0.5", "--xi", "1", "--cfl", "0.8"],
        ["solve", "graded", "--gamma", "0.5", "--psiA", "0.5", "--xi", "1", "--scheme", "x"],
        ["solve", "graded", "--gamma", "0.5", "--psiA", "0.5"],
        ["solve", "shearbox", "--gamma", "0.5", "--Phi", "0.5", "--t", "1", "--Dr", "-1"],
        ["solve", "shearbox", "--gamma", "0.5", "--Phi", "0.5", "--t", "1", "--theta-max", "95"],
        ["solve", "breaking-wave", "--gamma", "0.5", "--t", "1", "--Hup", "0.2", "--Hdown", "0.5"],
        ["solve", "breaking-wave", "--gamma", "0.5", "--t", "1", "--alpha", "1.0"],
    ],
)
def test_cli_rejects_out_of_range_input(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error:" in err[0]
    names = ["gamma", "phi0", "psiA", "Sr", "n", "cfl", "scheme", "xi", "Dr", "theta_max",
             "Hdown", "alpha"]  # fmt: skip
    assert any(k in err[0] for k in names), err[0]


@pytest.mark.slow
def test_very_long_runs():
    # ξ-march of a homogeneous mixture far beyond the segregation distance ξ_F: the
    # segregated state is steady and exact, and ∫φ = φ₀ throughout
    r = march_xi(CubicFlux(0.9), 1.0, np.full(32, 0.3), 2000.0, "muscl-mc")
    assert r.steps > 100_000
    assert abs(r.mass_drift) < 1e-12
    assert r.min_phi >= -1e-14 and r.max_phi <= 1 + 1e-14
    # shear box for t̂ = 2·10⁴ periods at Pe = 10⁴
    b = solve_shearbox(CubicFlux(0.89), 0.03, 3e-6, 0.25, 2e4, 40)
    assert abs(b.mass_drift) < 1e-12
    assert b.min_phi >= 0 and b.max_phi <= 1
