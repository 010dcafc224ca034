"""Headless tests of the breaking-waves scene: the plotted data against segcore."""

from __future__ import annotations

import numpy as np
import pytest

from app.controls import Controls
from app.figures import colour_codes
from app.scenes import scene_spec
from app.scenes.breaking import BreakingScene, unfold
from segcore.waves.breaking import GAMMA_TAIL, breaking_wave
from segcore.waves.paths import default_x_start, particle_path, recirculation_times


@pytest.fixture(scope="module")
def scene():
    s = BreakingScene(Controls())
    s.activate()
    return s


def test_registered():
    assert scene_spec("breaking").load() is BreakingScene


def test_field_and_features_match_segcore(scene):
    scene.controls.param.update(family="cubic", gamma=0.9, alpha=0.5, Sr=1.0, profile="linear")
    scene.param.update(Hup=0.9, Hdown=0.1)
    sol = breaking_wave(0.9, 0.5, 0.9, 0.1, 1.0)
    assert "lens-tail" in scene.structure_label.object
    img = scene.field.source.data
    x0, dw = img["x"][0], img["dw"][0]
    x, z, phi = sol.raster(240, 120, xlim=(x0, x0 + dw))
    np.testing.assert_array_equal(scene.field.values, phi)
    np.testing.assert_array_equal(img["image"][0], colour_codes(phi))  # what the plot colours
    # the drawn lines (float32 in the browser: within 2⁻²⁴ relative, below rtol = 1e-7)
    shocks = scene.field_features.lines_by_kind()["shock"]
    phys = sol.to_physical()
    ag = next(f for f in phys.features if f.name == "AG")
    i = shocks["name"].index("AG")
    np.testing.assert_allclose(shocks["xs"][i], ag.xi)
    np.testing.assert_allclose(shocks["ys"][i], ag.psi)
    labels = scene.points.source.data["label"]
    assert set(labels) == set("ABCDEFG")
    # the characteristics diagram uses the unfolded ψ: the upper shock BC lies above −ψ_R
    cs = scene.char_features.lines_by_kind()["shock"]
    j = cs["name"].index("BC")
    assert min(cs["ys"][j]) >= -sol.frame.psi_R - 1e-12
    np.testing.assert_allclose(cs["ys"][j], unfold(sol, sol.feature("BC").psi, True))


def test_structure_label_follows_gamma_across_half_and_Gamma(scene):
    seen = []
    for g in (0.3, 0.6, GAMMA_TAIL + 0.01, 0.95):
        scene.controls.gamma = g
        seen.append(scene.structure_label.object)
        assert scene.strip_marker.data["x"] == [g]
    assert "convex lens" in seen[0] and "non-convex lens" in seen[1]
    assert "lens-tail" in seen[2] and "lens-tail" in seen[3]


def test_paths_and_recirculation_curve(scene):
    scene.controls.param.update(family="cubic", gamma=0.9, alpha=0.5, Sr=1.0, profile="linear")
    scene.param.update(Hup=0.9, Hdown=0.1, species="large")
    sol = breaking_wave(0.9, 0.5, 0.9, 0.1, 1.0)
    d = scene.path_src.data
    zs = scene.default_heights(sol, "large")
    assert len(d["xs"]) == len(zs)
    p = particle_path(sol, "large", float(zs[0]), n=60)
    np.testing.assert_allclose(d["xs"][0], p.x)
    np.testing.assert_allclose(d["ys"][0], p.z)
    t = scene.time_src.data
    ref, _ = recirculation_times(
        sol, "large", np.asarray(t["z"]), default_x_start(sol, "large"), n=30
    )
    np.testing.assert_allclose(t["t"], ref)
    # a tap launches one more particle at that height
    n0 = len(d["xs"])
    scene.launch(0.102)
    d = scene.path_src.data
    assert len(d["xs"]) == n0 + 1
    assert d["ys"][-1][0] == pytest.approx(0.102)


