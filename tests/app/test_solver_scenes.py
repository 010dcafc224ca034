"""Headless tests of the solver scenes: plotted data against segcore, background runs,
cancellation and supersession by newer parameter values."""

from __future__ import annotations

import numpy as np
import pytest

from app.controls import Controls
from app.scenes import scene_spec
from app.scenes.shearbox_evolution import ShearBoxScene, segregation_time
from app.scenes.solver_lab import SolverLabScene
from app.scenes.wave_formation import WaveFormationScene
from segcore.flux import CubicFlux
from segcore.numerics.problems import run_problem
from segcore.numerics.reference import steady_profile_cells
from segcore.numerics.shearbox import box_height


def _make(cls, **params):
    s = cls(Controls())
    s.param.update(**params)
    s.activate()
    assert s.wait(120)
    return s


@pytest.mark.parametrize(
    ("slug", "cls"),
    [("solver-lab", SolverLabScene), ("shearbox", ShearBoxScene), ("wave-formation", WaveFormationScene)],
)  # fmt: skip
def test_registered(slug, cls):
    assert scene_spec(slug).load() is cls


def test_solver_lab_plots_the_solve_and_the_exact_profile():
    s = _make(SolverLabScene, problem="homogeneous", gamma=0.9, value=0.8, Sr=0.5, xi=4.0, n=200)
    ref = run_problem("homogeneous", n=200, gamma=0.9, phi0=0.8, Sr=0.5, xi=4.0)
    d = s.src.data
    np.testing.assert_array_equal(d["phi"], ref["profile"]["phi"])
    np.testing.assert_allclose(d["exact"], ref["profile"]["phi_exact"], atol=1e-15)
    np.testing.assert_allclose(np.asarray(d["phi"]) - d["exact"], d["err"], atol=1e-15)
    assert f"{ref['l1_error']:.3e}" in s.summary.object and "fan" in s.summary.object
    assert s.progress.value == 100 and s.cancel_button.disabled
    assert not s.alert.visible


def test_solver_lab_bad_input_shows_alert_and_keeps_plots():
    s = _make(SolverLabScene, n=100)
    before = list(s.src.data["phi"])
    s.gamma = 1.5
    s.wait(30)
    assert s.alert.visible and "gamma" in s.alert.object
    assert list(s.src.data["phi"]) == before


def test_new_value_supersedes_a_stale_run_and_cancel_works():
    s = _make(SolverLabScene, n=100)
    s.param.update(n=6400, xi=8.0)  # a long run …
    gen_long = s.runner.generation
    s.n = 150  # … superseded by a newer value
    assert s.runner.generation == gen_long + 1
    assert s.wait(120)
    assert len(s.src.data["phi"]) == 150
    s.n = 6400
    s.cancel_run()
    assert s.wait(60)
    assert len(s.src.data["phi"]) == 150  # the cancelled run left the last result
    assert "cancelled" in s.status.object.lower()


def test_shearbox_heat_map_and_steady_profile():
    s = _make(ShearBoxScene, kappa=0.89, Phi=0.5, Sr=0.03, Pe=29.6, t_end=300.0, n=40)
    H = box_height(30.0)
    img = s.src_img.data["image"][0]
    assert img.shape == (40, 201)
    assert img.min() >= 0.0 and img.max() <= 1.0
    np.testing.assert_allclose(img[:, 0], np.r_[np.zeros(20), np.ones(20)], atol=1e-12)
    steady = steady_profile_cells(CubicFlux(0.89), 0.03, 0.03 / 29.6, 0.5, H, 40)
    np.testing.assert_allclose(s.src_prof.data["steady"], steady)
    # by t̂ = 300 the box is close to the steady balance
    assert np.mean(np.abs(s.src_prof.data["phi"] - steady)) < 0.02
    ts = segregation_time(0.89, 0.5, 0.03, H)
    assert s.span_ts.visible and s.span_ts.location == pytest.approx(ts)


def test_segregation_time_quadratic_is_310():
    # (3.10) for a box of height H: t̂_s = H (√(1−Φ) + √Φ)² / S_r
    H = box_height(30.0)
    Phi, Sr = 0.3, 0.016
    expect = H * (np.sqrt(1 - Phi) + np.sqrt(Phi)) ** 2 / Sr
    assert segregation_time(0.0, Phi, Sr, H) == pytest.approx(expect, rel=1e-9)


def test_wave_formation_frames_and_exact_overlay():
    s = _make(WaveFormationScene, gamma=0.0, alpha=0.5, Sr=1.0, t_end=6.0, n=20)
    r = s.result
    assert s.player.end == len(r["history"]["t"]) - 1 == WaveFormationScene.n_frames
    last = s.src_img.data["image"][0]
    np.testing.assert_array_equal(last, r["history"]["phi"][-1])
    s.frame = 0  # the initial monotone interface: φ never increases upwards
    first = s.src_img.data["image"][0]
    assert np.all(np.diff(first, axis=0) <= 1e-12)
    assert len(s.src_feat.data["xs"]) > 0 and "shock" in s.src_feat.data["kind"]
    assert abs(r["mass_drift"]) < 1e-12
