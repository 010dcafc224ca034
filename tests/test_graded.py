"""Normally graded inflow (part 2 §6): reference numbers, finite volumes, invariants, properties.

Everything is checked against something outside ``segcore.inflow.graded``: the printed cubic
formulas of part 2 (re-typed here), the numbers quoted in §6.3/§6.4, an independent
first-order Godunov solve, and invariants (mass, jump condition (4.9), tangency (3.6)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy import integrate, optimize

from segcore.flux import CubicFlux, CustomFlux, QuarticFlux, TunuguntlaFlux
from segcore.inflow.graded import (
    STRUCTURES,
    gamma_from_ratio,
    graded,
    graded_structure,
    ratio_xiC_xiB,
    transition_curve,
    transition_psiA,
)
from segcore.inflow.graded_fan import fan_shock
from segcore.numerics.godunov import cell_averages, march_xi_first_order
from segcore.profiles import BagnoldProfile, ExponentialProfile

SR = 0.5  # figs 10 and 13


def A_of(g: float) -> float:
    """A_γ by bounded maximisation of φ(1−φ)(1−γφ) (independent of (3.5))."""
    res = optimize.minimize_scalar(
        lambda p: -p * (1 - p) * (1 - g * p),
        bounds=(0, 1),
        method="bounded",
        options={"xatol": 1e-13},
    )
    return 0.25 / (-res.fun)


def mass(sol, xi: float) -> float:
    """∫₀¹ φ dψ at ξ, integrated piecewise between the feature crossings."""
    br = sorted({0.0, 1.0, *[c for c in sol.crossings(xi) if 0.0 < c < 1.0]})
    tot = 0.0
    for a, b in zip(br[:-1], br[1:], strict=True):
        if b - a < 1e-14:
            continue
        v, _ = integrate.quad(
            lambda p: float(sol.phi(np.array([xi]), np.array([p]))[0]),
            a,
            b,
            epsabs=1e-13,
            epsrel=1e-12,
            limit=200,
        )
        tot += v
    return tot


# ---------------------------------------------------------------------------------------
# (a) the reference's numbers and printed cubic formulas
# ---------------------------------------------------------------------------------------


def test_bagnold_maps_psiA_half_to_zA_0676():
    # fig. 13 caption: ψ_A = 0.50 (which maps to z_A = 0.676)
    sol = graded(0.5, SR, gamma=0.65)
    phys = sol.to_physical(BagnoldProfile())
    assert round(phys.points["A"][1], 3) == 0.676
    # FG is translated to z(1 − ψ_A) (§6.4)
    assert phys.points["F"][1] == pytest.approx(float(BagnoldProfile().z_of_psi(0.5)), abs=1e-12)


@pytest.mark.parametrize("g", [0.0, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9, 1.0])
@pytest.mark.parametrize("pa", [0.1, 0.374, 0.5, 0.8])
def test_points_B_C_against_63_64_613(g, pa):
    sol = graded(pa, SR, gamma=g)
    A = A_of(g)
    assert sol.values["xi_B"] == pytest.approx(pa / (SR * A), rel=1e-9)  # (6.3)
    if g <= 0.5:
        xiC = (1 - pa) / (SR * A * (1 - g))  # (6.4)
    else:
        xiC = 4 * g * (1 - pa) / (SR * A)  # (6.13)
    assert sol.values["xi_C_formula"] == pytest.approx(xiC, rel=1e-9)
    if sol.params["variant"] is None:
        assert sol.values["xi_C"] == pytest.approx(xiC, rel=1e-9)
        assert sol.points["C"] == pytest.approx((xiC, 1.0), rel=1e-9)


@pytest.mark.parametrize("g,pa", [(0.35, 0.5), (0.65, 0.5), (0.0, 0.3), (0.8, 0.95)])
def test_phi_F_and_xi_F_against_69_610(g, pa):
    sol = graded(pa, SR, gamma=g)
    assert sol.structure != "nonconvex-semi-shock"
    pf = sol.values["phi_F"]
    rhs = pf**2 * (1 + g - 2 * g * pf) / ((1 - pf) ** 2 * (1 - 2 * g * pf))  # (6.9), cubic
    assert rhs == pytest.approx((1 - pa) / pa, rel=1e-10)
    A = A_of(g)
    assert sol.values["xi_F"] == pytest.approx(
        (1 - pa) / (SR * A * pf**2 * (1 + g - 2 * g * pf)), rel=1e-9
    )
    assert sol.points["F"][1] == pytest.approx(1 - pa, abs=1e-14)  # (6.10b)


@pytest.mark.parametrize("g,pa", [(0.9, 0.5), (0.75, 0.3), (1.0, 0.5), (0.6, 0.03)])
def test_point_D_against_614_and_F_against_624(g, pa):
    sol = graded(pa, SR, gamma=g)
    assert sol.structure == "nonconvex-semi-shock"
    A = A_of(g)
    xiD = pa * g**2 / (SR * A * (2 * g - 1) ** 3)  # (6.14)
    psiD = pa * (1 - g) ** 2 * (3 * g - 1) / (2 * g - 1) ** 3
    assert sol.points["D"] == pytest.approx((xiD, psiD), rel=1e-9, abs=1e-13)
    # (6.24)-(6.25) at φ = φ_D, with φ_E from (6.18) = (6.6), all re-typed here
    pD = (1 - g) / g

    def xiDE(u):
        return pa * g**2 / (SR * A) * (256 / ((2 * g - 1) * (3 * g * u - (1 + g)) ** 8)) ** (1 / 3)

    def xiCE(u):
        return (1 - pa) / (SR * A * u**2 * (1 + g - 2 * g * u))

    pE = optimize.brentq(lambda u: xiDE(u) - xiCE(u), max(pD, 1e-9), 1 / (2 * g), xtol=1e-15)
    assert sol.values["phi_E"] == pytest.approx(pE, rel=1e-10)

    def g1(u):
        return A / (4 * g) * u * (1 + g - g * u) ** 2

    def g2(u):
        return pa * g / SR * (4 / (2 * g - 1)) ** (1 / 3) * u * abs(3 * g * u - (1 + g)) ** (-2 / 3)

    if g < 1:
        xiF = (g1(pE) * xiDE(pE) + g2(pD) - g2(pE)) / g1(pD)  # (6.24a)
        assert sol.values["xi_F"] == pytest.approx(xiF, rel=1e-10)
    else:
        assert sol.values["xi_F"] == math.inf  # g1(φ_D = 0) = 0: F at infinity


def test_transition_curve_626_is_the_structure_boundary():
    gs = np.linspace(0.52, 1.0, 13)
    curve = transition_curve(gs)
    for g, pa in zip(gs, curve, strict=True):
        # the general criterion φ_F = φ_D reproduces the printed polynomial (6.26)
        assert transition_psiA(gamma=g) == pytest.approx(pa, rel=1e-12, abs=1e-14)
        assert graded_structure(min(pa + 1e-6, 1.0), gamma=g) == "nonconvex-shock"
        if pa > 1e-6:
            assert graded_structure(pa - 1e-6, gamma=g) == "nonconvex-semi-shock"
        # exactly on the curve: D = E = F, a finite shock structure
        sol = graded(float(pa), SR, gamma=g)
        assert sol.structure == "nonconvex-shock"
        if g < 1:
            assert math.isfinite(sol.values["xi_F"])
            xiD = pa * g**2 / (SR * A_of(g) * (2 * g - 1) ** 3)
            assert sol.values["xi_F"] == pytest.approx(xiD, rel=1e-7)
    assert np.all(np.isnan(transition_curve([0.0, 0.3, 0.5])))


def test_ratio_quadratic_is_627_and_cubic_628_629():
    for pa in (0.2, 0.5, 0.7):
        # quadratic: ξ_C/ξ_B = (1 − ψ_A)/ψ_A (6.27), from the solution's own points
        sol = graded(pa, 1.0, gamma=0.0)
        assert sol.values["xi_C"] / sol.values["xi_B"] == pytest.approx((1 - pa) / pa, rel=1e-12)
        assert ratio_xiC_xiB(pa, gamma=0.0) * pa / (1 - pa) == pytest.approx(1.0, rel=1e-12)
        for g in (0.2, 0.46, 0.5):
            assert ratio_xiC_xiB(pa, gamma=g) == pytest.approx((1 - pa) / pa / (1 - g), rel=1e-12)
        for g in (0.6, 0.9, 1.0):
            assert ratio_xiC_xiB(pa, gamma=g) == pytest.approx(4 * g * (1 - pa) / pa, rel=1e-12)


def test_gamma_046_from_ratio_186_section_63():
    # (6.31)-(6.32): normalised ratio 1.86 → γ = 0.46
    assert round(gamma_from_ratio(1.86, 0.374, normalised=True), 2) == 0.46
    # from the measured ξ_B = 0.17, ξ_C = 0.53 with the printed ψ_A = 0.374
    assert round(gamma_from_ratio(0.53 / 0.17, 0.374), 2) == 0.46
    # ERRATA 3: β = 3.3 maps z_A = 0.7 to ψ_A = 0.3475, which gives a smaller γ
    pa = float(ExponentialProfile(3.3).psi(0.7))
    assert round(pa, 4) == 0.3475
    g = gamma_from_ratio(0.53 / 0.17, pa)
    assert round(g, 2) == 0.40
    # round trip through the forward ratio, both branches
    for gg in (0.0, 0.3, 0.5, 0.7, 1.0):
        assert gamma_from_ratio(ratio_xiC_xiB(0.4, gamma=gg), 0.4) == pytest.approx(gg, abs=1e-12)


@pytest.mark.parametrize("bad", [0.5, 10.0, -1.0, float("nan")])
def test_gamma_from_ratio_rejects_unattainable(bad):
    with pytest.raises(ValueError, match="ratio"):
        gamma_from_ratio(bad, 0.5)


@pytest.mark.parametrize(
    "kw", [dict(psiA=1.2), dict(psiA=-0.1), dict(gamma=1.5), dict(Sr=0.0), dict(Sr=-1.0)]
)
def test_bad_input_names_parameter(kw):
    args = dict(psiA=0.5, Sr=1.0, gamma=0.5)
    args.update(kw)
    with pytest.raises(ValueError, match=next(iter(kw))):
        graded(args["psiA"], args["Sr"], gamma=args["gamma"])


# ---------------------------------------------------------------------------------------
# (b) the general-flux fallbacks against the cubic closed forms
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("g,pa", [(0.9, 0.5), (0.8, 0.2), (1.0, 0.04), (0.7, 0.6)])
def test_numerical_path_matches_cubic_closed_forms(g, pa):
    # a CustomFlux with the cubic's shape goes through root finding and solve_ivp
    cf = CustomFlux(
        lambda p: p * (1 - p) * (1 - g * p),
        lambda p: 3 * g * p * p - 2 * (1 + g) * p + 1,
        lambda p: 6 * g * p - 2 * (1 + g),
    )
    exact = graded(pa, SR, gamma=g)
    num = graded(pa, SR, flux=cf)
    assert num.structure == exact.structure
    assert num.params["variant"] == exact.params["variant"]
    for k in exact.points:
        if math.isfinite(exact.points[k][0]):
            assert num.points[k] == pytest.approx(exact.points[k], rel=1e-7, abs=1e-9)
    xi = np.linspace(0.0, exact.domain[1], 60)[None, :]
    psi = np.linspace(0.0, 1.0, 61)[:, None]
    diff = np.abs(num.phi(xi, psi) - exact.phi(xi, psi))
    # identical away from the discontinuities (a mismatch there moves at most a few cells)
    assert np.mean(diff) < 2e-4
    assert np.median(diff) < 1e-7


@pytest.mark.parametrize("g,pa", [(0.9, 0.5), (0.7, 0.3)])
def test_shock_ODE_of_solve_ivp_matches_624(g, pa):
    sol = graded(pa, SR, gamma=g)
    geo = sol.geometry
    lo, hi, ef = geo.shocks[0]
    ode, _ = fan_shock(geo.fan, 0.0, hi, float(ef.xi(hi)), lo)
    s = np.linspace(lo, hi, 9)
    assert ode.xi(s) == pytest.approx(ef.xi(s), rel=1e-10)


@pytest.mark.parametrize("which", ["b", "c"])
@pytest.mark.parametrize("f", [QuarticFlux(0.4), TunuguntlaFlux(3.0)], ids=["quartic", "tunug"])
def test_closed_forms_66_68_solve_65_67(which, f):
    # (6.6)/(6.8) are the first integrals of (6.5)/(6.7): integrate those ODEs with solve_ivp
    pa = 0.45
    sol = graded(pa, SR, flux=f)
    geo = sol.geometry
    F, dF, d2F = f.F, f.dF, f.d2F

    def rhs(s, y):
        if which == "c":
            return y * s * d2F(s) / (F(s) - s * dF(s))  # (6.5)
        return y * (-(1 - s) * d2F(s)) / (F(s) + (1 - s) * dF(s))  # (6.7)

    if which == "c":
        s0, s1, y0 = geo.s_top, geo.phi_F, geo.xi_C
    else:
        s0, s1, y0 = 0.0, geo.phi_F, geo.xi_B
    r = integrate.solve_ivp(rhs, (s0, s1), [y0], rtol=1e-11, atol=1e-13, method="DOP853")
    end = geo.xi_cf(np.array(s1)) if which == "c" else geo.xi_bf(np.array(s1))
    assert float(r.y[0, -1]) == pytest.approx(float(end), rel=1e-8)
    assert float(end) == pytest.approx(sol.values["xi_F"], rel=1e-12)


# ---------------------------------------------------------------------------------------
# (c) the independent finite-volume solve
# ---------------------------------------------------------------------------------------


def fv_profiles(flux, pa, Sr, xis, n):
    phi = cell_averages(lambda p: np.where(p >= pa, 1.0, 0.0), n)
    out, x0 = [], 0.0
    for x in xis:
        phi, _ = march_xi_first_order(flux, Sr, phi, x - x0)
        x0 = x
        out.append(phi.copy())
    return out


CASES = [
    (0.35, 0.5, "convex", None),
    (0.65, 0.5, "nonconvex-shock", None),
    (0.9, 0.5, "nonconvex-semi-shock", None),
    (0.75, 0.12, "nonconvex-semi-shock", None),
    (1.0, 0.05, "nonconvex-semi-shock", "DE meets AC"),
]


@pytest.mark.parametrize("g,pa,structure,variant", CASES)
def test_fv_agrees_with_exact_profiles(g, pa, structure, variant):
    sol = graded(pa, 1.0, gamma=g)
    assert (sol.structure, sol.params["variant"]) == (structure, variant)
    end = sol.values["xi_F"] if math.isfinite(sol.values["xi_F"]) else 1.2 * sol.values["xi_C"]
    xis = [0.25 * end, 0.5 * end, 0.8 * end]
    n = 800
    fv = fv_profiles(sol.flux, pa, 1.0, xis, n)
    for x, ph in zip(xis, fv, strict=True):
        ex = cell_averages(lambda p, x=x: sol.phi(np.full_like(p, x), p), n)
        assert np.mean(np.abs(ph - ex)) < 1.2e-2


@pytest.mark.parametrize("g,pa,structure,variant", CASES[:3] + CASES[4:])
def test_fv_L1_error_falls_under_refinement(g, pa, structure, variant):
    sol = graded(pa, 1.0, gamma=g)
    x = 0.5 * (sol.values["xi_F"] if math.isfinite(sol.values["xi_F"]) else sol.values["xi_C"])
    errs = []
    for n in (200, 400, 800, 1600):
        (ph,) = fv_profiles(sol.flux, pa, 1.0, [x], n)
        ex = cell_averages(lambda p: sol.phi(np.full_like(p, x), p), n)
        errs.append(float(np.mean(np.abs(ph - ex))))
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.diff(errs) < 0), errs
    assert rates.mean() > 0.5, (errs, rates)  # first order with discontinuities: ~0.5–1


def test_non_cubic_flux_end_to_end():
    f = QuarticFlux(0.7)
    assert not f.convex
    t = transition_psiA(flux=f)
    sols = {pa: graded(pa, 1.0, flux=f) for pa in (0.5 * t, 0.5 * (1 + t))}
    assert {s.structure for s in sols.values()} == {"nonconvex-semi-shock", "nonconvex-shock"}
    for pa, sol in sols.items():
        end = sol.values["xi_F"]
        xs = [0.45 * end]
        fv = fv_profiles(f, pa, 1.0, xs, 800)
        for x, ph in zip(xs, fv, strict=True):
            ex = cell_averages(lambda p, x=x, sol=sol: sol.phi(np.full_like(p, x), p), 800)
            assert np.mean(np.abs(ph - ex)) < 1e-2
            assert mass(sol, x) == pytest.approx(1 - pa, abs=1e-9)


# ---------------------------------------------------------------------------------------
# (d) invariants
# ---------------------------------------------------------------------------------------

INV = [
    (0.35, 0.5),
    (0.5, 0.5),
    (0.65, 0.5),
    (0.9, 0.5),
    (0.9, 0.2),
    (1.0, 0.5),
    (1.0, 0.05),
    (0.0, 0.3),
]


@pytest.mark.parametrize("g,pa", INV)
def test_mass_is_conserved_at_every_xi(g, pa):
    sol = graded(pa, SR, gamma=g)
    for x in np.linspace(0.0, sol.domain[1], 9)[1:]:
        assert mass(sol, float(x)) == pytest.approx(1 - pa, abs=1e-9)


@pytest.mark.parametrize("g,pa", INV)
def test_phi_bounds_unclipped(g, pa):
    sol = graded(pa, SR, gamma=g)
    xi = np.linspace(0.0, sol.domain[1], 300)[None, :]
    psi = np.linspace(0.0, 1.0, 201)[:, None]
    raw = sol.phi_fn(*np.broadcast_arrays(xi, psi))
    assert np.all(np.isfinite(raw)) and raw.min() >= 0.0 and raw.max() <= 1.0


def _slope(fn, t, h=1e-6):
    (x1, p1), (x0, p0) = fn(np.array([t + h])), fn(np.array([t - h]))
    return float((p1 - p0)[0] / (x1 - x0)[0])


@pytest.mark.parametrize("g,pa", INV[:-1])
def test_jump_condition_and_semi_shock_tangency(g, pa):
    sol = graded(pa, SR, gamma=g)
    f = sol.flux
    for name, (fn, a, b) in sol.params_fn.items():
        kind = sol.feature(name).kind
        if kind not in ("shock", "semi-shock") or name == "FG" or b - a < 1e-6:
            continue
        for t in np.linspace(a, b, 7)[1:-1]:
            x, p = (float(v[0]) for v in fn(np.array([t])))
            d = 1e-10 if kind == "semi-shock" else 1e-7
            up = float(sol.phi(np.array([x]), np.array([p + d]))[0])
            dn = float(sol.phi(np.array([x]), np.array([p - d]))[0])
            if abs(up - dn) < 1e-6:
                continue
            jump = -SR * (float(f.F(up)) - float(f.F(dn))) / (up - dn)  # (4.9)
            assert _slope(fn, t) == pytest.approx(jump, rel=2e-4, abs=2e-5), name
            if kind == "semi-shock":  # tangent to the characteristic below (3.6)
                assert jump == pytest.approx(-SR * float(f.dF(dn)), rel=2e-4, abs=2e-5)


@pytest.mark.parametrize("g,pa", INV[:-1])
def test_named_points_lie_on_their_curves(g, pa):
    sol = graded(pa, SR, gamma=g)
    P = sol.points
    assert P["A"] == (0.0, pa) and P["B"][1] == 0.0 and P["C"][1] == 1.0
    assert P["F"][1] == pytest.approx(1 - pa, abs=1e-14)
    f = sol.flux

    def ends(name):
        fn, a, b = sol.params_fn[name]
        return [tuple(float(v[0]) for v in fn(np.array([t]))) for t in (a, b)]

    if math.isfinite(P["F"][0]):
        assert ends("FG")[0] == pytest.approx(P["F"])
    # B on the φ = 0 characteristic (6.2) and at the start of BF/BD
    assert P["B"][1] == pytest.approx(pa - SR * float(f.dF(0.0)) * P["B"][0], abs=1e-13)
    if sol.structure == "nonconvex-semi-shock":
        assert ends("BD")[0] == pytest.approx(P["B"], abs=1e-12)
        assert ends("BD")[1] == pytest.approx(P["D"], rel=1e-9)
        assert ends("DE")[0] == pytest.approx(P["D"], rel=1e-9)
        assert ends("DE")[1] == pytest.approx(P["E"], rel=1e-9)
        if sol.params["variant"] is None:
            assert ends("CE")[0] == pytest.approx(P["E"], rel=1e-9)
            assert ends("CE")[1] == pytest.approx(P["C"], rel=1e-9)
            assert ends("EF")[1] == pytest.approx(P["E"], rel=1e-9)
        else:  # E on the semi-shock AC line, C where EC reaches the surface
            pc = float(f.phi_crit)
            assert P["E"][1] == pytest.approx(pa - SR * float(f.dF(pc)) * P["E"][0], rel=1e-9)
            assert ends("EC")[1] == pytest.approx(P["E"], rel=1e-9)
            assert ends("EC")[0] == pytest.approx(P["C"], rel=1e-9)
        if math.isfinite(P["F"][0]):
            # F on the φ = 1 characteristic tangent at D (§6.2)
            slope = -SR * float(f.dF(1.0))
            assert P["F"][1] == pytest.approx(P["D"][1] + slope * (P["F"][0] - P["D"][0]))
    else:
        assert ends("BF")[1] == pytest.approx(P["F"], rel=1e-9)
        assert ends("CF")[0] == pytest.approx(P["F"], rel=1e-9)
        assert ends("CF")[1] == pytest.approx(P["C"], rel=1e-9)


def test_characteristics_are_drawn_with_constant_phi():
    sol = graded(0.5, SR, gamma=0.9)
    chars = sol.characteristics(12)
    assert len(chars) > 20
    for c in chars:
        assert c.kind == "characteristic"
        ph = sol.phi(c.xi[1:-1], c.psi[1:-1])
        if ph.size:
            assert np.ptp(ph) < 1e-5


# ---------------------------------------------------------------------------------------
# (e) properties over the whole (γ, ψ_A) square, boundaries included
# ---------------------------------------------------------------------------------------

unit = st.one_of(st.sampled_from([0.0, 0.5, 1.0]), st.floats(0.0, 1.0))


@settings(max_examples=40, deadline=None)
@given(g=unit, pa=unit, frac=st.floats(0.05, 1.0))
@example(g=0.5, pa=0.5, frac=0.5)
@example(g=1.0, pa=0.0, frac=0.5)
@example(g=1.0, pa=1.0, frac=0.5)
@example(g=0.0, pa=0.0, frac=0.5)
@example(g=0.9, pa=float(transition_curve([0.9])[0]), frac=0.7)
@example(g=1.0, pa=1e-12, frac=0.5)  # used to hang in the EC shock integration
@example(g=0.999999999, pa=1e-12, frac=0.5)
@example(g=0.99, pa=1e-12, frac=0.5)
@example(g=1.0, pa=0.96875, frac=1.0)  # EF stopped one sample short of the domain end
def test_property_square(g, pa, frac):
    # every example has bounded work by construction: fan_shock raises after
    # graded_fan._MAX_RHS right-hand-side evaluations instead of running on
    sol = graded(pa, SR, gamma=g)
    assert sol.structure in STRUCTURES
    for k in ("xi_B", "xi_C", "xi_F", "phi_F"):
        v = sol.values[k]
        assert v is None or (v >= 0 and (math.isfinite(v) or (k in ("xi_F", "xi_C") and g == 1.0)))
    x = frac * sol.domain[1]
    xi = np.full(257, x)
    psi = np.linspace(0.0, 1.0, 257)
    raw = sol.phi_fn(xi, psi)
    assert np.all(np.isfinite(raw)) and raw.min() >= 0.0 and raw.max() <= 1.0
    assert mass(sol, x) == pytest.approx(1 - pa, abs=1e-8)
    assert json_ready(sol.to_dict())


def json_ready(d) -> bool:
    import json

    from segcore.solution import jsonable

    json.dumps(jsonable(d), allow_nan=False)
    return True


def test_degenerate_inflows_are_uniform_with_limit_values():
    for g in (0.0, 0.5, 0.9, 1.0):
        s1 = graded(1.0, SR, gamma=g)
        assert np.all(s1.phi([0.5, 2.0], [0.2, 0.9]) == 0.0)
        s0 = graded(0.0, SR, gamma=g)
        assert np.all(s0.phi([0.5, 2.0], [0.2, 0.9]) == 1.0)
        # ξ_F is continuous at the ends: compare with ψ_A = 1e-7 and 1 − 1e-7
        assert s1.values["xi_F"] == pytest.approx(
            graded(1 - 1e-9, SR, gamma=g).values["xi_F"], rel=1e-3
        )
        if g < 1:
            assert s0.values["xi_F"] == pytest.approx(
                graded(1e-9, SR, gamma=g).values["xi_F"], rel=1e-3
            )
    assert isinstance(CubicFlux(0.5).convex, bool)


@pytest.mark.parametrize("g,pa", [(1.0, 0.05), (0.9, 0.03)])
def test_fv_confirms_C_when_DE_meets_AC(g, pa):
    # small ψ_A: DE reaches the semi-shock AC before C, so the first large particle reaches
    # the surface later than (6.13) says; the FV top cell agrees with the constructed C
    sol = graded(pa, 1.0, gamma=g)
    assert sol.params["variant"] == "DE meets AC"
    assert sol.values["xi_C"] > 1.15 * sol.values["xi_C_formula"]
    n = 1600
    phi = cell_averages(lambda p: np.where(p >= pa, 1.0, 0.0), n)
    x, dx, xc = 0.0, sol.values["xi_C"] / 400, None
    while x < 2 * sol.values["xi_C"]:
        phi, _ = march_xi_first_order(sol.flux, 1.0, phi, dx)
        x += dx
        if phi[-1] < 0.5:
            xc = x
            break
    assert xc == pytest.approx(sol.values["xi_C"], rel=0.015)


@pytest.mark.parametrize("g", [0.99, 0.999999, 0.999999999, 1.0])
def test_tiny_psiA_near_gamma_one_is_fast_and_tends_to_the_uniform_limit(g):
    """ψ_A → 0 with F′(1) → 0: ξ_F → 1/(−S_r F′(1)) = 1/(S_r A (1 − γ)) (the ψ_A = 0 limit,
    ∞ at γ = 1); ξ_C increases monotonically towards it; 0 ≤ φ ≤ 1."""
    A = CubicFlux(g).A
    limit = 1.0 / (SR * A * (1.0 - g)) if g < 1 else math.inf
    seq = [graded(pa, SR, gamma=g) for pa in (1e-8, 1e-10, 1e-12)]
    for sol in seq:
        raw = sol.phi_fn(np.full(65, 1.0), np.linspace(0, 1, 65))
        assert raw.min() >= 0.0 and raw.max() <= 1.0
    xf = seq[-1].values["xi_F"]
    if g < 1:
        # F′(1) = A(γ − 1) is formed from O(1) terms: relative rounding ~1e-16/(1 − γ)
        assert xf == pytest.approx(limit, rel=1e-9 + 1e-15 / (1.0 - g))
    else:
        assert xf is None or xf == math.inf
    xc = [s.values["xi_C"] for s in seq]
    xc = [math.inf if v is None else v for v in xc]
    assert xc[0] <= xc[1] <= xc[2] <= limit * (1 + 1e-12)
    if g == 0.99:  # away from the cap, the gap to the limit shrinks with ψ_A
        assert limit - xc[2] < limit - xc[1] < limit - xc[0]


def test_fan_shock_work_is_bounded():
    """The evaluation budget turns a stalled integration into an error, not a hang."""
    import segcore.inflow.graded_fan as gf

    sol = graded(1e-3, SR, gamma=1.0)
    fan = sol.geometry.fan if hasattr(sol, "geometry") else None
    if fan is None:
        from segcore.inflow.graded_fan import NonCentredFan

        fan = NonCentredFan(CubicFlux(1.0), 1e-3, SR, 0.5)
    old = gf._MAX_RHS
    try:
        gf._MAX_RHS = 10
        with pytest.raises(RuntimeError, match="right-hand-side evaluations"):
            fan_shock(fan, 1.0, 0.5, float(fan.xi_DE(np.array(0.5))), 1e-12, psi_stop=1.0)
    finally:
        gf._MAX_RHS = old


@pytest.mark.parametrize("pa", [1e-8, 1e-12])
def test_tiny_psiA_quartic_gamma_one_is_finite(pa):
    """F′(1) = 0 for the quartic at γ = 1 too: the EC shock's slope is unbounded at p → 1;
    the solution must still be built, with 0 ≤ φ ≤ 1 and ξ_F = ∞ (the ψ_A = 0 limit)."""
    f = QuarticFlux(1.0)
    assert float(f.dF(1.0)) == pytest.approx(0.0, abs=1e-14)
    sol = graded(pa, SR, flux=f)
    raw = sol.phi_fn(np.full(129, 1.0), np.linspace(0, 1, 129))
    assert np.all(np.isfinite(raw)) and raw.min() >= 0.0 and raw.max() <= 1.0
    assert sol.values["xi_F"] in (None, math.inf)


@pytest.mark.parametrize(
    "flux,pa",
    [
        (CubicFlux(0.35), 0.5),
        (CubicFlux(0.65), 0.5),
        (CubicFlux(0.9), 0.5),
        (CubicFlux(0.9), 0.03),
        (QuarticFlux(0.7), 0.4),
    ],
)
def test_raster_equals_pointwise_evaluation(flux, pa):
    """The separable raster path equals φ evaluated one column and one point at a time."""
    sol = graded(pa, SR, flux=flux)
    prof = BagnoldProfile()
    x, z, ph = sol.raster(400, 200, prof)
    psi = prof.psi(z)
    cols = np.column_stack([sol.phi(np.full_like(psi, xv), psi) for xv in x])
    assert np.max(np.abs(ph - cols)) <= 1e-13
    rng = np.random.default_rng(7)
    xr = rng.uniform(0.0, sol.domain[1], 300)
    pr = rng.uniform(0.0, 1.0, 300)
    single = np.array(
        [float(sol.phi(np.array([a]), np.array([b]))[0]) for a, b in zip(xr, pr, strict=True)]
    )
    assert np.max(np.abs(sol.phi(xr, pr) - single)) <= 1e-13
    # fan values satisfy their characteristic relations: F′(φ) = (ψ_A − ψ)/(S_r ξ) (6.2) in
    # the centred fan, the tangent line (6.19) through (ξ, ψ) in the non-centred one
    geo = sol.geometry
    X, P = np.broadcast_arrays(x[None, :], psi[:, None])
    inner = (ph > 1e-9) & (ph < 1.0 - 1e-9) & (X > 0)
    slope = (pa - P[inner]) / (SR * X[inner])
    cen = np.abs(flux.dF(ph[inner]) - slope) <= 1e-10
    assert cen.any()
    if geo.fan is not None:
        pn, xn, psn = ph[inner][~cen], X[inner][~cen], P[inner][~cen]
        assert pn.size > 0
        # s from p by bracketing (3.6) independently of the fan's own inverse
        s = np.array(
            [
                optimize.brentq(
                    lambda t, q=q: float(geo.fan.p(np.array([t]))[0]) - q,
                    geo.fan.s_D,
                    geo.s_cfan_split,
                    xtol=1e-15,
                )
                for q in pn[:: max(1, pn.size // 200)]
            ]
        )
        sub = slice(None, None, max(1, pn.size // 200))
        res = geo.fan.line_psi(s, xn[sub]) - psn[sub]
        assert np.max(np.abs(res)) <= 1e-9