def test_bad_input_shows_alert_and_keeps_plots(scene):
    scene.param.update(Hup=0.9, Hdown=0.1)
    before = scene.field.source.data["image"][0].copy()
    scene.Hdown = 0.95
    assert scene.alert.visible and "Hdown" in scene.alert.object
    np.testing.assert_array_equal(scene.field.source.data["image"][0], before)
    scene.Hdown = 0.1
    assert not scene.alert.visible


def test_presets_reproduce_fig12(scene):
    fig12 = [p for p in scene.presets if p.startswith("Fig. 12")]
    for label, g in zip(fig12, (0.35, 0.65, 0.9), strict=True):
        scene.apply_preset(label)
        assert scene.controls.gamma == g
        assert scene.sol.structure == breaking_wave(g, 0.5).structure


def test_csv_export(scene):
    scene.controls.param.update(family="cubic", gamma=0.9, alpha=0.5, Sr=1.0, profile="linear")
    field = scene.csv_field().splitlines()
    rows = [ln for ln in field if ln and not ln.startswith("#")]
    assert rows[0].replace(" ", "") == "x,z,phi"
    assert len(rows) - 1 == scene.field.source.data["image"][0].size
    vals = np.array([[float(v) for v in ln.split(",")] for ln in rows[1:]])
    assert vals[:, 2].min() >= 0 and vals[:, 2].max() <= 1
    paths = [ln for ln in scene.csv_paths().splitlines() if ln and not ln.startswith("#")]
    assert len(paths) - 1 == sum(len(x) for x in scene.path_src.data["xs"])
    times = [ln for ln in scene.csv_times().splitlines() if ln and not ln.startswith("#")]
    assert len(times) - 1 == len(scene.time_src.data["t"])
    assert scene.main() is not None and scene.sidebar()


def test_drag_recomputes_only_what_moved():
    """While γ is dragged: the wave, lines, paths and a half-resolution field follow γ, the
    fig. 16 curve is left untouched until the release; a launch redraws only the paths."""
    s = BreakingScene(Controls())
    s.controls.param.update(family="cubic", gamma=0.9, alpha=0.5, Sr=1.0, profile="linear")
    s.activate()
    curve = s.time_src.data
    n0 = dict(s.compute_counts)
    s.force_drag = True
    for g in (0.88, 0.86, 0.84):
        s.controls.gamma = g
    n1 = s.compute_counts
    assert n1["wave"] == n0["wave"] + 3 and n1["lines"] == n0["lines"] + 3
    assert n1["paths"] == n0["paths"] + 3
    assert n1["curve"] == n0["curve"]
    assert s.time_src.data is curve  # not even re-sent
    assert "released" in s.fig_time.title.text
    assert np.shape(s.field.source.data["image"][0]) == (60, 120)
    sol = breaking_wave(0.84, 0.5, 0.9, 0.1, 1.0)
    z0 = float(s.default_heights(sol, "large")[0])
    np.testing.assert_allclose(s.path_src.data["ys"][0], particle_path(sol, "large", z0, n=60).z)
    # the release: full-resolution field and the curve of the current wave, wave not rebuilt
    s.force_drag = False
    s.refresh({"refine"})
    n2 = dict(s.compute_counts)
    assert n2["wave"] == n1["wave"] and n2["curve"] == n0["curve"] + 1
    assert np.shape(s.field.source.data["image"][0]) == (120, 240)
    t = s.time_src.data
    ref, _ = recirculation_times(
        sol, "large", np.asarray(t["z"]), default_x_start(sol, "large"), n=30
    )
    np.testing.assert_allclose(t["t"], ref)
    assert "released" not in s.fig_time.title.text
    # a launch recomputes the paths only: field and curve data are the same objects
    img, tdata = s.field.source.data["image"][0], s.time_src.data
    s.launch(0.2)
    assert s.field.source.data["image"][0] is img and s.time_src.data is tdata
    n3 = dict(s.compute_counts)
    assert {k: n3[k] - n2[k] for k in n3} == {
        "wave": 0,
        "lines": 0,
        "field": 0,
        "paths": 1,
        "curve": 0,
    }
    # switching the species: new paths and curve, the wave and its field are kept
    s.species = "small"
    n4 = dict(s.compute_counts)
    assert {k: n4[k] - n3[k] for k in n4} == {
        "wave": 0,
        "lines": 0,
        "field": 0,
        "paths": 1,
        "curve": 1,
    }
    assert s.field.source.data["image"][0] is img


