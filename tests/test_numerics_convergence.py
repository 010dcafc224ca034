"""Convergence of the ξ-march to the exact inflow solutions of part 2 §5–6.

The reference is the exact solution (segcore.inflow), built by the method of characteristics
and independent of the finite-volume code.  Every one of the six structures (figs 8 and 11
of part 2) contains shocks or semi-shocks, so the L1 error of a consistent conservative
scheme can fall at best like Δψ¹: the expected observed L1 order is 1 for the second-order
schemes where only shocks and fans occur (a captured shock is a few cells wide, its L1 share
is O(Δψ)); a semi-shock is characteristic on one side and smears like a contact, between
Δψ^{2/3} and Δψ¹; first-order Godunov smears fan edges too and is a little below 1.  The
asserted bounds (0.8 on N ≤ 800, 0.75 on N ≤ 6400, 0.65 for first order) sit under these.
The order fitted over the refinement path is asserted, and a plateau or growth of the error
at high resolution — the non-entropic failure mode of wave-propagation schemes on
non-convex fluxes — is excluded by requiring the error to keep falling up to N = 6400.
"""

from __future__ import annotations

import numpy as np
import pytest

from segcore.flux import FLUXES
from segcore.numerics import kernels
from segcore.numerics.problems import run_problem

BACKENDS = ["numpy", "numba"] if kernels.HAVE_NUMBA else ["numpy"]


@pytest.fixture(autouse=True, params=BACKENDS)
def backend(request, monkeypatch):
    """Every test of this file runs on both kernel backends (``SEGCORE_KERNELS``)."""
    monkeypatch.setenv("SEGCORE_KERNELS", request.param)
    return request.param


CASES = [
    ("homogeneous", "three-shock", dict(gamma=0.35, phi0=0.5, Sr=1.0, xi=0.6)),
    ("homogeneous", "semi-shock-fan", dict(gamma=0.9, phi0=0.4, Sr=1.0, xi=1.5)),
    ("homogeneous", "fan", dict(gamma=0.9, phi0=0.8, Sr=0.5, xi=4.0)),
    ("graded", "convex", dict(gamma=0.35, psiA=0.5, Sr=1.0, xi=1.0)),
    ("graded", "nonconvex-shock", dict(gamma=0.65, psiA=0.5, Sr=1.0, xi=1.2)),
    ("graded", "nonconvex-semi-shock", dict(gamma=0.9, psiA=0.5, Sr=1.0, xi=2.0)),
]
IDS = [c[1] for c in CASES]


def _study(problem, params, scheme, ns):
    errs = []
    for n in ns:
        r = run_problem(problem, n=n, scheme=scheme, **params)
        assert abs(r["mass_drift"]) < 1e-12
        assert r["min_phi"] >= -1e-14 and r["max_phi"] <= 1 + 1e-14
        errs.append(r["l1_error"])
    slope = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    return np.array(errs), slope, r


@pytest.mark.parametrize(("problem", "structure", "params"), CASES, ids=IDS)
def test_muscl_converges_first_order_in_l1(problem, structure, params):
    ns = [100, 200, 400, 800]
    errs, slope, last = _study(problem, params, "muscl-vanleer", ns)
    assert last["structure"] == structure
    assert slope >= 0.8, (errs, slope)
    assert errs[-1] < errs[0] / 4
    # the project's accuracy goal, L1 ≤ 1e-3, is met by N = 800 in every structure
    assert errs[-1] <= 1e-3, errs


@pytest.mark.parametrize(("problem", "structure", "params"), CASES, ids=IDS)
def test_godunov_converges(problem, structure, params):
    errs, slope, _ = _study(problem, params, "godunov", [100, 200, 400, 800])
    assert slope >= 0.65, (errs, slope)


def test_pyclaw_failure_case_converges_at_high_resolution():
    """Homogeneous inflow γ = 0.9, φ₀ = 0.8, S_r = 0.5 at ξ = 4 (the issue's failure case).

    PyClaw's f-wave/MC solver gave 3.8e-4 at N = 800 and 4.9e-2 at N = 3200 (a spurious
    plateau).  Here the error must keep halving with the compressive MC limiter.
    """
    params = dict(gamma=0.9, phi0=0.8, Sr=0.5, xi=4.0)
    errs, slope, _ = _study("homogeneous", params, "muscl-mc", [400, 800, 1600])
    assert slope >= 0.9, errs
    assert errs[1] < 3.8e-4  # PyClaw's error at N = 800
    assert errs[-1] < 1e-4


@pytest.mark.slow
@pytest.mark.parametrize(("problem", "structure", "params"), CASES, ids=IDS)
def test_convergence_up_to_6400(problem, structure, params):
    """MUSCL with the compressive MC limiter (the one that failed in PyClaw), N ≤ 6400."""
    ns = [100, 200, 400, 800, 1600, 3200, 6400]
    errs, slope, _ = _study(problem, params, "muscl-mc", ns)
    assert slope >= 0.75, (errs, slope)
    # no plateau: the finest grid is several times better than N = 800
    assert errs[-1] < errs[3] / 2.5, errs
    assert errs[-1] < 2e-4


@pytest.mark.slow
@pytest.mark.parametrize(("problem", "structure", "params"), CASES, ids=IDS)
def test_hancock_converges_up_to_3200(problem, structure, params):
    ns = [100, 200, 400, 800, 1600, 3200]
    errs, slope, _ = _study(problem, params, "hancock-minmod", ns)
    assert slope >= 0.75, (errs, slope)
    assert errs[-1] < errs[3] / 2.0, errs


@pytest.mark.parametrize("family", sorted(FLUXES))
@pytest.mark.parametrize(("problem", "params"), [("homogeneous", {"phi0": 0.6}),
                                                 ("graded", {"psiA": 0.4})])  # fmt: skip
def test_every_registered_flux_converges(family, problem, params):
    """Any flux of the class (numerical fallbacks for the quartic and Tunuguntla forms)."""
    defaults = FLUXES[family][1]
    errs = [
        run_problem(problem, n=n, family=family, Sr=1.0, xi=0.8, **defaults, **params)["l1_error"]
        for n in (100, 400)
    ]
    assert errs[1] < errs[0] / 2.4, errs  # at least order ~0.63 over a factor 4
    assert errs[1] < 2.5e-3
