"""Headless tests of the cone scene: the plotted data against segcore and the tables."""

from __future__ import annotations

import numpy as np
import pytest

from app.controls import Controls
from app.scenes import scene_spec
from app.scenes.cone import ConeScene
from app.scenes.cone_runner import BoundedCache
from segcore.cone.data import load_fingering_runs
from segcore.cone.fits import cone_fit
from segcore.cone.material import table_a_material
from segcore.cone.steady import SteadyCone

M = table_a_material()


@pytest.fixture
def scene():
    s = ConeScene(Controls())
    s.activate()
    yield s
    s.cancel_simulation()
    s.wait(30)


def test_registered():
    assert scene_spec("cone").load() is ConeScene


def test_steady_profiles_plotted(scene):
    scene.Q = 17.5
    d = scene.src_steady.data
    s = SteadyCone(17.5e-6)
    r = np.asarray(d["r"]) * 1e-3
    np.testing.assert_allclose(np.asarray(d["h"]) * 1e-3, s.h(r), rtol=1e-12)
    np.testing.assert_allclose(np.asarray(d["u"]) * 1e-3, s.u(r), rtol=1e-12)
    np.testing.assert_allclose(d["Fr"], s.Fr(r), rtol=1e-12)
    # h_stop, h_start marked (erratum 2) and the β line on the Fr plot
    assert scene.span_stop.location == pytest.approx(0.525, abs=5e-4)
    assert scene.span_start.location == pytest.approx(1.09, abs=5e-3)
    assert scene.span_beta.location == pytest.approx(0.136)
    rc, rs = scene.src_hmarks.data["r"]
    assert rc == pytest.approx(s.r_crit() * 1e3)
    assert rs == pytest.approx(s.r_stop() * 1e3)
    assert not scene.alert.visible


def test_r_crit_plot_data(scene):
    runs = load_fingering_runs()
    tb = scene.src_tableB.data
    np.testing.assert_array_equal(tb["Q"], runs.Q_cm3s)
    np.testing.assert_allclose(np.asarray(tb["hi"]) - np.asarray(tb["lo"]), 2 * runs.r_crit_err_mm)
    k, e = np.polyfit(runs.Q_cm3s, runs.r_crit_mm, 1)
    fit = scene.src_fit.data
    np.testing.assert_allclose(fit["r"], k * np.asarray(fit["Q"]) + e, rtol=1e-10)
    assert np.all(np.asarray(fit["lo"]) < np.asarray(fit["r"]))
    th = scene.src_th_start.data
    slope = 1 / (2 * np.pi * M.U0 * M.h_start**2.5) * 1e-3  # mm per cm³/s
    np.testing.assert_allclose(th["r"], slope * np.asarray(th["Q"]), rtol=1e-12)
    a, b = np.polyfit(runs.Q_cm3s, runs.n_fingers, 1)
    fg = scene.src_fingers.data
    np.testing.assert_allclose(fg["n"], a * np.asarray(fg["Q"]) + b, rtol=1e-10)
    assert scene.src_Qnow.data["Q"] == [scene.Q]


def test_material_change_moves_everything(scene):
    scene.zeta = 30.0
    m = table_a_material(zeta=np.radians(30.0))
    assert scene.span_stop.location == pytest.approx(m.h_stop * 1e3)
    fit = cone_fit(None, m)
    hc_line = scene.src_th_crit.data
    # the h_crit line has the fitted slope k whatever the material (erratum 1 inverts (5.63))
    np.testing.assert_allclose(
        np.asarray(hc_line["r"])[1:] / np.asarray(hc_line["Q"])[1:], fit.r_crit.slope, rtol=1e-10
    )


def test_bad_input_shows_alert_and_keeps_plots(scene):
    before = dict(scene.src_steady.data)
    scene.Q = -3.0
    assert scene.alert.visible and "Q" in scene.alert.object
    np.testing.assert_array_equal(scene.src_steady.data["h"], before["h"])
    scene.Q = 15.0
    assert not scene.alert.visible
    scene.zeta = 40.0
    assert scene.alert.visible and "zeta" in scene.alert.object


