"""Homogeneous inflow (part 2 §5): reference numbers, finite volumes, invariants, properties.

Everything is checked against something outside ``segcore.inflow``: the printed formulas and
numbers of part 2 (evaluated independently in ``homogeneous_reference``), an independent
first-order Godunov solve, and invariants (mass, jump conditions, tangency).
"""

from __future__ import annotations

import math

import homogeneous_reference as ref
import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from segcore.flux import FLUXES, CubicFlux, CustomFlux, QuarticFlux, TunuguntlaFlux, make_flux
from segcore.inflow.homogeneous import (
    STRUCTURES,
    homogeneous,
    homogeneous_structure,
    phase_diagram_curves,
    xi_F_curve,
)
from segcore.numerics.godunov import march_xi_first_order
from segcore.profiles import PROFILES, make_profile

SR = 0.5  # the value of figs 7 and 9


def registry_flux(name: str):
    ctor, defaults = FLUXES[name]
    return ctor(**defaults)


def A_independent(gamma: float) -> float:
    """A_γ from its definition max F = 1/4 (3.4), by bounded scalar maximisation."""
    res = minimize_scalar(
        lambda p: -p * (1 - p) * (1 - gamma * p),
        bounds=(0, 1),
        method="bounded",
        options={"xatol": 1e-12},
    )
    return 0.25 / (-res.fun)


# ---------------------------------------------------------------------------------------
# (a) the reference's numbers and closed forms
# ---------------------------------------------------------------------------------------


def test_phi_inf_quoted_at_gamma_0_9():
    # "the inflection point φ_inf = 0.704" (§4, fig. 6), γ = 0.9
    sol = homogeneous(0.5, SR, gamma=0.9)
    assert round(sol.values["phi_inf"], 3) == 0.704
    assert round(float(phase_diagram_curves([0.9])["phi_inf"][0]), 3) == 0.704


def test_phase_diagram_curves_match_3_5_and_3_9():
    g = np.linspace(0.0, 1.0, 41)
    cur = phase_diagram_curves(g)
    nc = g >= 0.5
    assert np.all(np.isnan(cur["phi_D"][~nc])) and np.all(np.isnan(cur["phi_inf"][~nc]))
    np.testing.assert_allclose(cur["phi_D"][nc], (1 - g[nc]) / g[nc], rtol=0, atol=1e-15)
    np.testing.assert_allclose(cur["phi_inf"][nc], (1 + g[nc]) / (3 * g[nc]), rtol=0, atol=1e-15)
    # γ ∈ (0.5, 1] means 2/3 ≤ φ_inf ≤ 1 (§3)
    assert cur["phi_inf"][nc].min() == pytest.approx(2 / 3) and cur["phi_inf"][nc].max() <= 1


def test_phase_diagram_quartic_matches_independent_points():
    g = np.array([0.3, 0.6, 0.9, 1.0])
    cur = phase_diagram_curves(g, family="quartic")
    for gi, pD, pinf in zip(g, cur["phi_D"], cur["phi_inf"], strict=True):
        fl = QuarticFlux(gi)
        if ref.inflexion(fl) is None:
            assert np.isnan(pinf) and np.isnan(pD)
            continue
        assert pinf == pytest.approx(ref.inflexion(fl), abs=1e-10)
        assert pD == pytest.approx(ref.point_D(fl), abs=1e-10)


@pytest.mark.parametrize(
    "gamma,phi0,expected",
    [
        (0.9, 0.08, "three-shock"),  # fig. 7(a)
        (0.9, 0.50, "semi-shock-fan"),  # fig. 7(b)
        (0.9, 0.75, "fan"),  # fig. 6(e,f): φ₊ = 0.75 > φ_inf forms a fan
        (0.35, 0.9, "three-shock"),  # convex: always three shocks
        (0.5, 1.0, "three-shock"),
        (0.0, 0.5, "three-shock"),
        (1.0, 0.01, "semi-shock-fan"),  # φ_D = 0 at γ = 1
        (1.0, 2 / 3, "fan"),  # φ_inf = 2/3 at γ = 1
    ],
)
def test_structures_of_figs_6_to_8(gamma, phi0, expected):
    assert homogeneous_structure(gamma, phi0) == expected
    assert homogeneous(phi0, SR, gamma=gamma).structure == expected


