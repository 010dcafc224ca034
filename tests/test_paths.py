"""Particle paths and recirculation times (part 4 §3).

The closed-form/implicit paths of :mod:`segcore.waves.paths` are checked against an
independent integration of the particle ODE (3.3) through the evaluated field
(:mod:`segcore.waves.paths_ode`), against the species-flux invariant (a particle leaves at the
same ψ it entered with: the large/small flux between its path and the wave boundary is
conserved), the paper's critical height Z*_A = 0.1042 (§3.3, fig. 16) and the classification of
figs 14–15.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segcore.flux import CustomFlux
from segcore.waves.breaking import breaking_wave
from segcore.waves.paths import (
    critical_heights,
    entry_range,
    particle_path,
    recirculation_times,
)
from segcore.waves.paths_ode import integrate_path

FIG12 = dict(alpha=0.5, Hup=0.9, Hdown=0.1, Sr=1.0)
XS_SMALL, XS_LARGE = -0.44, 0.1888  # the start lines of fig. 16


@pytest.fixture(scope="module")
def waves():
    return {g: breaking_wave(g, **FIG12) for g in (0.35, 0.65, 0.9)}


ODE_CASES = [
    (0.35, "small", 0.7),
    (0.35, "large", 0.3),
    (0.65, "small", 0.8),
    (0.65, "large", 0.2),
    (0.9, "small", 0.6),  # tail, lens, tail (Ψ*_A < ψ < ψ_G)
    (0.9, "small", 0.55),  # tail only (ψ < Ψ*_A)
    (0.9, "small", 0.85),  # lens then the lower tail (ψ_G < ψ < Ψ*_E)
    (0.9, "small", 0.895),  # lens only (ψ > Ψ*_E)
    (0.9, "large", 0.102),  # lens, tail, lens (ψ > Ψ*_A)
    (0.9, "large", 0.3),  # lens only
]


@pytest.mark.parametrize("g,species,z", ODE_CASES)
def test_paths_agree_with_ode_integration(waves, g, species, z):
    sol = waves[g]
    xs = XS_SMALL if species == "small" else XS_LARGE
    p = particle_path(sol, species, z, xs)
    o = integrate_path(sol, species, z, xs)
    assert p.z_exit == pytest.approx(o["z_exit"], abs=2e-5)
    assert p.recirculation_time == pytest.approx(o["t"], rel=2e-4)
    # the ODE trajectory stays on the implicit curve: distance from each ODE point to the path
    # (in units of the wave size) is small
    scale = np.ptp(p.x)
    # distance from each ODE point to the path polyline (x scaled by the wave size)
    ax, az = p.x[:-1] / scale, p.z[:-1]
    bx, bz = p.x[1:] / scale, p.z[1:]
    qx, qz = o["x"][:, None] / scale, o["z"][:, None]
    L2 = np.maximum((bx - ax) ** 2 + (bz - az) ** 2, 1e-300)
    t = np.clip(((qx - ax) * (bx - ax) + (qz - az) * (bz - az)) / L2, 0.0, 1.0)
    d = np.min(np.hypot(qx - (ax + t * (bx - ax)), qz - (az + t * (bz - az))), axis=1)
    assert np.max(d) < 5e-3


def psi_mirror_exit(sol, species, z):
    fr = sol.frame
    return float(fr.z_of_psi(fr.psi_of_z(z), species == "large"))


@settings(max_examples=25, deadline=None)
@given(
    g=st.sampled_from([0.2, 0.6, 0.8, 0.95]),
    u=st.floats(0.02, 0.98),
    species=st.sampled_from(["large", "small"]),
)
def test_species_flux_conserved_exit_at_same_psi(g, u, species):
    sol = breaking_wave(g, **FIG12)
    lo, hi = entry_range(sol, species)
    z = lo + u * (hi - lo)
    p = particle_path(sol, species, z)
    assert p.psi_exit == pytest.approx(p.psi_enter, abs=1e-9)
    assert p.z_exit == pytest.approx(psi_mirror_exit(sol, species, z), abs=1e-6)


@pytest.mark.parametrize("profile", ["bagnold", "exponential:3.3", "linear:0.1"])
def test_flux_invariant_other_profiles(profile):
    sol = breaking_wave(0.9, profile=profile, Hup=0.85, Hdown=0.05, Sr=0.7)
    for species in ("large", "small"):
        lo, hi = entry_range(sol, species)
        for z in np.linspace(lo, hi, 7)[1:-1]:
            p = particle_path(sol, species, z)
            assert p.psi_exit == pytest.approx(p.psi_enter, abs=1e-9)
    o = integrate_path(sol, "large", 0.3, particle_path(sol, "large", 0.3).x_start)
    assert o["z_exit"] == pytest.approx(particle_path(sol, "large", 0.3).z_exit, abs=2e-5)


def test_critical_height_large_matches_paper(waves):
    sol = waves[0.9]
    c = critical_heights(sol)
    assert c["Z_A_large"] == pytest.approx(0.1042, abs=5e-5)  # §3.3: "at z = 0.1042"
    below = particle_path(sol, "large", c["Z_A_large"] - 2e-4)
    above = particle_path(sol, "large", c["Z_A_large"] + 2e-4)
    assert below.regions == ["lens", "tail", "lens"]
    assert above.regions == ["lens"]
    # lens structures: every large particle crosses AC (Ψ*_A = 0)
    for g in (0.35, 0.65):
        assert critical_heights(waves[g])["Psi_A_large"] == pytest.approx(0.0, abs=1e-15)


def test_critical_heights_small_classify_paths(waves):
    sol = waves[0.9]
    c = critical_heights(sol)
    zG = sol.to_physical().points["G"][1]
    zA, zE = c["Z_A_small"], c["Z_E_small"]
    assert sol.frame.z_R < zA < zG < zE < sol.frame.Hup  # fig. 14
    eps = 1e-4
    assert particle_path(sol, "small", zA - eps).regions == ["tail"]
    assert particle_path(sol, "small", zA + eps).regions == ["tail", "lens", "tail"]
    assert particle_path(sol, "small", zG - eps).regions == ["tail", "lens", "tail"]
    assert particle_path(sol, "small", zG + eps).regions == ["lens", "tail"]
    assert particle_path(sol, "small", zE - eps).regions == ["lens", "tail"]
    assert particle_path(sol, "small", zE + eps).regions == ["lens"]
    # the path through E passes (numerically) through E
    pE = particle_path(sol, "small", zE, n=400)
    E = sol.to_physical().points["E"]
    assert np.min(np.hypot(pE.x - E[0], pE.z - E[1])) < 2e-4


def test_recirculation_time_curves_fig16(waves):
    z = np.linspace(0.1005, 0.499, 60)
    t_tail, _ = recirculation_times(waves[0.9], "large", z, XS_LARGE)
    t_lens, _ = recirculation_times(waves[0.35], "large", z, XS_LARGE)
    # t → ∞ as z → z_R = 0.5 for every structure (û → 0)
    assert t_tail[-1] > 5 * t_tail[30] and t_lens[-1] > 5 * t_lens[30]
    # near H_down only the lens-tail recirculates slowly (through the tail, below Z*_A):
    # elsewhere the two structures give similar times
    assert t_tail[0] > 1.5 * t_lens[0]
    far = z > 0.11
    assert np.all(np.abs(t_tail[far] / t_lens[far] - 1) < 0.1)
    # small particles: no qualitative difference between structures
    zs = np.linspace(0.52, 0.89, 20)
    ts = [recirculation_times(waves[g], "small", zs, XS_SMALL)[0] for g in (0.35, 0.9)]
    assert np.all(np.diff(ts[0][:10]) < 0) and np.all(np.diff(ts[1][:10]) < 0)


def test_outside_segments_are_horizontal_and_close_the_loop(waves):
    for g, sp, z in [(0.35, "large", 0.25), (0.9, "small", 0.6), (0.9, "large", 0.101)]:
        xs = XS_SMALL if sp == "small" else XS_LARGE
        p = particle_path(waves[g], sp, z, xs)
        assert p.x[0] == pytest.approx(xs) and p.x[-1] == pytest.approx(xs)
        assert p.z[0] == pytest.approx(z, abs=1e-12)
        assert p.z[-1] == pytest.approx(p.z_exit, abs=1e-12)
        lo, hi = waves[g].frame.Hdown, waves[g].frame.Hup
        assert np.all((p.z >= lo - 1e-12) & (p.z <= hi + 1e-12))


def test_general_flux_tail_paths_match_cubic_closed_forms():
    """g₁…g₄ (3.20), (3.28) of the cubic against the quadrature of H for the same flux."""
    g = 0.9
    custom = CustomFlux(
        lambda p: p * (1 - p) * (1 - g * p),
        lambda p: 3 * g * p * p - 2 * (1 + g) * p + 1,
        lambda p: 6 * g * p - 2 * (1 + g),
    )
    a = breaking_wave(flux=custom, alpha=0.5)
    b = breaking_wave(g, 0.5)
    for sp, z in [("small", 0.55), ("small", 0.6), ("small", 0.85), ("large", 0.101)]:
        pa = particle_path(a, sp, z, XS_SMALL if sp == "small" else XS_LARGE)
        pb = particle_path(b, sp, z, XS_SMALL if sp == "small" else XS_LARGE)
        assert pa.regions == pb.regions
        assert pa.recirculation_time == pytest.approx(pb.recirculation_time, rel=1e-5)
        assert pa.z_exit == pytest.approx(pb.z_exit, abs=1e-7)


def test_time_converges_with_samples(waves):
    t = [
        particle_path(waves[0.9], "large", 0.102, XS_LARGE, n=n).recirculation_time
        for n in (100, 200, 400)
    ]
    assert abs(t[2] - t[1]) < 0.5 * abs(t[1] - t[0]) + 1e-9


@pytest.mark.parametrize(
    "species,z,xs,match",
    [
        ("small", 0.4, None, "z_enter"),
        ("small", 0.95, None, "z_enter"),
        ("large", 0.6, None, "z_enter"),
        ("large", 0.05, None, "z_enter"),
        ("large", 0.5, None, "z_enter"),
        ("small", 0.7, 0.0, "x_start"),
        ("large", 0.3, 0.0, "x_start"),
        ("medium", 0.3, None, "species"),
    ],
)
def test_validation(waves, species, z, xs, match):
    with pytest.raises(ValueError, match=match):
        particle_path(waves[0.9], species, z, xs)


# -------------------------------------------------------------------------------------
# γ = 1: F′(1) = 0, ξ_F = −∞, the tail is unbounded and every finite x < x_A lies in it
# -------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def near_one():
    return {g: breaking_wave(g, **FIG12) for g in (0.999, 0.9999, 1.0)}


@pytest.mark.parametrize(
    "g,xs,z",
    [
        (1.0, XS_SMALL, 0.55),  # tail only
        (1.0, XS_SMALL, 0.7),  # tail, lens, tail
        (1.0, XS_SMALL, 0.895),
        (1.0, -0.3, 0.6),
        (0.9, -0.3, 0.7),  # γ < 1, start line inside the tail (x_F < −0.3 < x_A)
    ],
)
def test_small_paths_starting_inside_the_tail_agree_with_ode(near_one, waves, g, xs, z):
    sol = near_one[g] if g == 1.0 else waves[g]
    p = particle_path(sol, "small", z, xs)
    o = integrate_path(sol, "small", z, xs)
    assert p.regions[0] == "tail"
    assert np.isfinite(p.recirculation_time)
    assert p.z_exit == pytest.approx(o["z_exit"], abs=2e-5)
    assert p.recirculation_time == pytest.approx(o["t"], rel=2e-4)
    assert p.psi_exit == pytest.approx(p.psi_enter, abs=1e-9)  # species-flux invariant


@pytest.mark.parametrize("z", [0.55, 0.6, 0.7, 0.85, 0.895])
def test_gamma_one_paths_are_the_limit_of_gamma_below_one(near_one, z):
    """Same start line x = −0.44 (inside the tail for γ ≥ 0.999): T(γ) → T(1) linearly."""
    t = {g: particle_path(near_one[g], "small", z, XS_SMALL).recirculation_time for g in near_one}
    zx = {g: particle_path(near_one[g], "small", z, XS_SMALL).z_exit for g in near_one}
    d1, d2 = abs(t[1.0] - t[0.999]), abs(t[1.0] - t[0.9999])
    assert d2 < 0.2 * d1 + 1e-9  # first order in 1 − γ (ratio 0.1)
    assert d1 < 2e-3 * t[1.0]
    assert zx[1.0] == pytest.approx(zx[0.9999], abs=1e-8)


def test_gamma_one_critical_heights_are_the_limits(near_one):
    c = {g: critical_heights(near_one[g]) for g in near_one}
    c5 = critical_heights(breaking_wave(1 - 1e-5, **FIG12))
    for k in ("Psi_A_small", "Z_A_small", "Psi_E_small", "Z_E_small", "Z_A_large"):
        assert c[1.0][k] is not None and np.isfinite(c[1.0][k])
        d4, d5 = abs(c[1.0][k] - c[0.9999][k]), abs(c[1.0][k] - c5[k])
        assert d5 <= 0.2 * d4 + 1e-12, k  # converging to the γ = 1 value
    assert c[1.0]["Z_E_small"] == pytest.approx(FIG12["Hup"])  # G → B: Ψ*_E^s → 0
    assert c[1.0]["Psi_E_small"] == pytest.approx(c5["Psi_E_small"], abs=1e-10)


def test_gamma_one_far_upstream_classification_and_divergent_time(near_one):
    """Start lines far upstream: Z*_A^s separates tail-only from lens paths, and the time
    from x_s grows like |x_s| (a particle from x = −∞ never arrives)."""
    sol = near_one[1.0]
    zA = critical_heights(sol)["Z_A_small"]
    t = []
    for xs in (-1e3, -1e4):
        below = particle_path(sol, "small", zA - 1e-3, xs)
        above = particle_path(sol, "small", zA + 1e-3, xs)
        assert below.regions == ["tail"] and above.regions == ["tail", "lens", "tail"]
        t.append(below.recirculation_time)
    assert t[1] / t[0] == pytest.approx(10.0, rel=2e-3)


def test_gamma_one_default_start_is_finite_and_infinite_start_rejected(near_one):
    sol = near_one[1.0]
    p = particle_path(sol, "small", 0.7)
    x_A = sol.to_physical().points["A"][0]
    assert np.isfinite(p.x_start) and p.x_start < x_A
    assert p.z_exit == pytest.approx(psi_mirror_exit(sol, "small", 0.7), abs=1e-6)
    with pytest.raises(ValueError, match="x_start"):
        particle_path(sol, "small", 0.7, -np.inf)


@pytest.mark.parametrize("g", [0.9, 0.999, 1.0])
def test_large_paths_beside_z_R_and_H_down(near_one, waves, g):
    """Regression: a large path within 1e-4 of z_R meets the shock within ~1e-9 of the fan's
    first ray (it used to be skipped, sending the path to ξ ~ 1e15); near H_down at γ → 1 the
    path runs far into the tail and must still close."""
    sol = near_one[g] if g in near_one else waves[g]
    t = [particle_path(sol, "large", z, XS_LARGE).recirculation_time for z in (0.499, 0.4999)]
    # û ∝ z − z_R beside z_R (linear profile): the time of the horizontal legs ∝ 1/(z_R − z)
    assert t[1] / t[0] == pytest.approx(10.0, rel=2e-3)
    for z in (0.4999, 0.1 + 1e-5):
        p = particle_path(sol, "large", z, XS_LARGE)
        assert p.psi_exit == pytest.approx(p.psi_enter, abs=1e-9)
        assert p.z_exit == pytest.approx(psi_mirror_exit(sol, "large", z), abs=1e-6)
        assert np.isfinite(p.recirculation_time)
