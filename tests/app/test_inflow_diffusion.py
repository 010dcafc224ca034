"""Headless tests of the D_r > 0 overlay of the inflow scenes (part 2 §§5–6 with remixing).

The references are outside the overlay's code: a direct march of segcore's API from the
inflow to the station (``segcore.numerics.march_xi``, not restarted from a kept profile),
the exact D_r = 0 solutions of ``segcore.inflow`` averaged over the cells by a midpoint rule
of this file, mass conservation of the no-flux problem (∫φ dψ = φ₀ or 1 − ψ_A for every ξ),
and the limit D_r → 0.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import pytest

from app.controls import Controls
from app.scenes import inflow_diffusion as idf
from app.scenes.graded import GradedScene
from app.scenes.homogeneous import HomogeneousScene
from segcore.flux import make_flux
from segcore.inflow.graded import graded
from segcore.inflow.homogeneous import homogeneous
from segcore.numerics import inflow_cells, march_xi
from tests.app.fakes import FakeServerDoc, browser_drag, browser_release, run_loop, slider_of

CASES = [
    pytest.param(HomogeneousScene, "homogeneous", "phi0", homogeneous, id="homogeneous"),
    pytest.param(GradedScene, "graded", "psiA", graded, id="graded"),
]


def _scene(cls: type, **controls: Any) -> Any:
    s = cls(Controls())
    s.controls.param.update(gamma=0.9, Sr=0.5, **controls)
    s.activate()
    return s


def _shown_l1(scene: Any) -> tuple[float, int]:
    """The L1 distance and the cell count as the text on the profile plot states them."""
    m = re.search(r"L1 = .* = ([0-9.]+)\s+\(N = (\d+) cells\)", scene.diffusion.label.text)
    assert m, scene.diffusion.label.text
    return float(m.group(1)), int(m.group(2))


def _exact_cell_means(sol: Any, xi: float, n: int, sub: int = 64) -> np.ndarray:
    """Cell averages of the exact D_r = 0 solution at ξ by a ``sub``-point midpoint rule."""
    psi = (np.arange(n * sub) + 0.5) / (n * sub)
    return sol.phi(np.full_like(psi, xi), psi).reshape(n, sub).mean(axis=1)


@pytest.mark.parametrize(("cls", "problem", "name", "exact"), CASES)
def test_no_overlay_and_no_march_at_Dr_zero(cls, problem, name, exact):
    s = _scene(cls)
    misses = idf.cached_march.cache_info().misses
    s.controls.gamma = 0.65  # an ordinary update at D_r = 0
    assert s.controls.Dr == 0.0
    # the station figure stays laid out (empty, with its note): showing or hiding it would
    # lay the page out anew on every step of D_r from 0
    assert s.diffusion.figure.visible and not s.diffusion.span.visible
    assert len(s.diffusion.src_lines.data["xs"]) == 0
    assert len(s.diffusion.src_dr.data["phi"]) == 0 and len(s.diffusion.src_exact.data["phi"]) == 0
    assert s.diffusion.label.text == idf.NO_OVERLAY
    assert idf.cached_march.cache_info().misses == misses  # nothing was marched
    s.controls.Dr = 0.003
    assert s.diffusion.figure.visible and s.diffusion.span.visible
    assert len(s.diffusion.src_lines.data["xs"][0]) > 10  # the dashed contours
    assert s.diffusion.label.text.startswith("x = ")  # the L1 distance replaces the note
    s.controls.Dr = 0.0  # back: exactly the D_r = 0 view again
    assert s.diffusion.figure.visible and not s.diffusion.span.visible
    assert len(s.diffusion.src_lines.data["xs"]) == 0 and len(s.diffusion.src_dr.data["phi"]) == 0
    assert s.diffusion.label.text == idf.NO_OVERLAY


@pytest.mark.parametrize("station", [1.3, 4.0])
@pytest.mark.parametrize(("cls", "problem", "name", "exact"), CASES)
def test_station_profile_and_l1_against_a_direct_march(cls, problem, name, exact, station):
    Dr, value = 0.002, 0.5
    s = _scene(cls, **{name: value})
    s.station = station
    s.controls.Dr = Dr
    assert not s.alert.visible, s.alert.object
    l1_shown, n = _shown_l1(s)
    flux = make_flux("cubic", gamma=0.9)
    direct = march_xi(flux, 0.5, inflow_cells(problem, value, n), station, idf.SCHEME, Dr=Dr)
    ref = _exact_cell_means(exact(value, 0.5, flux=flux), station, n)
    l1 = float(np.mean(np.abs(direct.phi - ref)))
    assert l1 > 5e-3  # remixing visibly departs from the exact D_r = 0 profile
    # the plotted diffusive profile is the direct march up to its step sequence …
    plotted = np.asarray(s.diffusion.src_dr.data["phi"])
    assert plotted.size == n
    dist = float(np.mean(np.abs(plotted - direct.phi)))
    assert dist < 0.05 * l1
    # … so, by the triangle inequality, the stated L1 differs from the independent one by at
    # most that distance, the two quadratures' errors at the exact solution's jumps (≤ 0.35
    # of a Gauss sub-cell, 1/(16 N), each) and the rounding of the text
    assert abs(l1_shown - l1) <= dist + 2 * 0.35 / (16 * n) + 1 / (64 * n) + 5e-5
    # no flux through the walls: the drawn profile keeps the inflow's mass
    mass = value if problem == "homogeneous" else 1.0 - value
    assert plotted.mean() == pytest.approx(mass, abs=1e-10)
    # the exact line is the exact solution at the station
    ex = np.asarray(s.diffusion.src_exact.data["phi"])
    psi = np.linspace(0.0, 1.0, ex.size)
    np.testing.assert_allclose(ex, exact(value, 0.5, flux=flux).phi(station + 0 * psi, psi))
    assert s.diffusion.span.location == station


@pytest.mark.parametrize(("cls", "problem", "name", "exact"), CASES)
def test_small_Dr_recovers_the_exact_profile(cls, problem, name, exact):
    s = _scene(cls)
    s.station = 2.0
    l1 = []
    for Dr in (0.01, 0.002, 1e-5):
        s.controls.Dr = Dr
        l1.append(_shown_l1(s)[0])
    assert l1[0] > l1[1] > l1[2]  # less remixing, closer to the exact solution
    assert l1[0] > 2.5 * l1[2]
    # D_r → 0: what is left is the finite volumes' own error at D_r = 0 (their smearing of
    # the shocks over a few cells), measured here by a direct D_r = 0 march on the same cells
    n = _shown_l1(s)[1]
    flux = make_flux("cubic", gamma=0.9)
    fv0 = march_xi(flux, 0.5, inflow_cells(problem, 0.5, n), 2.0, idf.SCHEME).phi
    l1_fv0 = float(np.mean(np.abs(fv0 - _exact_cell_means(exact(0.5, 0.5, flux=flux), 2.0, n))))
    assert l1_fv0 < 2.0 / n  # first-order at the jumps: about a cell of smearing each
    assert l1[2] == pytest.approx(l1_fv0, rel=0.1, abs=3e-4)


@pytest.mark.parametrize(("cls", "problem", "name", "exact"), CASES)
def test_contours_are_the_levels_of_the_diffusive_field(cls, problem, name, exact):
    s = _scene(cls)
    s.controls.Dr = 0.004
    xs = np.asarray(s.diffusion.src_lines.data["xs"][0], dtype=float)
    zs = np.asarray(s.diffusion.src_lines.data["ys"][0], dtype=float)
    ok = np.isfinite(xs)
    assert ok.sum() > 50
    assert xs[ok].min() >= 0.0 and xs[ok].max() <= s._xi_end * (1 + 1e-12)
    assert zs[ok].min() >= 0.0 and zs[ok].max() <= 1.0
    # at a contour node (x, z) the direct march to x, read at ψ(z), crosses a level
    from app.scenes.cache import cached_profile

    flux, bag = make_flux("cubic", gamma=0.9), cached_profile("bagnold")
    i = np.flatnonzero(ok)[len(np.flatnonzero(ok)) // 2]
    n = _shown_l1(s)[1]
    d = march_xi(flux, 0.5, inflow_cells(problem, 0.5, n), float(xs[i]), idf.SCHEME, Dr=0.004)
    psi_c = (np.arange(n) + 0.5) / n
    phi_at = np.interp(float(bag.psi(zs[i])), psi_c, d.phi)
    assert min(abs(phi_at - lev) for lev in idf.LEVELS) < 0.03


def test_coarser_while_dragging_refined_on_release():
    from panel.io.state import set_curdoc

    s = _scene(HomogeneousScene)
    s.controls.Dr = 0.002
    full = _shown_l1(s)[1]
    doc = FakeServerDoc()
    with set_curdoc(doc):
        w = slider_of(s, s.controls, "Dr")
        browser_drag(w, 0.0022)  # the drag's first move: could be an arrow key, in full
        run_loop(doc)
        assert _shown_l1(s)[1] == full
        browser_drag(w, 0.0025)  # the drag goes on
        run_loop(doc)
        drag = _shown_l1(s)[1]
        assert drag < full
        refines = lambda: [cb for cb in doc.timeouts if getattr(cb, "func", None) == s._refined]  # noqa: E731
        assert not refines()  # nothing waits for a pause: the release says when
        browser_release(w)
        assert refines()
        run_loop(doc)
    assert _shown_l1(s)[1] == full
    # the refined overlay is the full-resolution one of the same state
    assert _shown_l1(s)[0] == pytest.approx(
        idf.cached_station("homogeneous", 0.5, 0.5, "cubic", 0.9, 0.0025, s._xi_end, full, 2.0)[
            "l1"
        ],
        abs=5e-5,
    )


@pytest.mark.parametrize(
    ("attr", "value", "name"), [("Dr", -0.1, "Dr"), ("station", -1.0, "station")]
)
def test_bad_values_are_named_in_the_alert(attr, value, name):
    s = _scene(GradedScene)
    if attr == "Dr":
        s.controls.Dr = value
    else:
        s.controls.Dr = 0.002
        s.station = value
    assert s.alert.visible and name in s.alert.object


def test_overlay_cost_is_bounded_before_it_starts():
    s = _scene(HomogeneousScene)
    s.station = 1000.0  # far downstream of the window: a long march from the last profile
    s.controls.Dr = 0.002
    assert s.alert.visible and "station" in s.alert.object and "limit" in s.alert.object
    with pytest.raises(ValueError, match="limit"):
        idf.check_overlay_work(10**6, 10.0, 0.5, make_flux("cubic", gamma=0.9))


def test_url_round_trip_of_Dr_and_station():
    from app.shell import Explorer

    ex = Explorer(query="?scene=graded&Dr=0.0035&graded.station=3.5")
    assert not ex.url_alert.visible, ex.url_alert.object
    sc = ex.scenes["graded"]
    assert ex.controls.Dr == 0.0035 and sc.station == 3.5
    assert sc.diffusion.figure.visible
    text, lines = sc.diffusion.label.text, np.asarray(sc.diffusion.src_lines.data["xs"][0])
    query = ex.url.search
    assert "Dr=0.0035" in query and "graded.station=3.5" in query
    fresh = Explorer(query=query)
    again = fresh.scenes["graded"]
    assert again.diffusion.label.text == text
    np.testing.assert_array_equal(np.asarray(again.diffusion.src_lines.data["xs"][0]), lines)
    assert fresh.url.search == query
    bad = Explorer(query="?scene=graded&Dr=-1")
    assert bad.url_alert.visible and bad.controls.Dr == 0.0