def test_structure_boundaries_of_fig_8():
    for g in np.linspace(0.0, 1.0, 21):
        for p0 in np.linspace(0.0, 1.0, 41):
            if g <= 0.5:
                want = "three-shock"
            else:
                pD, pinf = (1 - g) / g, (1 + g) / (3 * g)
                want = "three-shock" if p0 <= pD else ("semi-shock-fan" if p0 < pinf else "fan")
            assert homogeneous_structure(float(g), float(p0)) == want, (g, p0)


def test_xi_F_is_5_14_for_the_cubic():
    for g in [0.0, 0.2, 0.35, 0.5, 0.65, 0.9, 0.99]:
        A = A_independent(g)
        p0 = np.linspace(0, 1, 51)
        cur = xi_F_curve(p0, SR, gamma=g)
        pD = (1 - g) / g if g > 0.5 else 2.0
        want = np.where(p0 <= pD, 1 / (SR * A * (1 - g * p0)), p0 / (SR * A * (1 - g)))
        np.testing.assert_allclose(cur["xi_F"], want, rtol=1e-9)
        for p in [0.05, 0.4, 0.8]:
            want_p = 1 / (SR * A * (1 - g * p)) if p <= pD else p / (SR * A * (1 - g))
            assert homogeneous(p, SR, gamma=g).values["xi_F"] == pytest.approx(want_p, rel=1e-9)


def test_quadratic_xi_F_is_one_over_Sr():
    # "for the quadratic model ... ξ_F = 1/S_r, independent of the inflow concentration"
    p0 = np.linspace(0, 1, 11)
    np.testing.assert_allclose(xi_F_curve(p0, SR, gamma=0.0)["xi_F"], 1 / SR, rtol=1e-12)
    np.testing.assert_allclose(xi_F_curve(p0, 2.0, flux=make_flux("quadratic"))["xi_F"], 0.5)


def test_fig_9_trends():
    p0 = np.linspace(0.01, 0.99, 99)
    quad = 1 / SR
    c35 = xi_F_curve(p0, SR, gamma=0.35)["xi_F"]
    # γ = 0.35: "for φ₀ < 1/2 ... shorter than in the quadratic model; ... for φ₀ > 1/2 ...
    # longer" (§5.4).  By (5.14) the exact crossing is φ₀* = (1 − 1/A_γ)/γ = 0.474, not 1/2.
    A = A_independent(0.35)
    pstar = (1 - 1 / A) / 0.35
    assert 0.45 < pstar < 0.5
    assert np.all(c35[p0 < pstar] < quad) and np.all(c35[p0 > pstar] > quad)
    for g in [0.35, 0.65, 0.9]:
        cur = xi_F_curve(p0, SR, gamma=g)
        assert np.all(np.diff(cur["xi_F"]) > 0)  # "an increasing function of φ₀"
        xe = cur["xi_E"][np.isfinite(cur["xi_E"])]
        if g > 0.5:
            assert xe.size > 10 and np.all(np.diff(xe) > 0)  # fig. 9 inset
            assert np.all(np.isnan(cur["xi_E"][p0 <= (1 - g) / g]))


@pytest.mark.parametrize("gamma", [0.65, 0.9])
def test_xi_F_continuous_at_phi_D(gamma):
    # the black circles of fig. 9: both branches of (5.14) agree at φ_D
    A = A_independent(gamma)
    pD = (1 - gamma) / gamma
    cur = xi_F_curve([pD, pD + 1e-9], SR, gamma=gamma)
    assert cur["xi_F_at_phi_D"] == pytest.approx(1 / (SR * A * (1 - gamma * pD)), rel=1e-9)
    assert cur["xi_F_at_phi_D"] == pytest.approx(pD / (SR * A * (1 - gamma)), rel=1e-9)
    np.testing.assert_allclose(cur["xi_F"], cur["xi_F_at_phi_D"], rtol=1e-7)


