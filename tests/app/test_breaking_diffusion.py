"""Headless tests of the D_r > 0 overlay of the breaking-wave scene (part 4 (1.1) with remixing).

The references are outside the overlay's code: a direct relaxation by segcore's API
(:func:`segcore.numerics.diffusive_wave` from the exact wave), the exact D_r = 0 wave of
:func:`segcore.waves.breaking.breaking_wave` averaged over the station's cells by a fine
midpoint rule of this file, and the limit D_r → 0.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import pytest

from app.controls import Controls
from app.scenes import breaking_diffusion as bd
from app.scenes.breaking import BreakingScene
from app.scenes.inflow_diffusion import NO_OVERLAY
from segcore.numerics import diffusive_wave
from segcore.waves.breaking import breaking_wave
from tests.app.fakes import FakeServerDoc, browser_drag, browser_release, run_loop, slider_of

#: The scene's state of these tests: fig. 12c of part 4 (lens-tail), S_r = 1.
WAVE = {"family": "cubic", "gamma": 0.9, "alpha": 0.5, "Sr": 1.0, "profile": "linear"}


def _scene(**controls: Any) -> BreakingScene:
    s = BreakingScene(Controls())
    s.controls.param.update(**{**WAVE, **controls})
    s.activate()
    return s


def _shown(scene: Any) -> tuple[float, int, int]:
    """The L1 distance and the grid (nx, nz) as the text on the profile plot states them."""
    m = re.search(r"L1 = .* = ([0-9.]+)\s+\((\d+) × (\d+) cells", scene.diffusion.label.text)
    assert m, scene.diffusion.label.text
    return float(m.group(1)), int(m.group(2)), int(m.group(3))


def _column_reference(sol: Any, x0: float, x1: float, nx: int, nz: int, k: int, m: int = 64):
    """Exact cell averages of the column k by an m × m midpoint rule per cell."""
    dx = (x1 - x0) / nx
    g = (np.arange(m) + 0.5) / m
    zs = ((np.arange(nz)[:, None] + g[None, :]) / nz).ravel()
    xs = x0 + (k + g) * dx
    return sol.phi_xz(xs[None, :], zs[:, None]).reshape(nz, -1).mean(axis=1)


def test_no_overlay_and_no_relaxation_at_Dr_zero(monkeypatch):
    calls = []
    real = bd.diffusive_wave
    monkeypatch.setattr(bd, "diffusive_wave", lambda *a, **k: calls.append(1) or real(*a, **k))
    s = _scene()
    s.controls.gamma = 0.65  # an ordinary update at D_r = 0
    # the station figure stays laid out, empty but for its note (see the inflow scenes)
    assert s.diffusion.figure.visible and not s.diffusion.span.visible
    assert len(s.diffusion.src_lines.data["xs"]) == 0 and len(s.diffusion.src_dr.data["phi"]) == 0
    assert s.diffusion.label.text == NO_OVERLAY
    assert not calls  # nothing was relaxed
    s.controls.Dr = 0.01
    assert s.diffusion.figure.visible and s.diffusion.span.visible
    assert len(s.diffusion.src_lines.data["xs"][0]) > 10  # the dashed contours
    assert s.diffusion.label.text.startswith("x = ")
    s.controls.Dr = 0.0
    assert s.diffusion.figure.visible and not s.diffusion.span.visible
    assert len(s.diffusion.src_lines.data["xs"]) == 0 and len(s.diffusion.src_dr.data["phi"]) == 0
    assert s.diffusion.label.text == NO_OVERLAY


@pytest.mark.parametrize("station", [0.0, -0.3])
def test_station_profile_and_l1_against_a_direct_relaxation(station):
    Dr = 0.01
    s = _scene()
    s.station = station
    s.controls.Dr = Dr
    assert not s.alert.visible, s.alert.object
    l1_shown, nx, nz = _shown(s)
    sol = breaking_wave(0.9, 0.5, 0.9, 0.1, 1.0)
    w = diffusive_wave(sol, Dr, nx, nz)
    k = int((station - w.x0) // ((w.x1 - w.x0) / nx))
    ref = _column_reference(sol, w.x0, w.x1, nx, nz, k)
    l1 = float(np.mean(np.abs(w.phi[:, k] - ref)))
    assert l1 > 5e-3  # remixing visibly departs from the exact wave
    # the plotted steps are the direct relaxation's column
    plotted = np.asarray(s.diffusion.src_dr.data["phi"])
    np.testing.assert_allclose(plotted, np.repeat(w.phi[:, k], 2), atol=1e-12)
    # the scene's 8 × 8 midpoint rule errs by at most 1/16 of a unit jump in each cell that
    # an interface crosses (a cell strictly between 0 and 1), per cell height 1/nz
    crossed = int(np.sum((ref > 1e-9) & (ref < 1 - 1e-9)))
    assert abs(l1_shown - l1) <= crossed / (16 * nz) + 5e-5
    # the exact line is the exact wave at the station
    ex = np.asarray(s.diffusion.src_exact.data["phi"])
    z = np.asarray(s.diffusion.src_exact.data["z"])
    np.testing.assert_allclose(ex, sol.phi_xz(np.full_like(z, station), z))
    assert s.diffusion.span.location == station


def test_small_Dr_comes_back_to_the_exact_wave():
    s = _scene()
    l1 = []
    for Dr in (0.02, 0.004, 0.0005):
        s.controls.Dr = Dr
        l1.append(_shown(s)[0])
    assert l1[0] > l1[1] > l1[2]
    assert l1[0] > 2.5 * l1[2]


def test_contours_lie_in_the_drawn_window():
    s = _scene()
    s.controls.Dr = 0.01
    xs = np.asarray(s.diffusion.src_lines.data["xs"][0], dtype=float)
    zs = np.asarray(s.diffusion.src_lines.data["ys"][0], dtype=float)
    ok = np.isfinite(xs)
    assert ok.sum() > 30
    x0, x1 = s._xlim()
    assert x0 <= xs[ok].min() and xs[ok].max() <= x1
    assert zs[ok].min() >= 0.0 and zs[ok].max() <= 1.0
    # at a node, the diffusive field (bilinear between the cell centres) is near a level
    w = s.diffusion.result["wave"]
    i = np.flatnonzero(ok)[ok.sum() // 2]
    jx = np.interp(xs[i], w.x, np.arange(w.x.size))
    col = [np.interp(zs[i], w.z, w.phi[:, j]) for j in (int(jx), int(jx) + 1)]
    val = col[0] + (jx - int(jx)) * (col[1] - col[0])
    assert min(abs(val - lev) for lev in bd.LEVELS) < 0.05


def test_coarse_and_warm_while_dragging_refined_on_release(monkeypatch):
    import threading

    from panel.io.state import set_curdoc

    starts = []
    real = bd.diffusive_wave
    loop = threading.get_ident()

    def spy(*a: Any, **k: Any) -> Any:
        if threading.get_ident() == loop:  # the prefetch's relaxations run on workers
            starts.append(k.get("phi0") is not None)
        return real(*a, **k)

    s = _scene()
    s.controls.Dr = 0.01
    full = _shown(s)
    monkeypatch.setattr(bd, "diffusive_wave", spy)
    doc = FakeServerDoc()
    with set_curdoc(doc):
        w = slider_of(s, s.controls, "Dr")
        browser_drag(w, 0.0102)  # the drag's first move (or an arrow key): in full
        run_loop(doc)
        assert _shown(s)[1:] == full[1:]
        _pool_idle()
        starts.clear()
        for Dr in (0.0105, 0.011):
            browser_drag(w, Dr)
            run_loop(doc)
            assert _shown(s)[1:] == (32, 16)
        assert starts == [True, True]  # warm starts: from the full state, then the drag's
        browser_release(w)
        assert [cb for cb in doc.timeouts if getattr(cb, "func", None) == s._refined]
        run_loop(doc)
    assert _shown(s)[1:] == full[1:] == (64, 32)
    key = s._wave_key()
    w = bd.cached_relaxed(key, 0.011, 64, 32)
    assert s.diffusion.result["wave"] is w and w.converged


def test_station_alone_does_not_relax_again(monkeypatch):
    s = _scene()
    s.controls.Dr = 0.01
    calls = []
    real = bd.diffusive_wave
    monkeypatch.setattr(bd, "diffusive_wave", lambda *a, **k: calls.append(1) or real(*a, **k))
    s.station = 0.1
    assert s.diffusion.span.location == 0.1 and not calls


@pytest.mark.parametrize(
    ("attr", "value", "name"), [("Dr", -0.1, "Dr"), ("station", float("nan"), "station")]
)
def test_bad_values_are_named_in_the_alert(attr, value, name):
    s = _scene()
    s.controls.Dr = 0.01
    if attr == "Dr":
        s.controls.Dr = value
    else:
        s.station = value
    assert s.alert.visible and name in s.alert.object


def test_over_budget_is_an_alert_not_a_traceback(monkeypatch):
    monkeypatch.setattr(bd, "MAX_WORK", 1e4)
    s = _scene()
    s.controls.Dr = 0.013
    assert s.alert.visible and "Dr" in s.alert.object and "limit" in s.alert.object
    # nothing relaxed or drawn: the figure keeps its note, which claims no value of D_r
    assert len(s.diffusion.src_dr.data["phi"]) == 0 and s.diffusion.label.text == NO_OVERLAY


def test_numpy_kernels_relax_on_release_only(monkeypatch):
    from panel.io.state import set_curdoc

    s = _scene(family="quartic")  # no compiled kernels for the quartic flux
    s.controls.Dr = 0.01
    assert _shown(s)[1:] == bd.GRID_NUMPY[1]
    calls = []
    real = bd.diffusive_wave
    monkeypatch.setattr(bd, "diffusive_wave", lambda *a, **k: calls.append(1) or real(*a, **k))
    doc = FakeServerDoc()
    with set_curdoc(doc):
        w = slider_of(s, s.controls, "Dr")
        browser_drag(w, 0.0102)  # the drag's first move: relaxed in full
        run_loop(doc)
        calls.clear()
        browser_drag(w, 0.0105)
        run_loop(doc)
    assert not calls and s.diffusion.label.text.endswith("redrawn when the slider is released")


def _pool_idle(timeout: float = 60.0) -> None:
    import time

    from app.pool import get_pool

    end = time.monotonic() + timeout
    while time.monotonic() < end:
        st = get_pool().stats()
        if st["running"] == 0 and st["queued"] == 0:
            return
        time.sleep(0.02)
    raise AssertionError(f"the worker pool is still busy: {get_pool().stats()}")


def _record_relaxations(monkeypatch) -> tuple[list[tuple[float, int]], Any]:
    """From now on, record (D_r, thread) of every relaxation, from an empty cache; returns
    the record and the real :func:`diffusive_wave`."""
    import threading

    threads: list[tuple[float, int]] = []
    real = bd.diffusive_wave

    def recorded(sol, Dr, *a, **k):
        threads.append((Dr, threading.get_ident()))
        return real(sol, Dr, *a, **k)

    monkeypatch.setattr(bd, "diffusive_wave", recorded)
    bd.cached_relaxed.cache_clear()
    return threads, real


def test_prefetch_relaxes_the_next_Dr_step_on_the_worker_pool(monkeypatch):
    """In a server, a D_r step relaxes the next step's diffusive wave on a worker thread (a
    call too long for a turn of the loop); that step then relaxes nothing on the loop and
    draws exactly the direct relaxation."""
    import threading

    from panel.io.state import set_curdoc

    threads, real = _record_relaxations(monkeypatch)
    s = _scene(Dr=0.0085)
    doc = FakeServerDoc()
    with set_curdoc(doc):
        s.controls.Dr = 0.009
        assert not s.alert.visible, s.alert.object
        _pool_idle()
        here = threading.get_ident()
        assert (0.009, here) in threads  # the step itself, on the loop
        ahead = [t for Dr, t in threads if Dr == 0.0095]
        assert ahead and here not in ahead  # the step ahead, on a worker thread
        del threads[:]
        s.controls.Dr = 0.0095
    assert not threads and not s.alert.visible  # served from the cache
    wkey = s._wave_key()
    direct = real(bd.cached_wave(*wkey), 0.0095, *bd.GRID_COMPILED[1])
    np.testing.assert_array_equal(s.diffusion.result["wave"].phi, direct.phi)


def test_no_relaxation_is_prefetched_at_Dr_zero_or_out_of_view(monkeypatch):
    from panel.io.state import set_curdoc

    import app.scenes.breaking as sb

    calls: list[float] = []
    monkeypatch.setattr(sb, "prefetch_relaxed", lambda *a, **k: calls.append(a[1]))
    s = _scene()
    doc = FakeServerDoc()
    with set_curdoc(doc):
        s.controls.gamma = 0.905  # D_r = 0: no diffusive wave to prefetch
        assert not calls
        s.controls.Dr = 0.004
        assert calls == [0.0045, 0.0035]  # the step ahead first, then the one behind
        calls.clear()
        s.set_in_view(frozenset())  # neither the field nor the station figure in view
        s.controls.Dr = 0.0045
        assert not calls


def test_a_page_opened_at_Dr_above_0_prefetches_its_Dr_steps(monkeypatch):
    """A shared link with D_r > 0: the first arrow-key step of D_r either way is ready."""
    import threading

    from panel.io.state import set_curdoc

    threads, _ = _record_relaxations(monkeypatch)
    doc = FakeServerDoc()
    with set_curdoc(doc):
        s = BreakingScene(Controls())
        s.controls.param.update(**{**WAVE, "Dr": 0.0065})
        s.activate()  # the page's first update
        _pool_idle()
    here = threading.get_ident()
    assert [Dr for Dr, t in threads if t == here] == [0.0065]
    assert sorted(Dr for Dr, t in threads if t != here) == [0.006, 0.007]


def test_a_page_opened_at_Dr_zero_prefetches_the_first_Dr_step(monkeypatch):
    """The default page (D_r = 0): its first D_r step up is relaxed on a worker as the page
    opens, once per wave (the cache is shared by every visitor), and then drawn from it."""
    import threading

    from panel.io.state import set_curdoc

    threads, real = _record_relaxations(monkeypatch)
    doc = FakeServerDoc()
    with set_curdoc(doc):
        s = BreakingScene(Controls())
        s.controls.param.update(**WAVE)
        assert s.controls.Dr == 0.0
        s.activate()  # the page's first update
        _pool_idle()
        here = threading.get_ident()
        step = s.controls.param["Dr"].step
        assert threads and all(t != here for _, t in threads)  # nothing on the loop
        assert [Dr for Dr, _ in threads] == [step]  # the step up only: D_r < 0 is not legal
        del threads[:]
        s.controls.Dr = step
        assert not threads and not s.alert.visible  # served from the cache
    direct = real(bd.cached_wave(*s._wave_key()), step, *bd.GRID_COMPILED[1])
    np.testing.assert_array_equal(s.diffusion.result["wave"].phi, direct.phi)


def test_the_exact_cells_are_those_of_the_relaxations_domain():
    """The cached exact cell averages (shared by every D_r) are the exact wave averaged over
    the relaxed wave's own cells, read-only; the station's exact column likewise."""
    s = _scene(Dr=0.01)
    wkey = s._wave_key()
    sol = bd.cached_wave(*wkey)
    nx, nz = bd.GRID_COMPILED[1]
    w = bd.cached_relaxed(wkey, 0.01, nx, nz)
    cells = bd.cached_exact_cells(wkey, nx, nz)
    np.testing.assert_array_equal(cells, bd.exact_wave_cells(sol, nx, nz, w.x0, w.x1))
    assert not cells.flags.writeable
    k = int((0.2 - w.x0) // ((w.x1 - w.x0) / nx))
    col = bd.cached_station_exact(wkey, nx, nz, 0.2)
    assert col["k"] == k and not col["phi_exact"].flags.writeable
    # the scene's 8 × 8 rule against this file's 64 × 64 one: within 1/16 of a unit jump
    ref = _column_reference(sol, w.x0, w.x1, nx, nz, k)
    assert np.max(np.abs(col["phi_exact"] - ref)) <= 1 / 16 + 1e-12


def test_a_Dr_step_to_a_relaxed_wave_only_redraws(monkeypatch):
    """Back and forth between two relaxed values of D_r: no relaxation, no evaluation of the
    exact wave in the cells or at the station, and the same picture as the first time."""
    s = _scene(Dr=0.01)
    s.controls.Dr = 0.0105
    first = {k: np.array(v) for k, v in s.diffusion.src_dr.data.items()}
    exact_first = np.array(s.diffusion.src_exact.data["phi"])
    calls: list[str] = []
    for name in ("diffusive_wave", "exact_wave_cells", "station_exact"):
        real = getattr(bd, name)
        monkeypatch.setattr(
            bd, name, lambda *a, _n=name, _r=real, **k: calls.append(_n) or _r(*a, **k)
        )
    s.controls.Dr = 0.01
    s.controls.Dr = 0.0105
    assert not calls and not s.alert.visible
    for k, v in first.items():
        np.testing.assert_array_equal(s.diffusion.src_dr.data[k], v)
    np.testing.assert_array_equal(s.diffusion.src_exact.data["phi"], exact_first)
    # the drawn column is the direct relaxation's (segcore's API, not the scene's caches)
    wkey = s._wave_key()
    direct = diffusive_wave(bd.cached_wave(*wkey), 0.0105, *bd.GRID_COMPILED[1])
    k = bd.cached_station_exact(wkey, *bd.GRID_COMPILED[1], s.diffusion.result["x"])["k"]
    np.testing.assert_array_equal(s.diffusion.src_dr.data["phi"], np.repeat(direct.phi[:, k], 2))
