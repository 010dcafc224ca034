"""The work budget (:mod:`segcore.budget`): estimates bound the real cost; limits are enforced.

The finite-volume estimates rest on the CFL bound of the step count; each is checked against
the steps the solvers really take.
"""

from __future__ import annotations

import math

import pytest

from segcore import budget
from segcore.budget import (
    DEFAULT_MAX_WORK,
    STEP_COST,
    check_max_work,
    check_work,
    estimate_fv,
    estimate_points,
)
from segcore.flux import CubicFlux
from segcore.inflow.homogeneous import homogeneous
from segcore.numerics.problems import run_problem

CASES = [
    ("homogeneous", dict(gamma=0.9, phi0=0.5, xi=0.3, n=40)),
    ("graded", dict(gamma=0.6, psiA=0.4, xi=0.5, n=32, scheme="godunov")),
    ("shearbox", dict(gamma=0.9, Phi=0.5, t=0.5, n=32, Dr=0.01)),
    ("breaking-wave", dict(gamma=0.9, t=0.2, n=12)),
]


@pytest.mark.parametrize(("problem", "kw"), CASES, ids=[c[0] for c in CASES])
def test_fv_estimate_bounds_the_steps_taken(problem, kw):
    est = estimate_fv(problem, **kw)
    out = run_problem(problem, **kw)
    # every step costs at least STEP_COST in the estimate: it bounds the steps taken
    assert out["steps"] * STEP_COST <= est
    # and is not absurdly pessimistic: within a factor 10 of the same cost model evaluated
    # at the steps taken (2 stages, 2n × n cells in 2D)
    n = kw["n"]
    cells = 2 * n * n if problem == "breaking-wave" else n
    at_steps = cells * (budget.CELL_SETUP_COST + 2 * out["steps"] + budget.EXACT_POINT_COST)
    assert est <= 10 * (at_steps + STEP_COST * out["steps"])


def test_march_estimate_is_the_cfl_bound():
    f = CubicFlux(0.9)
    n, xi, Sr = 100, 1.0, 2.0
    # Δξ ≥ ν Δψ / (S_r max|F′|): at most ceil(ξ S_r max|F′| n / ν) + 1 steps of 2 stages
    steps = math.ceil(xi * Sr * f.max_abs_dF * n / 0.45) + 1
    want = n * (budget.CELL_SETUP_COST + 2 * steps) + STEP_COST * steps + estimate_points(n)
    assert budget.estimate_march(n, xi, Sr, f, "muscl-vanleer") == pytest.approx(want, rel=1e-12)


def test_check_work_names_the_parameter_and_limit():
    assert check_work(DEFAULT_MAX_WORK, "n") == DEFAULT_MAX_WORK
    with pytest.raises(ValueError, match=r"^n: the estimated work .* max_work = 2e\+08"):
        check_work(DEFAULT_MAX_WORK * 1.0001, "n")
    assert check_work(5e8, "n", max_work=1e9) == 5e8
    with pytest.raises(ValueError, match="max_work"):
        check_work(1.0, "n", max_work=math.nan)
    with pytest.raises(ValueError, match="n"):
        check_work(math.nan, "n")  # a NaN estimate is never within the limit
    for bad in (True, 0.5, 1e14, math.inf, "1e9"):
        with pytest.raises(ValueError, match="max_work"):
            check_max_work(bad)


def test_solution_profile_and_raster_are_budgeted():
    sol = homogeneous(0.5, 1.0, gamma=0.9)
    n_max = int(DEFAULT_MAX_WORK / budget.EXACT_POINT_COST)
    with pytest.raises(ValueError, match="^n: "):
        sol.profile_at(0.5, n_max + 1)
    with pytest.raises(ValueError, match="nx and nz"):
        sol.raster(n_max, 2)
    # the same call passes with the limit raised on purpose (the estimate, not the memory)
    out = sol.profile_at(0.5, 11, max_work=1e9)
    assert out["phi"].shape == (11,)
    with pytest.raises(ValueError, match="n must be an integer"):
        sol.profile_at(0.5, True)


def test_phi_refuses_coordinates_outside_the_domain():
    sol = homogeneous(0.5, 1.0, gamma=0.9)
    with pytest.raises(ValueError, match=r"psi must lie in \[0, 1\], got -1.0"):
        sol.phi(0.5, -1.0)
    with pytest.raises(ValueError, match="psi must lie"):
        sol.phi([0.5, 0.5], [0.5, 1.5])
    with pytest.raises(ValueError, match="xi must be finite"):
        sol.phi(math.nan, 0.5)
    assert float(sol.phi(0.5, 1.0 + 1e-13)) == float(sol.phi(0.5, 1.0))  # rounding is fine
    assert float(sol.phi(-1.0, 0.3)) == 0.5  # upstream of the inflow: the inflow state