def test_fan_infinitely_wide_as_gamma_to_1():
    xs = [homogeneous(0.5, SR, gamma=g).values["xi_F"] for g in [0.9, 0.99, 0.999]]
    assert xs[0] < xs[1] < xs[2] and xs[2] > 100 * xs[0] / 2
    assert homogeneous(0.5, SR, gamma=1.0).values["xi_F"] is None


@pytest.mark.parametrize("name", sorted(FLUXES))
@pytest.mark.parametrize("phi0", [0.03, 0.3, 0.55, 0.8, 0.97])
def test_xi_E_and_xi_F_against_independent_evaluation(name, phi0):
    fl = registry_flux(name)
    sol = homogeneous(phi0, SR, flux=fl)
    g = ref.geometry(fl, phi0, SR)
    assert sol.structure == g["structure"]
    assert sol.values["xi_F"] == pytest.approx(g["xi_F"], rel=1e-9)
    assert sol.points["F"] == pytest.approx((g["xi_F"], phi0), rel=1e-9)
    if g["structure"] == "three-shock":
        assert sol.values["xi_E"] is None and "E" not in sol.points
    else:
        assert sol.values["xi_E"] == pytest.approx(g["xi_E"], rel=1e-10)
        assert sol.points["E"] == pytest.approx((g["xi_E"], g["psi_E"]), rel=1e-10)


def test_cubic_image_point_3_7():
    g = 0.9
    sol = homogeneous(0.5, SR, gamma=g)
    assert sol.values["phi_image"] == pytest.approx(0.5 * ((1 + g) / g - 0.5), abs=1e-15)
    assert ref.image_above(CubicFlux(g), 0.5) == pytest.approx(sol.values["phi_image"], abs=1e-12)


# ---------------------------------------------------------------------------------------
# (b) an independent finite-volume solve
# ---------------------------------------------------------------------------------------

FV_CASES = [
    (CubicFlux(0.9), 0.08, 0.6),  # three shocks before F
    (CubicFlux(0.9), 0.08, 1.6),  # after F (ξ_F = 1.343): the final state
    (CubicFlux(0.35), 0.4, 1.0),  # convex
    (CubicFlux(0.9), 0.5, 1.0),  # semi-shock + fan, before E (ξ_E = 2.13)
    (CubicFlux(0.9), 0.5, 3.5),  # semi-shock-fan, between E and F
    (CubicFlux(0.65), 0.7, 2.0),  # semi-shock-fan at γ = 0.65
    (CubicFlux(0.9), 0.85, 1.0),  # fan, before E
    (CubicFlux(0.9), 0.85, 5.0),  # fan, between E and F
    (QuarticFlux(0.9), 0.3, 2.0),  # non-cubic, semi-shock-fan, integrated (5.11)
    (QuarticFlux(0.9), 0.6, 2.0),  # non-cubic, fan
    (TunuguntlaFlux(2.0), 0.5, 0.8),  # non-cubic, convex
    (CubicFlux(1.0), 0.5, 4.0),  # γ = 1: F′(1) = 0, the fan is infinitely wide
    (QuarticFlux(1.0), 0.4, 3.0),  # the same through the general-flux path
    (CubicFlux(0.5), 0.7, 1.0),  # γ = 1/2: φ_inf = φ_D = 1, three shocks
]


def fv_errors(fl, p0, xi, Ns):
    sol = homogeneous(p0, SR, flux=fl)
    errs = []
    for N in Ns:
        num, _ = march_xi_first_order(fl, SR, np.full(N, p0), xi)
        ex = ref.exact_cell_averages(sol, fl, p0, SR, xi, N)
        errs.append(float(np.mean(np.abs(num - ex))))
    return sol, np.array(errs)


