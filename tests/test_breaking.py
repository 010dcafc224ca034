"""Breaking size-segregation waves (part 4 §2): structures, closed forms, invariants.

Reference values are the closed forms of Gajjar et al. (2016) re-derived here from A_γ found
by direct maximisation of φ(1−φ)(1−γφ) (not the package's A_γ), and invariants: the jump
condition (2.7) on every shock measured from the evaluated field, semi-shock tangency (1.8),
mass conservation of the steady wave, and the closure of GB and BC at B.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import optimize

from segcore.flux import CubicFlux, CustomFlux, QuarticFlux, TunuguntlaFlux
from segcore.profiles import PROFILES, make_profile
from segcore.waves.breaking import GAMMA_TAIL, breaking_wave

GAMMA = (5 + math.sqrt(5)) / 10  # (2.39)


def A_gamma(g: float) -> float:
    """A_γ with max F = 1/4 (2.8), by bounded maximisation."""
    r = optimize.minimize_scalar(
        lambda p: -p * (1 - p) * (1 - g * p),
        bounds=(0, 1),
        method="bounded",
        options={"xatol": 1e-14},
    )
    return 0.25 / (-r.fun)


def Fc(g, p):
    return A_gamma(g) * p * (1 - p) * (1 - g * p)


def dFc(g, p):
    return A_gamma(g) * (3 * g * p * p - 2 * (1 + g) * p + 1)


def phi_R(g):
    if g == 0:
        return 0.5
    return (1 + g - math.sqrt(g * g - g + 1)) / (3 * g)  # (2.37), lower root


FIG12 = dict(alpha=0.5, Hup=0.9, Hdown=0.1, Sr=1.0)


# -- structures ------------------------------------------------------------------------


@pytest.mark.parametrize("g", [0.0, 0.2, 0.5, 0.5 + 1e-9, 0.65, GAMMA, GAMMA + 1e-6, 0.9, 1.0])
def test_structure_switches_at_half_and_Gamma(g):
    sol = breaking_wave(g, **FIG12)
    if g <= 0.5:
        expect = "convex-lens"
    else:
        # lens-tail exactly when φ_E (1.10b) lies below φ_R (2.37)
        expect = "lens-tail" if (1 - g) / g < phi_R(g) - 1e-15 else "nonconvex-lens"
    assert sol.structure == expect
    assert sol.problem == "breaking-wave"


def test_Gamma_is_the_root_of_2_38():
    assert GAMMA_TAIL == pytest.approx(GAMMA, abs=1e-15)
    assert 5 * GAMMA**2 - 5 * GAMMA + 1 == pytest.approx(0.0, abs=1e-14)
    # at Γ, φ_E = φ_R
    assert (1 - GAMMA) / GAMMA == pytest.approx(phi_R(GAMMA), abs=1e-12)


# -- lens length -----------------------------------------------------------------------


@pytest.mark.parametrize("g", [0.0, 0.1, 0.35, 0.5, 0.6, 0.65, 0.7, GAMMA])
@pytest.mark.parametrize(
    "alpha,Hup,Hdown,Sr", [(0.5, 0.9, 0.1, 1.0), (0.0, 1.0, 0.0, 2.5), (0.8, 0.7, 0.4, 0.3)]
)
def test_lens_length_independent_of_gamma(g, alpha, Hup, Hdown, Sr):
    sol = breaking_wave(g, alpha, Hup, Hdown, Sr)
    assert sol.values["lens_length"] == pytest.approx(
        (1 - alpha) * (Hup - Hdown) ** 2 / Sr, rel=1e-12
    )
    x = {k: v[0] for k, v in sol.to_physical().points.items()}
    assert x["C"] - x["A"] == pytest.approx((1 - alpha) * (Hup - Hdown) ** 2 / Sr, rel=1e-12)
    # and equals −4ψ_R in ξ (2.16)/(2.21)
    assert sol.points["C"][0] - sol.points["A"][0] == pytest.approx(
        -4 * sol.values["psi_R"], rel=1e-12
    )


def lens_tail_lens(g, psi_R):
    """ξ_C − ξ_A from (2.26)."""
    return -psi_R * g * g / A_gamma(g) * (256 / ((2 * g - 1) * (g * g - g + 1) ** 4)) ** (1 / 3)


@pytest.mark.parametrize("g", [GAMMA + 1e-3, 0.8, 0.9, 0.99, 1.0])
def test_lens_tail_lens_length_2_26(g):
    sol = breaking_wave(g, **FIG12)
    pR = -(1 - 0.5) * 0.8 / 4
    assert sol.points["C"][0] - sol.points["A"][0] == pytest.approx(
        lens_tail_lens(g, pR), rel=1e-10
    )


def test_lens_length_continuous_across_Gamma():
    below = breaking_wave(GAMMA, **FIG12).values["lens_length"]
    for eps in (1e-3, 1e-5, 1e-7):
        above = breaking_wave(GAMMA + eps, **FIG12).values["lens_length"]
        assert abs(above - below) < 50 * eps * below


def test_erratum_8_lens_in_tail_at_most_six_percent_shorter():
    gs = np.linspace(GAMMA + 1e-6, 1.0, 60)
    ratios = [breaking_wave(g, **FIG12).values["lens_length"] / 0.32 for g in gs]
    assert min(ratios) == pytest.approx(ratios[-1])  # shortest at γ = 1
    assert 0.94 < min(ratios) < 0.95  # "at most 6 %", not 9 %


# -- fig. 12 points ----------------------------------------------------------------------


def z_phys(psi, upper, alpha=0.5, Hup=0.9, Hdown=0.1):
    """Invert (2.43) on either branch."""
    k = (1 - alpha) * (Hup - Hdown)
    root = math.sqrt(max(1 + 4 * psi / k, 0.0))
    zh = 0.5 * (1 + root) if upper else 0.5 * (1 - root)
    return Hdown + zh * (Hup - Hdown)


@pytest.mark.parametrize("g", [0.35, 0.65, 0.9])
def test_fig12_points_closed_forms(g):
    sol = breaking_wave(g, **FIG12)
    pR = -0.1  # (2.43): −(1−α)(H_up − H_down)/4
    xC = -2 * pR  # the lens centred on x = 0
    A = A_gamma(g)
    pts = sol.points
    assert sol.values["psi_R"] == pytest.approx(pR, abs=1e-15)
    assert sol.values["u_wave"] == pytest.approx(0.5 + 0.5 * (0.9 + 0.1), abs=1e-14)  # (2.41)
    assert sol.values["z_R"] == pytest.approx(0.5, abs=1e-15)
    assert pts["C"] == pytest.approx((xC, pR), abs=1e-14)
    assert pts["D"] == pytest.approx((xC + pR / dFc(g, 0.0), 0.0), abs=1e-13)  # (2.10)
    if g < GAMMA:
        xA = xC + pR / Fc(g, phi_R(g))  # (2.16)
        top = 1.0 if g <= 0.5 else 1 / (2 * g)  # (2.18) / (2.22), φ_M (1.10a)
        assert pts["A"] == pytest.approx((xA, pR), abs=1e-12)
        assert pts["B"] == pytest.approx((xA + pR / dFc(g, top), 0.0), abs=1e-12)
        assert set(pts) == set("ABCD")
    else:
        xE = xC + pR * g * g / (A * (2 * g - 1) ** 3)  # (2.23a)
        psiE = pR * (1 - g) ** 2 * (3 * g - 1) / (2 * g - 1) ** 3  # (2.23b)
        xA = xC - lens_tail_lens(g, pR)  # (2.26)
        xF = xC + pR * g / (A * (2 * g - 1) * (1 - g))  # (2.29)
        assert pts["E"] == pytest.approx((xE, psiE), abs=1e-12)
        assert pts["A"] == pytest.approx((xA, pR), abs=1e-12)
        assert pts["F"] == pytest.approx((xF, pR), abs=1e-11)
        # B from (2.35)–(2.36): ψ = 0 on BC, with 𝒢 = (ξ_A − ξ_C)/4 (its closed form)
        G = pR * g * g / A * (4 / ((2 * g - 1) * (g * g - g + 1) ** 4)) ** (1 / 3)
        assert G == pytest.approx((xA - xC) / 4, rel=1e-12)

        def psi_bc(p):
            xi = xA - G / (A * p * p * (1 + g - 2 * g * p))  # (2.35a)
            return pR - dFc(g, p) * (xi - xA)  # (2.17)

        pB = optimize.brentq(psi_bc, phi_R(g) + 1e-9, 0.7, xtol=1e-15)  # first root
        xB = xA - G / (A * pB * pB * (1 + g - 2 * g * pB))
        assert pts["B"] == pytest.approx((xB, 0.0), abs=1e-11)
        assert sol.values["phi_B"] == pytest.approx(pB, abs=1e-10)
    # physical coordinates
    phys = sol.to_physical().points
    upper = {"B", "G"}
    for k, (xi, psi) in pts.items():
        assert phys[k][0] == pytest.approx(xi * 0.8, abs=1e-13)
        assert phys[k][1] == pytest.approx(z_phys(psi, k in upper), abs=1e-7)


# -- invariants ------------------------------------------------------------------------

CASES = [
    ("cubic0.35", lambda: CubicFlux(0.35), "linear:0.5"),
    ("cubic0.65", lambda: CubicFlux(0.65), "linear:0.5"),
    ("cubic0.9", lambda: CubicFlux(0.9), "linear:0.5"),
    ("cubic0.8-bagnold", lambda: CubicFlux(0.8), "bagnold"),
    ("quartic0.9", lambda: QuarticFlux(0.9), "exponential:2"),
    ("tunuguntla", lambda: TunuguntlaFlux(3.0), "linear:0.2"),
]


@pytest.fixture(scope="module", params=CASES, ids=[c[0] for c in CASES])
def wave(request):
    _, mk, prof = request.param
    return breaking_wave(flux=mk(), profile=prof, Hup=0.85, Hdown=0.15, Sr=1.3)


def side_states(sol, ft, upper, frac=1e-5):
    """φ just either side of a feature curve (offset along the ψ-normal), at interior samples."""
    xi, psi = ft.xi, ft.psi
    if xi.size < 50:  # straight features are stored by their end points
        t = np.linspace(0.0, 1.0, 201)
        xi = np.interp(t, np.linspace(0, 1, xi.size), xi)
        psi = np.interp(t, np.linspace(0, 1, psi.size), psi)
    # interior samples, well away from the ends (normalised arclength in [0.03, 0.97])
    seg = np.hypot(np.diff(xi) / np.ptp(sol.domain[:2]), np.diff(psi) / abs(sol.values["psi_R"]))
    s = np.concatenate([[0.0], np.cumsum(seg)]) / np.sum(seg)
    i = np.searchsorted(s, np.linspace(0.03, 0.97, 25))
    sx = np.gradient(xi)[i]
    sp = np.gradient(psi)[i]
    scale_x = np.ptp(xi) or np.ptp(sol.domain[:2])  # offsets relative to the feature size
    scale_p = np.ptp(psi) or abs(sol.values["psi_R"])
    nx, npsi = -sp / scale_p, sx / scale_x
    nn = np.hypot(nx, npsi)
    nx, npsi = nx / nn * scale_x * frac, npsi / nn * scale_p * frac
    a = sol.phi(xi[i] + nx, psi[i] + npsi, upper)
    b = sol.phi(xi[i] - nx, psi[i] - npsi, upper)
    slope = np.gradient(psi, xi)[i]
    return a, b, slope


def test_jump_conditions_on_every_shock(wave):
    f = wave.flux
    shocks = wave.features_of_kind("shock") + wave.features_of_kind("semi-shock")
    assert shocks
    for ft in shocks:
        up = wave.branch[ft.name]
        a, b, slope = side_states(wave, ft, up)
        jump = np.abs(a - b) > 1e-3
        assert np.all(jump), ft.name
        chord = -(f.F(a) - f.F(b)) / (a - b)  # (2.7)
        assert np.allclose(slope, chord, rtol=2e-3, atol=2e-4), ft.name


def image_point(f, p):
    """φ° of (1.8), F′(φ°)(φ − φ°) = F(φ) − F(φ°), solved on the far branch by brentq."""
    g = lambda s: float(f.dF(s) * (p - s) - (f.F(p) - f.F(s)))  # noqa: E731
    grid = np.linspace(0.0, 1.0, 2001)
    vals = np.array([g(x) for x in grid])
    far = np.abs(grid - p) > 0.02
    idx = [j for j in range(grid.size - 1) if far[j] and far[j + 1] and vals[j] * vals[j + 1] <= 0]
    j = idx[0]
    return optimize.brentq(g, grid[j], grid[j + 1], xtol=1e-14)


def test_semi_shock_tangency(wave):
    f = wave.flux
    sems = wave.features_of_kind("semi-shock")
    for ft in sems:
        up = wave.branch[ft.name]
        a, b, slope = side_states(wave, ft, up, frac=1e-7)
        ta, tb = np.abs(slope + f.dF(a)), np.abs(slope + f.dF(b))
        coll, tang = (a, b) if np.median(tb) < np.median(ta) else (b, a)
        for pc, pt, sl in list(zip(coll, tang, slope, strict=True))[::4]:
            po = image_point(f, pc)
            assert abs(sl + float(f.dF(po))) < 1e-4, ft.name  # tangent to the φ° characteristic
            assert abs(pt - po) < 5e-3, ft.name  # the field beside it is φ°


def test_concentration_bounds_unclipped(wave):
    st, fr = wave.struct, wave.frame
    xi = np.linspace(wave.domain[0] - 0.1, wave.domain[1] + 0.1, 301)[None, :]
    psi = np.linspace(fr.psi_R, 0.0, 151)[:, None]
    X, P = np.broadcast_arrays(xi, psi)
    for fn in (st.phi_lower, st.phi_upper):
        v = fn(X.ravel(), P.ravel())
        assert np.all(np.isfinite(v)) and v.min() >= -1e-12 and v.max() <= 1 + 1e-12


def test_points_lie_on_their_curves(wave):
    pts = wave.points
    ends = {}
    for ft in wave.features:
        ends[ft.name] = ((ft.xi[0], ft.psi[0]), (ft.xi[-1], ft.psi[-1]))
    for name, (p0, p1) in ends.items():
        a, b = name[0], name[1]
        if a in pts and b in pts:
            got = sorted([p0, p1])
            want = sorted([tuple(pts[a]), tuple(pts[b])])
            # exact for closed forms; ~1e-9 where GB/BC close numerically (general flux)
            assert np.allclose(got, want, atol=1e-7, rtol=0), name
    assert pts["B"][1] == 0.0 and pts["D"][1] == 0.0
    for k in ("A", "C") + (("F",) if "F" in pts else ()):
        assert pts[k][1] == wave.values["psi_R"]


def test_gb_and_bc_close_at_B():
    sol = breaking_wave(0.9, **FIG12)
    st = sol.struct
    # GB integrated from G (2.34) reaches ψ = 0 at the φ_B found from BC (2.35)
    xi = st.xi_GB(np.asarray(st.phi_B))
    assert xi == pytest.approx(st.xi_B, abs=1e-10)
    assert st.psi_upper_fan(np.asarray(st.phi_B), xi) == pytest.approx(0.0, abs=1e-10)


@pytest.mark.parametrize("g", [0.0, 0.35, 0.65, 0.8, 0.9])
def test_mass_conservation_fig12(g):
    """∫ φ û dz over [H_down, H_up] is 0 at every section (the steady wave conserves mass)."""
    sol = breaking_wave(g, **FIG12)
    check_mass(sol)


def check_mass(sol, nz=40001):
    fr = sol.frame
    z = np.linspace(fr.Hdown, fr.Hup, nz)
    zm = 0.5 * (z[1:] + z[:-1])
    dz = z[1] - z[0]
    xs = np.linspace(*sol.x_range(0.05), 41)
    phi = sol.phi_xz(xs[:, None], zm[None, :])
    u = fr.uhat(zm)
    M = np.sum(phi * u[None, :], axis=1) * dz
    # the midpoint rule errs by at most |û| dz/2 at each of the (≤ 4) jumps in a section
    bound = 2.0 * np.max(np.abs(u)) * dz
    assert np.max(np.abs(M)) < bound
    # a wrong field (e.g. φ = φ_R between A and C only) would violate it by orders of magnitude
    assert bound < 1e-3 * np.sum(np.abs(u)) * dz


def test_mass_conservation_general(wave):
    check_mass(wave)


def test_pure_phases_outside():
    sol = breaking_wave(0.9, **FIG12)
    x = np.linspace(-1, 1, 11)
    assert np.all(sol.phi_xz(x, np.full_like(x, 0.95)) == 0.0)
    assert np.all(sol.phi_xz(x, np.full_like(x, 0.05)) == 1.0)
    assert np.all(sol.phi_xz(np.full(5, -5.0), np.linspace(0.12, 0.88, 5)) == 1.0)  # upstream
    assert np.all(sol.phi_xz(np.full(5, 5.0), np.linspace(0.12, 0.88, 5)) == 0.0)  # downstream


def test_general_flux_lens_tail_matches_cubic_closed_forms():
    """A cubic given as a CustomFlux goes through the numerical (2.24)/(B 11) route."""
    g = 0.9
    custom = CustomFlux(
        lambda p: p * (1 - p) * (1 - g * p),
        lambda p: 3 * g * p * p - 2 * (1 + g) * p + 1,
        lambda p: 6 * g * p - 2 * (1 + g),
    )
    a = breaking_wave(flux=custom, alpha=0.5)
    b = breaking_wave(g, 0.5)
    assert a.structure == b.structure == "lens-tail"
    for k in "ABCDEFG":
        assert a.points[k] == pytest.approx(b.points[k], abs=2e-8), k
    x = np.linspace(-0.45, 0.2, 61)[None, :]
    z = np.linspace(0.0, 1.0, 41)[:, None]
    d = np.abs(a.phi_xz(x, z) - b.phi_xz(x, z))
    assert np.mean(d) < 1e-4  # differences only in cells cut by a shock


def test_convex_general_flux_is_a_lens_of_length_minus_4_psi_R():
    sol = breaking_wave(flux=TunuguntlaFlux(4.0), profile="bagnold", Hup=0.8, Hdown=0.2, Sr=2)
    assert sol.structure == "convex-lens"
    assert sol.points["C"][0] - sol.points["A"][0] == pytest.approx(
        -4 * sol.values["psi_R"], rel=1e-12
    )


@pytest.mark.parametrize("name", [n for n in PROFILES if n != "plug"])
def test_profiles_wave_frame(name):
    prof = make_profile(name)
    Hup, Hdown = 0.8, 0.15
    sol = breaking_wave(0.9, profile=prof, Hup=Hup, Hdown=Hdown, Sr=1.0)
    from scipy.integrate import quad

    uw = quad(lambda z: float(prof.u(z)), Hdown, Hup, epsabs=1e-14)[0] / (Hup - Hdown)  # (1.13)
    assert sol.values["u_wave"] == pytest.approx(uw, rel=1e-10)
    zR = sol.values["z_R"]
    assert float(prof.u(zR)) == pytest.approx(uw, rel=1e-10)
    # ψ_R = ∫₀^ẑ_R û dẑ (2.4b)
    psiR = quad(lambda z: float(prof.u(z)) - uw, Hdown, zR, epsabs=1e-14)[0] / (Hup - Hdown)
    assert sol.values["psi_R"] == pytest.approx(psiR, rel=1e-9)
    assert sol.values["lens_length_nominal"] == pytest.approx(-4 * psiR * (Hup - Hdown), rel=1e-9)
    check_mass(sol)


@pytest.mark.parametrize("name", [n for n in PROFILES if n != "plug"])
@pytest.mark.parametrize("Hup, Hdown", [(0.9, 0.1), (1.0, 0.0), (0.6, 0.5)])
def test_z_of_psi_inverts_2_4b_on_both_branches(name, Hup, Hdown):
    """z(ψ) (tabulated + Newton for general profiles) against scalar brentq solves of (2.4b)."""
    fr = breaking_wave(0.9, profile=make_profile(name), Hup=Hup, Hdown=Hdown).frame
    d = np.unique(np.concatenate([np.geomspace(1e-16, 1e-3, 40), np.linspace(0.0, 1.0, 301)]))
    psi = fr.psi_R * (1.0 - d)  # clustered at ψ_R, where z(ψ) has its branch point
    for up in (False, True):
        z = fr.z_of_psi(psi, up)
        assert np.all((z >= fr.z_R) if up else (z <= fr.z_R))
        assert np.all(np.diff(z) >= 0) if up else np.all(np.diff(z) <= 0)
        # rounding of (2.4b) itself is ~eps·|∫u dz|/ΔH (ΔH = 0.1 here at worst)
        np.testing.assert_allclose(fr.psi_of_z(z), psi, rtol=0, atol=1e-14)
        lo, hi = (fr.z_R, fr.Hup) if up else (fr.Hdown, fr.z_R)
        for k in range(40, psi.size, 37):  # away from the branch point: well-conditioned
            zb = optimize.brentq(
                lambda t, pk=psi[k]: float(fr.psi_of_z(t)) - pk, lo, hi, xtol=1e-15
            )
            assert z[k] == pytest.approx(zb, abs=1e-11)


def test_gamma_one_has_unbounded_tail():
    sol = breaking_wave(1.0, **FIG12)
    assert sol.structure == "lens-tail"
    assert sol.points["F"][0] == -np.inf
    assert sol.values["wave_length"] == np.inf
    assert sol.to_dict()["wave_length"] is None
    assert np.all(np.isfinite(sol.raster(50, 20, xlim=(-1.0, 0.3))[2]))


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(gamma=0.5, alpha=0.5, Hup=0.3, Hdown=0.3), "Hdown"),
        (dict(gamma=0.5, alpha=0.5, Hup=0.3, Hdown=0.6), "Hdown"),
        (dict(gamma=0.5, alpha=0.5, Hup=1.2, Hdown=0.1), "Hup"),
        (dict(gamma=0.5, alpha=0.5, Hup=0.9, Hdown=-0.1), "Hdown"),
        (dict(gamma=0.5, alpha=1.0), "alpha"),
        (dict(gamma=0.5, alpha=-0.1), "alpha"),
        (dict(gamma=1.5, alpha=0.5), "gamma"),
        (dict(gamma=0.5, alpha=0.5, Sr=0.0), "Sr"),
        (dict(gamma=0.5, profile="plug"), "profile"),
    ],
)
def test_validation(kw, match):
    with pytest.raises(ValueError, match=match):
        breaking_wave(**kw)


def test_characteristics_and_feature_kinds():
    for g, kinds in [
        (0.35, {"shock", "fan-edge"}),
        (0.65, {"shock", "semi-shock", "fan-edge"}),
        (0.9, {"shock", "semi-shock", "fan-edge", "compression-edge"}),
    ]:
        sol = breaking_wave(g, **FIG12)
        got = {f.kind for f in sol.features} - {"boundary"}
        assert got == kinds
        ch = sol.characteristics(24)
        assert ch and all(c.kind == "characteristic" for c in ch)
        # each characteristic carries one concentration: φ is constant along it (2.6)
        for c in ch[:: max(len(ch) // 8, 1)]:
            t = np.linspace(0.1, 0.9, 7)
            xi = c.xi[0] + t * (c.xi[-1] - c.xi[0])
            ps = c.psi[0] + t * (c.psi[-1] - c.psi[0])
            v = sol.phi(xi, ps, sol.branch[c.name])
            assert np.ptp(v) < 1e-7, c.name
        assert sol.characteristics_xz(8)


# -- the time-dependent finite-volume solve ----------------------------------------------


def fv_error(g, n, t=40.0):
    """L1 distance of the belt-frame FV solve of (1.12) at time t to the exact wave."""
    from segcore.numerics.problems import run_problem

    out = run_problem("breaking-wave", n=n, gamma=g, alpha=0.5, Sr=1.0, Hup=0.9, Hdown=0.1, t=t)
    assert out["structure"] == breaking_wave(g, **FIG12).structure
    return out["l1_error"]


@pytest.mark.parametrize("g", [0.35, 0.9])
def test_fv_steady_state_converges_to_exact_wave(g):
    """segcore.numerics.solver2d run to (near) steady state: the error falls with refinement."""
    e1, e2 = fv_error(g, 12), fv_error(g, 24)
    assert e2 < 0.8 * e1
    assert e2 < 0.02


@pytest.mark.slow
@pytest.mark.parametrize("g", [0.35, 0.65, 0.9])
def test_fv_steady_state_converges_to_exact_wave_fine(g):
    # the lenses' transient decays more slowly than the lens-tail's: run to t = 80
    e1, e2 = fv_error(g, 24, t=80.0), fv_error(g, 48, t=80.0)
    assert e2 < 0.8 * e1
    assert e2 < 0.01