def test_plan_view(scene):
    scene.Q = 20.0
    names = scene.src_circles.data["name"]
    assert "r_crit, steady theory" in names and "cone rim (basal radius)" in names
    i = names.index("r_crit, fit of Table B")
    xs = np.asarray(scene.src_circles.data["xs"][i])
    fit = cone_fit()
    assert xs.max() == pytest.approx(float(fit.r_crit(20.0)), rel=1e-6)  # a plan-view radius
    rim = names.index("cone rim (basal radius)")
    assert np.asarray(scene.src_circles.data["xs"][rim]).max() == pytest.approx(446.4)
    img = scene.src_plan.data["image"][0]
    assert np.isfinite(img).any() and np.nanmax(img) > M.h_start * 1e3


def test_simulation_in_background(scene):
    scene.Q = 25.0
    scene.sim_T = 4.0
    scene.sim_n = 80
    scene.run_simulation()
    assert scene.wait(60)
    res = scene.result
    assert res is not None and res.t[-1] == pytest.approx(4.0)
    assert scene.progress.value == 100
    assert scene.frame == res.t.size - 1
    fr = scene.src_frame.data
    np.testing.assert_allclose(fr["h"], res.h[-1] * 1e3)
    front = scene.src_front.data
    np.testing.assert_allclose(front["rf"], (res.r_front - res.config.r0) * 1e3)
    if res.r_thin is not None:
        assert scene.src_simpred.data["r"] == [pytest.approx(res.r_thin * 1e3)]
    # animate: an earlier frame shows the earlier snapshot
    scene.frame = 3
    np.testing.assert_allclose(scene.src_frame.data["h"], res.h[3] * 1e3)
    # the same parameters again come from the bounded cache
    n_cached = len(scene.runner.cache)
    scene.run_simulation()
    assert scene.wait(10)
    assert "cached" in scene.status.object and len(scene.runner.cache) == n_cached


def test_newer_run_supersedes_and_cancel(scene):
    scene.sim_T = 30.0
    scene.sim_n = 300
    g1 = scene.run_simulation()
    scene.Q = 12.0  # a running simulation restarts with the newer value
    assert scene.runner.generation > g1
    scene.cancel_simulation()
    assert scene.wait(60)
    assert scene.result is None or scene.result.config.Q == pytest.approx(12e-6)
    assert "cancel" in scene.status.object.lower()


def test_bounded_cache():
    c = BoundedCache(max_items=2)
    for i in range(5):
        c.put(i, i)
    assert len(c) == 2 and c.get(0) is None and c.get(4) == 4
    with pytest.raises(ValueError):
        BoundedCache(0)


def test_sessions_do_not_share_state():
    a, b = ConeScene(Controls()), ConeScene(Controls())
    a.activate()
    b.activate()
    a.Q = 33.0
    assert b.Q == 20.0
    assert a.runner is not b.runner and a.runner.cache is not b.runner.cache


def test_sweep_adds_simulated_points(scene):
    from segcore.cone.simulation import simulate

    qs = (12.0, 24.0)
    scene.run_sweep(Qs=qs, n=60, t_end=6.0)
    assert scene.wait(120)
    pts = scene.src_simpred.data
    assert list(pts["Q"]) == list(qs)
    # each plotted point is the simulation's r(h < h_start) for that flux, run independently
    ref = simulate(24e-6, 6.0, n=60, dt_out=0.5, r0=scene.r0_mm * 1e-3, R=0.4464)
    assert pts["r"][1] == pytest.approx(ref.r_thin * 1e3, rel=1e-12)
    assert "Sweep finished" in scene.status.object and scene.progress.value == 100
    # the slope of the simulated points is close to the steady theory's (5.63)
    slope = (pts["r"][1] - pts["r"][0]) / (qs[1] - qs[0])
    assert slope == pytest.approx(1 / (2 * np.pi * M.U0 * M.h_start**2.5) * 1e-3, rel=0.1)


# -- open questions: bidisperse front (5.84)–(5.85) and the fingering-onset test (§5.3.3) ----
def test_bidisperse_preset_plots_the_segcore_run(scene):
    from app.scenes.cone_open import bidisperse_columns
    from segcore.cone.bidisperse import BidisperseSimulation, steady_concentration

    label = next(k for k in scene.presets if k.startswith("Bidisperse front"))
    scene.apply_preset(label)
    assert scene.open_study == "bidisperse" and not scene.alert.visible
    scene.bi_T, scene.bi_n = 2.0, 50  # shorter, and superseding the preset's run
    scene.run_open("bidisperse")
    assert scene.wait(60)
    res = scene.open_result
    direct = BidisperseSimulation(scene.bidisperse_config()).run_bidisperse()
    np.testing.assert_array_equal(scene.src_bi.data["h"], direct.h[-1] * 1e3)
    np.testing.assert_array_equal(scene.src_bi_hist.data["phi_front"], direct.phi_front)
    assert bidisperse_columns(res)["history"]["t"][-1] == pytest.approx(2.0)
    # the plotted physics: large-rich front, the gate at the exact steady concentration
    assert direct.phi_front[-1] < 0.5 * direct.phi_source[-1]
    assert scene.src_bi_steady.data["phi"][0] == pytest.approx(steady_concentration(0.7, 0.0))
    assert "phase mass errors" in scene.status.object