@pytest.mark.parametrize("fl,p0,xi", FV_CASES, ids=lambda v: str(v))
def test_finite_volume_agrees_and_converges(fl, p0, xi):
    Ns = np.array([200, 400, 800, 1600])
    sol, errs = fv_errors(fl, p0, xi, Ns)
    assert errs[-1] < 2.5e-3, errs
    if errs[0] > 1e-8:  # before the final state is reached
        rate = -np.polyfit(np.log(Ns), np.log(errs), 1)[0]
        # observed: ≈ 1 across shocks, 0.7–0.9 with a semi-shock or a fan
        assert rate > 0.6, (errs, rate)
        assert errs[-1] < errs[0] / 2.5


def test_finite_volume_pointwise_in_the_fan():
    fl, p0, xi, N = CubicFlux(0.9), 0.5, 3.5, 1600
    sol = homogeneous(p0, SR, flux=fl)
    num, _ = march_xi_first_order(fl, SR, np.full(N, p0), xi)
    psi = (np.arange(N) + 0.5) / N
    ex = sol.phi(np.full_like(psi, xi), psi)
    away = np.min(np.abs(psi[:, None] - np.array(ref.crossings(fl, p0, SR, xi))[None, :]), axis=1)
    smooth = away > 0.05
    assert np.max(np.abs(num - ex)[smooth]) < 5e-3
    inside = smooth & (ex > 0.01) & (ex < 0.999)
    assert inside.sum() > 50  # the comparison covers the fan, not just the pure layers


# ---------------------------------------------------------------------------------------
# (c) invariants
# ---------------------------------------------------------------------------------------

INV_CASES = [(name, p0) for name in sorted(FLUXES) for p0 in [0.02, 0.3, 0.5, 0.65, 0.8, 0.98]]


def xi_samples(sol):
    xs = [0.0, 1e-6]
    for k in ("xi_E", "xi_F"):
        v = sol.values[k]
        if v is not None:
            xs += [v * (1 - 1e-7), v, v * (1 + 1e-7)]
    xs += list(np.linspace(0, sol.domain[1], 13)[1:])
    return xs


@pytest.mark.parametrize("name,p0", INV_CASES)
def test_mass_is_conserved_at_every_xi(name, p0):
    fl = registry_flux(name)
    sol = homogeneous(p0, SR, flux=fl)
    for xi in xi_samples(sol):
        br = ref.crossings(fl, p0, SR, xi)
        m = ref.piecewise_integral(lambda p, xi=xi: sol.phi(np.full_like(p, xi), p), br, 0, 1)
        assert m == pytest.approx(p0, abs=1e-9), (xi, m)


@pytest.mark.parametrize("name,p0", INV_CASES)
def test_bounds_and_shape(name, p0):
    sol = homogeneous(p0, SR, flux=registry_flux(name))
    x = np.linspace(0, sol.domain[1], 157)
    y = np.linspace(0, 1, 101)
    raw = np.asarray(sol.phi_fn(*np.broadcast_arrays(x[None, :], y[:, None])))
    assert raw.shape == (101, 157)
    assert np.all(np.isfinite(raw)) and raw.min() >= 0.0 and raw.max() <= 1.0
    assert sol.phi(0.3, 0.4).shape == ()
    assert sol.phi(np.zeros((2, 3, 4)), 0.5).shape == (2, 3, 4)


def _phi_sides(sol, xi, psi, delta=1e-7):
    below = sol.phi(xi, np.clip(psi - delta, 0, 1))
    above = sol.phi(xi, np.clip(psi + delta, 0, 1))
    return below, above


