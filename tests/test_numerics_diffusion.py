"""Remixing in the inflow march: φ_ξ + (−S_r F(φ))_ψ = (D_r φ_ψ)_ψ with no flux at the walls.

The references are outside the code under test:

- an independent solver written here: second-order central finite volumes in ψ (the flux
  −S_r F at the face mean, cell Péclet number ≪ 2) integrated in ξ by scipy's adaptive
  RK45 at a tolerance far below the discretisation error;
- the invariant ∫φ dψ (no flux through ψ = 0, 1), kept to 1e-12;
- the exact D_r = 0 solutions of part 2 §5–6 as D_r → 0.

Each accuracy test runs on both kernel backends (``SEGCORE_KERNELS``).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from segcore.flux import CubicFlux
from segcore.numerics import kernels
from segcore.numerics.march import inflow_cells, march_xi
from segcore.numerics.problems import run_problem

BACKENDS = ["numpy", "numba"] if kernels.HAVE_NUMBA else ["numpy"]


@pytest.fixture(params=BACKENDS)
def backend(request, monkeypatch):
    monkeypatch.setenv("SEGCORE_KERNELS", request.param)
    return request.param


def independent_march(gamma: float, Sr: float, Dr: float, phi0: np.ndarray, xi: float):
    """Central FV + RK45 for φ_ξ + (−S_r F)_ψ = (D_r φ_ψ)_ψ, zero total flux at ψ = 0, 1."""
    A = CubicFlux(gamma).A
    n = phi0.size
    dz = 1.0 / n

    def rhs(_, p):
        pm = 0.5 * (p[1:] + p[:-1])
        q = np.zeros(n + 1)  # upward total flux at the faces, zero at the walls
        q[1:-1] = -Sr * A * pm * (1 - pm) * (1 - gamma * pm) - Dr * (p[1:] - p[:-1]) / dz
        return -(q[1:] - q[:-1]) / dz

    return solve_ivp(rhs, (0.0, xi), phi0, method="RK45", rtol=1e-7, atol=1e-10).y[:, -1]


#: (problem, inflow value, γ, S_r, D_r, ξ): a graded and a homogeneous inflow with remixing
CASES = [("graded", 0.4, 0.9, 1.0, 0.01, 0.5), ("homogeneous", 0.5, 0.9, 0.5, 0.005, 2.0)]


@functools.cache
def _reference(case: tuple) -> np.ndarray:
    problem, value, gamma, Sr, Dr, xi = case
    return independent_march(gamma, Sr, Dr, inflow_cells(problem, value, 200), xi)


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("scheme", ["godunov", "muscl-vanleer", "hancock-minmod"])
def test_diffusive_march_converges_to_an_independent_solver(backend, scheme, case):
    problem, value, gamma, Sr, Dr, xi = case
    ref = _reference(case)
    d = []
    for n in (200, 800):
        out = run_problem(problem, n=n, gamma=gamma, Sr=Sr, xi=xi, Dr=Dr, scheme=scheme,
                          **{"phi0" if problem == "homogeneous" else "psiA": value})  # fmt: skip
        assert out["backend"] == backend and out["l1_error"] is None
        assert abs(out["mass_drift"]) <= 1e-12
        assert 0.0 <= out["min_phi"] and out["max_phi"] <= 1.0
        phi = np.asarray(out["profile"]["phi"]).reshape(200, -1).mean(axis=1)
        d.append(float(np.abs(phi - ref).sum() / 200))
    # the distance falls with N (first order or better) towards the reference's own error
    assert d[0] < (3e-3 if scheme == "godunov" else 1e-3)
    assert d[1] < d[0] / 2.0


def test_vanishing_diffusion_recovers_the_exact_solution(backend):
    kw = dict(n=200, gamma=0.9, phi0=0.5, Sr=0.5, xi=2.0)
    exact_err = run_problem("homogeneous", **kw)["l1_error"]
    dist = [run_problem("homogeneous", Dr=Dr, **kw)["l1_exact_Dr0"] for Dr in (1e-2, 1e-3, 1e-6)]
    assert dist[0] > dist[1] > dist[2]
    assert dist[2] == pytest.approx(exact_err, rel=0.05)


@pytest.mark.parametrize("bad", [float("nan"), -1e-3, float("inf"), "x"])
def test_bad_Dr_is_a_ValueError_naming_Dr(bad):
    with pytest.raises(ValueError, match="Dr"):
        run_problem("homogeneous", n=20, gamma=0.9, phi0=0.5, Sr=0.5, xi=1.0, Dr=bad)
    with pytest.raises(ValueError, match="Dr"):
        march_xi(CubicFlux(0.9), 1.0, np.full(10, 0.5), 1.0, Dr=bad)


def test_wave_problem_honours_Dr(backend):
    kw = dict(n=16, gamma=0.9, alpha=0.5, Sr=1.0, t=2.0)
    a = run_problem("breaking-wave", **kw)
    b = run_problem("breaking-wave", Dr=0.05, **kw)
    assert b["backend"] == backend and b["l1_error"] is None
    assert abs(b["mass_drift"]) <= 1e-12
    # diffusion smears the sharp interface: the fields differ by much more than round-off
    assert np.abs(np.asarray(a["field"]["phi"]) - np.asarray(b["field"]["phi"])).mean() > 1e-3