def test_fingering_preset_plots_the_segcore_scan(scene):
    from app.scenes.cone_open import fingering_columns
    from segcore.cone.fingering import FingeringJob

    label = next(k for k in scene.presets if k.startswith("Fingering onset, run 26"))
    scene.apply_preset(label)
    assert scene.open_study == "fingering" and scene.Q == pytest.approx(12.97)
    scene.fg_T, scene.fg_seeds, scene.fg_n, scene.fg_theta = 0.5, 1, 30, 4
    scene.run_open("fingering")  # supersedes the preset's longer scan
    assert scene.wait(120)
    job = scene.fingering_job()
    assert scene.open_result.job == job
    fresh = FingeringJob(**{f: getattr(job, f) for f in job.__dataclass_fields__})
    direct = fingering_columns(fresh.run_job())
    plotted = {"thick": dict(scene.src_fg_thick.data), "thin": dict(scene.src_fg_thin.data)}
    assert plotted == direct
    assert "Fingering test, mode 43" in scene.status.object


def test_open_question_bad_input_names_the_parameter(scene):
    scene.bi_phi0 = 1.4
    with pytest.raises(ValueError, match="phi0"):
        scene.bidisperse_config()
    scene.fg_mode = 0
    with pytest.raises(ValueError, match="mode"):
        scene.fingering_job()
    scene.bi_phi0 = 0.7
    scene.open_study = "bidisperse"
    scene.bi_dzeta = 9.0
    scene.open_study = "none"
    scene.open_study = "bidisperse"  # a bad Δζ reaches the alert, not a traceback
    assert scene.alert.visible and "dzeta" in scene.alert.object


def _sources_of(scene):
    """Every data source of the scene's figures, with the levels of the renderers using it."""
    out: dict = {}
    for f in scene.figures:
        for r in f.renderers:
            src = getattr(r, "data_source", None)
            if src is not None:
                out.setdefault(src, set()).add(r.level)
    return out


def test_a_Q_step_redraws_only_live_renderers_and_moves_no_axis(scene):
    """A Q step sends only sources drawn on the overlay level, and no figure's fixed axis
    moves: the browser then repaints only the figures' overlay canvases (a source of a
    glyph-level renderer, or a moved axis, repaints the whole figure)."""
    srcs = _sources_of(scene)
    sent: list = []
    for src in srcs:
        src.on_change("data", lambda attr, old, new, src=src: sent.append(src))
    fixed = [
        f for f in scene.figures if hasattr(f.y_range, "start") and f.y_range.start is not None
    ]
    assert scene.fig_sim in fixed  # its steady line moves with Q: its axes are the server's
    axes = [(f.x_range.start, f.x_range.end, f.y_range.start, f.y_range.end) for f in fixed]
    for q in (20.1, 20.0, 19.9, 20.0):
        scene.Q = q
    assert sent, "a Q step redraws the steady theory"
    assert {s.name or s.id for s in sent if srcs[s] != {"overlay"}} == set()
    assert [(f.x_range.start, f.x_range.end, f.y_range.start, f.y_range.end) for f in fixed] == axes
    # the plan view's raster keeps its square (its data range follows the raster and the rim)
    assert scene.src_plan.data["dw"] == [pytest.approx(2 * 1.02 * 446.4)]


def test_the_simulation_axes_hold_the_steady_line_and_the_frame(scene):
    for q in (5.0, 60.0, 20.0):  # far apart: the axes must follow
        scene.Q = q
        d = scene.src_steady_sim.data
        x, y = scene.fig_sim.x_range, scene.fig_sim.y_range
        assert x.start <= min(d["r"]) and max(d["r"]) <= x.end
        assert y.start <= np.nanmin(d["h"]) and np.nanmax(d["h"]) <= y.end
        assert y.start <= M.h_start * 1e3 <= y.end  # the h_start line stays in view