@pytest.mark.parametrize("name,p0", INV_CASES)
def test_jump_condition_on_every_shock(name, p0):
    fl = registry_flux(name)
    sol = homogeneous(p0, SR, flux=fl)
    shocks = sol.features_of_kind("shock") + sol.features_of_kind("semi-shock")
    assert shocks
    for f in shocks:
        if f.xi.size == 2:  # straight: the exact slope, sampled along the segment
            t = np.linspace(0.02, 0.98, 25)
            xi = f.xi[0] + t * (f.xi[1] - f.xi[0])
            psi = f.psi[0] + t * (f.psi[1] - f.psi[0])
            slope = np.full_like(t, (f.psi[1] - f.psi[0]) / (f.xi[1] - f.xi[0]))
            tol = 1e-9
        else:  # curved (EF): three-point Lagrange derivative at interior samples, O(h²)
            j = np.arange(1, f.xi.size - 1, 7)
            x0, x1, x2 = f.xi[j - 1], f.xi[j], f.xi[j + 1]
            y0, y1, y2 = f.psi[j - 1], f.psi[j], f.psi[j + 1]
            slope = (
                y0 * (x1 - x2) / ((x0 - x1) * (x0 - x2))
                + y1 * (2 * x1 - x0 - x2) / ((x1 - x0) * (x1 - x2))
                + y2 * (x1 - x0) / ((x2 - x0) * (x2 - x1))
            )
            xi, psi = x1, y1
            tol = 2e-4
        lo, hi = _phi_sides(sol, xi, psi)
        assert np.all(np.abs(hi - lo) > 1e-3), f.name  # a real discontinuity
        chord = -SR * (fl.F(hi) - fl.F(lo)) / (hi - lo)  # (4.9)
        np.testing.assert_allclose(slope, chord, rtol=tol, atol=tol, err_msg=f.name)


@pytest.mark.parametrize(
    "name,p0", [("cubic", 0.2), ("cubic", 0.5), ("cubic", 0.7), ("quartic", 0.05), ("quartic", 0.4)]
)
def test_semi_shock_tangency(name, p0):
    fl = registry_flux(name)
    sol = homogeneous(p0, SR, flux=fl)
    (ss,) = sol.features_of_kind("semi-shock")
    assert ss.name == "AE"
    xi = np.linspace(0.05, 0.95, 9) * ss.xi[-1]
    slope = (ss.psi[-1] - ss.psi[0]) / (ss.xi[-1] - ss.xi[0])
    lo, hi = _phi_sides(sol, xi, slope * xi, 1e-9)
    np.testing.assert_allclose(hi, p0, atol=1e-12)  # φ₊ = φ₀ above
    # the rear characteristic is tangent to the semi-shock: F′(φ₋) = chord (3.6)
    np.testing.assert_allclose(-SR * fl.dF(lo), slope, rtol=1e-6)
    np.testing.assert_allclose(fl.dF(lo), (fl.F(hi) - fl.F(lo)) / (hi - lo), rtol=1e-6)


@pytest.mark.parametrize("name,p0", INV_CASES)
def test_named_points_lie_on_their_curves(name, p0):
    fl = registry_flux(name)
    sol = homogeneous(p0, SR, flux=fl)
    P = sol.points
    assert P["A"] == (0.0, 0.0) and P["B"] == (0.0, 1.0)
    F0 = float(fl.F(p0))
    xF, yF = P["F"]
    assert yF == pytest.approx(p0, abs=1e-12)  # (5.4b), (5.13b)
    assert 1 - SR * F0 / p0 * (P.get("E", P["F"])[0]) == pytest.approx(
        P.get("E", P["F"])[1], abs=1e-12
    )  # E (or F) on BE/BF (5.3)
    if sol.structure == "three-shock":
        assert SR * F0 / (1 - p0) * xF == pytest.approx(yF, abs=1e-12)  # F on AF (5.2)
    else:
        xE, yE = P["E"]
        top = ref.geometry(fl, p0, SR)["phi_top"]
        assert -SR * float(fl.dF(top)) * xE == pytest.approx(yE, abs=1e-10)  # E on AE (5.6)
        # E and F on EF: the first integral (5.12a) at φ₀° (or φ₀) and at φ = 1
        assert SR * xE * float(fl.F(top) - top * fl.dF(top)) == pytest.approx(p0, rel=1e-10)
        assert SR * xF * float(-fl.dF(1.0)) == pytest.approx(p0, rel=1e-9)
        ef = sol.feature("EF")
        assert (ef.xi[0], ef.psi[0]) == pytest.approx(P["E"], rel=1e-9)
        assert (ef.xi[-1], ef.psi[-1]) == pytest.approx(P["F"], rel=1e-9)
        # every sample of EF satisfies (5.12): the fan value there obeys the first integral
        phs = ref.ef_point
        for xi, psi in zip(ef.xi[1:-1:20], ef.psi[1:-1:20], strict=True):
            assert phs(fl, p0, SR, top, xi)[1] == pytest.approx(psi, abs=1e-8)
    assert P["G"][1] == pytest.approx(p0) and P["G"][0] == pytest.approx(sol.domain[1])
    for f in sol.features:
        ends = [(f.xi[0], f.psi[0]), (f.xi[-1], f.psi[-1])]
        for letter, ptxy in zip(f.name, ends, strict=False):
            if letter in P and not (letter == "F" and "F" not in P):
                assert ptxy == pytest.approx(P[letter], rel=1e-9, abs=1e-12), f.name