def test_refine_callback_draws_full_picture_after_the_drag_pauses():
    """The release's redraw: full field and curve if shown, else on the next activation."""
    s = BreakingScene(Controls())
    s.controls.param.update(family="cubic", gamma=0.9, alpha=0.5, Sr=1.0, profile="linear")
    s.activate()
    s.force_drag = True
    s.controls.gamma = 0.85
    s.force_drag = None
    n = s.compute_counts["curve"]
    s.deactivate()
    s._refined(None)
    assert s.compute_counts["curve"] == n and "refine" in s.stale
    s.activate()
    assert s.compute_counts["curve"] == n + 1
    assert np.shape(s.field.source.data["image"][0]) == (120, 240)
    sol = breaking_wave(0.85, 0.5, 0.9, 0.1, 1.0)
    ref, _ = recirculation_times(
        sol, "large", np.asarray(s.time_src.data["z"]), default_x_start(sol, "large"), n=30
    )
    np.testing.assert_allclose(s.time_src.data["t"], ref)


def test_characteristics_diagram_draws_24_characteristics_unfolded(scene):
    scene.controls.param.update(family="cubic", gamma=0.65, alpha=0.5, Sr=1.0, profile="linear")
    scene.param.update(Hup=0.9, Hdown=0.1)
    sol = breaking_wave(0.65, 0.5, 0.9, 0.1, 1.0)
    drawn = scene.char_features.lines_by_kind()["characteristic"]
    chars = sol.characteristics(24)
    assert len(drawn["xs"]) == len(chars) > 10
    for xs, ys, c in zip(drawn["xs"], drawn["ys"], chars, strict=True):
        np.testing.assert_allclose(xs, c.xi)
        np.testing.assert_allclose(ys, unfold(sol, c.psi, sol.branch.get(c.name, False)))


def _source_changes(scene, step):
    """The data sources (and ranges) of the scene's figures that one call of ``step`` changes."""
    from bokeh.document import Document
    from bokeh.document.events import ColumnDataChangedEvent, ColumnsPatchedEvent

    doc = Document()
    for f in scene.figures:
        doc.add_root(f)
    seen = []
    doc.on_change(seen.append)
    step()
    for f in scene.figures:
        doc.remove_root(f)
    kinds = (ColumnDataChangedEvent, ColumnsPatchedEvent)
    return {id(e.model) for e in seen if isinstance(e, kinds)}, seen


def test_a_gamma_step_changes_one_source_per_drawn_layer():
    """One γ step: the field, the lines of each plot (one merged source each), the points,
    the γ marker, the paths, their arrows and the fig. 16 curve; nothing else."""
    s = BreakingScene(Controls(gamma=0.65, alpha=0.5, Sr=1.0, profile="linear"))
    s.activate()
    changed, _ = _source_changes(s, lambda: setattr(s.controls, "gamma", 0.655))
    layers = [s.field.source, s.field_features.source, s.char_features.source,
              s.points.source, s.strip_marker, s.path_src, s.arrow_src["large"], s.time_src]  # fmt: skip
    assert changed == {id(src) for src in layers}


