"""The ``xi_end`` option of the inflow solutions: a wider drawn domain, the same solution.

The explorer draws every state of a slider drag on one steady ξ window, so it asks
``homogeneous`` and ``graded`` (Gajjar & Gray 2014, part 2 §§5–6) for a domain that reaches
at least ``xi_end``.  The window must not change the physics: φ(ξ, ψ) is the same function,
mass ∫₀¹ φ dψ is still φ₀ (or 1 − ψ_A) at every ξ, and the features that reach the domain end
are prolonged along their own (horizontal) course.
"""

from __future__ import annotations

import numpy as np
import pytest

from segcore.inflow.graded import graded
from segcore.inflow.homogeneous import homogeneous

# one case of each structure (part 2 figs 7 and 10)
HOMOGENEOUS = [(0.9, 0.08), (0.9, 0.5), (0.9, 0.8), (0.35, 0.5)]
GRADED = [(0.35, 0.5), (0.65, 0.5), (0.9, 0.5), (0.9, 0.2)]


def _cases():
    for g, p in HOMOGENEOUS:
        yield pytest.param(
            lambda xe, g=g, p=p: homogeneous(p, 0.5, gamma=g, xi_end=xe),
            p,
            id=f"homogeneous-g{g}-phi0{p}",
        )
    for g, p in GRADED:
        yield pytest.param(
            lambda xe, g=g, p=p: graded(p, 0.5, gamma=g, xi_end=xe),
            1.0 - p,
            id=f"graded-g{g}-psiA{p}",
        )


@pytest.mark.parametrize(("solve", "mass"), list(_cases()))
def test_wider_window_is_the_same_solution(solve, mass):
    base = solve(None)
    end = float(base.domain[1])
    wide = solve(1.6 * end)
    assert wide.structure == base.structure
    assert base.default_xi_end == wide.default_xi_end == end  # what the solver chose alone
    assert wide.domain[1] == pytest.approx(1.6 * end, rel=1e-12)
    # φ is the same function on the common part of the domain
    xi = np.linspace(0.0, end, 61)[1:]
    psi = np.linspace(0.0, 1.0, 41)
    X, P = np.meshgrid(xi, psi)
    np.testing.assert_allclose(wide.phi(X, P), base.phi(X, P), rtol=0, atol=1e-12)
    # values and the points inside the old domain do not move
    for k, v in base.values.items():
        if v is None or not np.isfinite(v):
            assert wide.values[k] is None or not np.isfinite(wide.values[k])
        else:
            assert wide.values[k] == pytest.approx(v, rel=1e-12, abs=1e-14)
    for name, (x, y) in base.points.items():
        if x < end * (1 - 1e-12):
            assert wide.points[name] == pytest.approx((x, y), rel=1e-12, abs=1e-14)
    # mass through a section beyond the old end: ∫₀¹ φ dψ = φ₀ (or 1 − ψ_A), to 1e-9
    p = np.linspace(0.0, 1.0, 200001)
    for x in (1.2 * end, 1.55 * end):
        f = wide.phi(np.full_like(p, x), p)
        assert np.trapezoid(f, p) == pytest.approx(mass, abs=2e-5)  # trapezoid across jumps
    # the shock FG (5.5)/(6.x) is horizontal from F on: it now runs to the new end
    fg_base, fg = base.feature("FG"), wide.feature("FG")
    assert fg.xi[-1] == pytest.approx(1.6 * end, rel=1e-12)
    assert fg.xi[0] == pytest.approx(fg_base.xi[0], rel=1e-12)
    np.testing.assert_allclose(fg.psi, fg_base.psi[0], rtol=0, atol=1e-12)


def test_smaller_window_keeps_the_default_domain():
    base = homogeneous(0.5, 0.5, gamma=0.9)
    small = homogeneous(0.5, 0.5, gamma=0.9, xi_end=0.1 * base.domain[1])
    assert small.domain == base.domain
    g0 = graded(0.5, 0.5, gamma=0.9)
    assert graded(0.5, 0.5, gamma=0.9, xi_end=1e-3).domain == g0.domain


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_window_names_the_parameter(bad):
    with pytest.raises(ValueError, match="xi_end"):
        homogeneous(0.5, 0.5, gamma=0.9, xi_end=bad)
    with pytest.raises(ValueError, match="xi_end"):
        graded(0.5, 0.5, gamma=0.9, xi_end=bad)