@pytest.mark.parametrize(
    "name,p0",
    [
        ("cubic", 0.08),
        ("cubic", 0.5),
        ("cubic", 0.85),
        ("quartic", 0.3),
        ("quartic", 0.6),
        ("tunuguntla", 0.5),
        ("cubic-1", 0.5),  # γ = 1: F at infinity, EF unbounded
    ],
)
def test_characteristics_are_straight_lines_of_constant_phi(name, p0):
    fl = CubicFlux(1.0) if name == "cubic-1" else registry_flux(name)
    sol = homogeneous(p0, SR, flux=fl)
    chars = sol.characteristics(24)
    assert len(chars) >= 12 and all(c.kind == "characteristic" for c in chars)
    for c in chars:
        t = np.linspace(0.01, 0.99, 11)
        x = c.xi[0] + t * (c.xi[-1] - c.xi[0])
        y = c.psi[0] + t * (c.psi[-1] - c.psi[0])
        ph = sol.phi(x, y)
        assert np.ptp(ph) < 1e-9
        slope = (c.psi[-1] - c.psi[0]) / (c.xi[-1] - c.xi[0])
        assert slope == pytest.approx(-SR * float(fl.dF(ph[0])), rel=1e-9, abs=1e-12)  # (4.7)
        if c.xi[-1] < sol.domain[1] * (1 - 1e-9):  # it ends where it meets a shock
            beyond = sol.phi(c.xi[-1] + 1e-7, c.psi[-1] + 1e-7 * slope)
            assert abs(beyond - ph[0]) > 1e-6


def test_ode_route_agrees_with_first_integral():
    fl = QuarticFlux(0.9)
    a = homogeneous(0.3, SR, flux=fl, method="ode")
    b = homogeneous(0.3, SR, flux=fl, method="closed")
    assert a.values["xi_F"] == pytest.approx(ref.geometry(fl, 0.3, SR)["xi_F"], rel=1e-9)
    x, y, fa = a.raster(200, 100)
    _, _, fb = b.raster(200, 100)
    assert np.mean(fa != fb) < 2e-3  # only samples within ~1e-9 of EF may differ


@pytest.mark.parametrize("prof", sorted(PROFILES))
def test_physical_map(prof):
    p = make_profile(prof)
    sol = homogeneous(0.5, SR, gamma=0.9)
    z = np.linspace(0, 1, 50)
    x = np.full_like(z, 2.0)
    np.testing.assert_array_equal(sol.phi_xz(x, z, p), sol.phi(x, p.psi(z)))
    phys = sol.to_physical(p)
    assert phys.points["E"][1] == pytest.approx(float(p.z_of_psi(sol.points["E"][1])), abs=1e-10)


# ---------------------------------------------------------------------------------------
# degenerate inputs and errors
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("gamma", [0.0, 0.5, 1.0, 0.9])
@pytest.mark.parametrize("p0", [0.0, 1.0])
def test_pure_inflow_is_the_pure_state(gamma, p0):
    sol = homogeneous(p0, SR, gamma=gamma)
    assert sol.structure in STRUCTURES
    x, y, f = sol.raster(50, 40)
    assert np.all(f == p0)
    for v in sol.values.values():
        assert v is None or math.isfinite(v)
    assert all(math.isfinite(c) for pt in sol.points.values() for c in pt)