def _count_computations(monkeypatch) -> list[str]:
    """Record every wave, particle path and raster computed from now on (in place)."""
    import segcore.waves.paths as paths
    from app.scenes import breaking_data, breaking_diffusion
    from segcore.waves.breaking import BreakingWaveSolution

    calls: list[str] = []
    for owner, name in ((breaking_diffusion, "breaking_wave"), (paths, "particle_path"),
                        (breaking_data, "particle_path"), (BreakingWaveSolution, "raster")):  # fmt: skip
        real = getattr(owner, name)
        monkeypatch.setattr(
            owner, name, lambda *a, real=real, name=name, **k: calls.append(name) or real(*a, **k)
        )
    return calls


def test_sessions_share_the_wave_and_what_is_drawn_from_it(monkeypatch):
    a = BreakingScene(Controls(gamma=0.755, alpha=0.5, Sr=1.0, profile="linear"))
    a.activate()
    calls = _count_computations(monkeypatch)
    b = BreakingScene(Controls(gamma=0.755, alpha=0.5, Sr=1.0, profile="linear"))
    b.activate()
    assert not calls  # the second session computed nothing
    assert b.sol is a.sol
    np.testing.assert_array_equal(b.field.values, a.field.values)
    np.testing.assert_array_equal(b.time_src.data["t"], a.time_src.data["t"])


def test_prefetch_computes_the_next_gamma_step_in_short_turns(monkeypatch):
    """In a server, after a γ step the next step ahead is computed into the caches (one call
    per event-loop turn); that step then computes nothing and draws what a cold step draws."""
    from panel.io.state import set_curdoc

    from tests.app.fakes import FakeServerDoc

    s = BreakingScene(Controls(gamma=0.805, alpha=0.5, Sr=1.0, profile="linear"))
    s.activate()
    doc = FakeServerDoc()
    with set_curdoc(doc):
        s.controls.gamma = 0.81
        turns = 0
        while doc.timeouts:  # the event loop: run each queued turn
            doc.timeouts.pop(0)()
            turns += 1
        assert turns >= 8  # lines, field, paths, four parts of the curve, for each side
        calls = _count_computations(monkeypatch)
        s.controls.gamma = 0.815
    assert not calls and not s.alert.visible
    sol = breaking_wave(0.815, 0.5, 0.9, 0.1, 1.0)
    np.testing.assert_array_equal(s.field.values, sol.raster(240, 120, xlim=s._xlim())[2])
    t = s.time_src.data
    ref, _ = recirculation_times(
        sol, "large", np.asarray(t["z"]), default_x_start(sol, "large"), n=30
    )
    np.testing.assert_allclose(t["t"], ref)


def test_projector_mode_thickens_the_feature_lines():
    s = BreakingScene(Controls(gamma=0.65, alpha=0.5, Sr=1.0, profile="linear"))
    s.activate()
    thin = [list(layer.source.data["line_width"]) for layer in (s.field_features, s.char_features)]
    s.controls.projector = True
    thick = [list(layer.source.data["line_width"]) for layer in (s.field_features, s.char_features)]
    for a, b in zip(thin, thick, strict=True):
        assert len(a) == len(b) > 0
        np.testing.assert_allclose(b, 1.35 * np.asarray(a))


def test_gamma_one_draws_the_lens_and_the_start_of_an_endless_tail():
    """At γ = 1, ξ_F = −∞ (§2.3 of part 4): the field shows 1.5 lens lengths of the tail."""
    s = BreakingScene(Controls(gamma=0.995, alpha=0.5, Sr=1.0, profile="linear"))
    s.activate()
    s.controls.gamma = 1.0
    assert not s.alert.visible, s.alert.object
    sol = breaking_wave(1.0, 0.5, 0.9, 0.1, 1.0)
    assert sol.domain[0] == -np.inf
    x0, x1 = s._xlim()
    assert x0 == pytest.approx(sol.frame.x_of_xi(sol.struct.xi_A) - 1.5 * sol.values["lens_length"])
    assert sol.frame.x_of_xi(sol.domain[1]) < x1 < np.inf
    np.testing.assert_array_equal(s.field.values, sol.raster(240, 120, xlim=(x0, x1))[2])
    assert s.fig_field.x_range.start < x0 and x1 < s.fig_field.x_range.end