@pytest.mark.parametrize("gamma", [0.6, 0.9, 1.0])
@pytest.mark.parametrize("which", ["phi_D", "phi_inf"])
def test_exactly_on_the_boundaries(gamma, which):
    pD, pinf = (1 - gamma) / gamma, (1 + gamma) / (3 * gamma)
    p0 = pD if which == "phi_D" else pinf
    if p0 <= 0:
        return  # φ_D = 0 at γ = 1 is the pure-inflow case above
    sol = homogeneous(p0, SR, gamma=gamma)
    assert sol.structure == ("three-shock" if which == "phi_D" else "fan")
    # the neighbouring structure gives the same ξ_F (continuity across fig. 8's boundaries)
    nb = homogeneous(p0 * (1 + 1e-10) if which == "phi_D" else p0 * (1 - 1e-10), SR, gamma=gamma)
    if sol.values["xi_F"] is not None:
        assert sol.values["xi_F"] == pytest.approx(nb.values["xi_F"], rel=1e-8)
    for xi in [0.5, 1.5, 3.0]:
        br = ref.crossings(CubicFlux(gamma), p0, SR, xi)
        m = ref.piecewise_integral(lambda p, xi=xi: sol.phi(np.full_like(p, xi), p), br, 0, 1)
        assert m == pytest.approx(p0, abs=1e-9)


@pytest.mark.parametrize(
    "kwargs,word",
    [
        ({"phi0": 1.2, "gamma": 0.5}, "phi0"),
        ({"phi0": -0.1, "gamma": 0.5}, "phi0"),
        ({"phi0": 0.5, "gamma": 1.5}, "gamma"),
        ({"phi0": 0.5, "gamma": -0.5}, "gamma"),
        ({"phi0": 0.5, "gamma": 0.5, "Sr": 0.0}, "Sr"),
        ({"phi0": 0.5, "gamma": 0.5, "Sr": -1.0}, "Sr"),
        ({"phi0": 0.5}, "gamma"),
        ({"phi0": 0.5, "gamma": 0.5, "flux": CubicFlux(0.5)}, "exactly one"),
        ({"phi0": float("nan"), "gamma": 0.5}, "phi0"),
    ],
)
def test_bad_input_raises_value_error(kwargs, word):
    with pytest.raises(ValueError, match=word):
        homogeneous(**kwargs)


# ---------------------------------------------------------------------------------------
# (d) properties over the whole (γ, φ₀) square
# ---------------------------------------------------------------------------------------

unit = st.floats(0.0, 1.0, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(family=st.sampled_from(["cubic", "quartic"]), gamma=unit, p0=unit, frac=unit)
@example(family="cubic", gamma=0.0, p0=0.0, frac=0.5)
@example(family="cubic", gamma=1.0, p0=1.0, frac=0.5)
@example(family="cubic", gamma=0.5, p0=1.0, frac=0.3)
@example(family="cubic", gamma=1.0, p0=0.0, frac=0.3)
@example(family="cubic", gamma=0.9, p0=1 / 9, frac=0.9)
@example(family="cubic", gamma=0.9, p0=(1 + 0.9) / 2.7, frac=0.9)
@example(family="cubic", gamma=1.0, p0=2 / 3, frac=0.7)
@example(family="quartic", gamma=1.0, p0=0.5, frac=0.7)
@example(family="quartic", gamma=1.0, p0=1.0, frac=0.7)
def test_property_square(family, gamma, p0, frac):
    # A black-box F(φ) cannot resolve 1 − φ below ~1e-13 when F′(1) ≈ 0 (documented limit
    # of the general-flux path; the cubic works in q = 1 − φ and has no such limit).
    assume(family == "cubic" or not (0.0 < 1.0 - p0 < 1e-12))
    fl = make_flux(family, gamma=gamma)
    sol = homogeneous(p0, SR, flux=fl)
    assert sol.structure in STRUCTURES
    assert sol.problem == "homogeneous"
    xs = np.linspace(0, sol.domain[1], 31)
    ys = np.linspace(0, 1, 41)
    raw = np.asarray(sol.phi_fn(*np.broadcast_arrays(xs[None, :], ys[:, None])))
    assert np.all(np.isfinite(raw)) and raw.min() >= 0 and raw.max() <= 1
    for v in sol.values.values():
        assert v is None or math.isfinite(v)
    xi = frac * sol.domain[1]
    if 0.0 < p0 < 1.0:
        edges = [v for v in (ref.point_D(fl), ref.inflexion(fl)) if v is not None]
        if all(abs(p0 - v) > 1e-9 for v in edges):  # on a boundary both names are right
            assert sol.structure == ref.structure(fl, p0)
        br = ref.crossings(fl, p0, SR, xi)
        m = ref.piecewise_integral(lambda p: sol.phi(np.full_like(p, xi), p), br, 0, 1)
        assert m == pytest.approx(p0, abs=1e-9)
    else:
        assert np.all(raw == p0)


@pytest.mark.parametrize("p0", [0.05, 0.3, 0.5, 0.8])
def test_user_flux_with_F_only_reproduces_the_cubic_closed_forms(p0):
    # CustomFlux with finite-difference derivatives goes through every numerical fallback
    # (root-found image point, Newton fan inverse, integrated (5.11)); compare with (5.14)
    # and (5.8) written out for the cubic with an independently maximised A_γ
    g = 0.9
    sol = homogeneous(p0, SR, flux=CustomFlux(lambda p: p * (1 - p) * (1 - g * p)))
    A = A_independent(g)
    pD = (1 - g) / g
    xi_F = 1 / (SR * A * (1 - g * p0)) if p0 <= pD else p0 / (SR * A * (1 - g))
    assert sol.values["xi_F"] == pytest.approx(xi_F, rel=1e-8)
    if p0 > pD:
        top = 0.5 * ((1 + g) / g - p0) if p0 < (1 + g) / (3 * g) else p0  # (3.7)
        F0 = A * p0 * (1 - p0) * (1 - g * p0)
        dtop = A * (3 * g * top**2 - 2 * (1 + g) * top + 1)
        assert sol.values["xi_E"] == pytest.approx(p0 / (SR * (F0 - p0 * dtop)), rel=1e-8)
    for xi in [0.5, 2.0, 5.0]:
        br = ref.crossings(CubicFlux(g), p0, SR, xi)
        m = ref.piecewise_integral(lambda p, xi=xi: sol.phi(np.full_like(p, xi), p), br, 0, 1)
        assert m == pytest.approx(p0, abs=1e-7)


@pytest.mark.parametrize("name", sorted(FLUXES))
@pytest.mark.parametrize("Sr", [1e-6, 0.5, 3.0, 1e6])
def test_Sr_only_rescales_xi(name, Sr):
    # (4.3): φ(ξ, ψ; S_r) = φ(S_r ξ, ψ; 1), so ξ_F, ξ_E scale as 1/S_r and the fields agree
    fl = registry_flux(name)
    for p0 in [0.3, 0.8]:
        a, b = homogeneous(p0, Sr, flux=fl), homogeneous(p0, 1.0, flux=fl)
        assert a.values["xi_F"] == pytest.approx(b.values["xi_F"] / Sr, rel=1e-9)
        if b.values["xi_E"] is not None:
            assert a.values["xi_E"] == pytest.approx(b.values["xi_E"] / Sr, rel=1e-9)
        xi = np.linspace(0, b.domain[1], 97)[None, :]
        psi = np.linspace(0, 1, 61)[:, None]
        fa, fb = a.phi(xi / Sr, psi), b.phi(xi, psi)
        assert np.all(np.isfinite(fa))
        assert np.mean(np.abs(fa - fb) > 1e-7) < 2e-3  # only samples on a discontinuity
