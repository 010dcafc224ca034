"""Framing and formatting of the explorer's figures (issue 10 B, H).

The references are outside the code under test: the solution's own domain end (ξ_F of
part 2, (5.4)/(5.13), via segcore), the profile each parameter belongs to ((2.40) part 4 for
α, (6.30) part 2 for β), and IEEE facts (the smallest subnormal 4.94e-324).
"""

from __future__ import annotations

import numpy as np
import pytest
from bokeh.models import Range1d

from app.controls import Controls
from app.figures import FittedRange
from app.scenes.breaking import BreakingScene
from app.scenes.graded import GradedScene
from app.scenes.homogeneous import HomogeneousScene
from app.theme import fmt

FIG_7C = "Fig. 7c structure: γ = 0.9, φ₀ = 0.8 ≥ φ_inf (pure fan)"
FIG_8 = "Fig. 8: phase diagram, γ = 0.9, φ₀ = 0.5"


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (5e-324, "0"),  # the smallest subnormal
        (-1e-13, "0"),  # no negative zero either
        (0.0, "0"),
        (1.2345678, "1.235"),
        (-2.5e-6, "-2.5e-06"),
        (float("inf"), "∞"),
        (float("-inf"), "−∞"),
        (float("nan"), "—"),
        (None, "—"),
    ],
)
def test_fmt_shows_tiny_values_as_zero(value, text):
    assert fmt(value) == text


def test_fitted_range_force_frames_exactly_even_after_a_zoom():
    fr = FittedRange(Range1d(0.0, 14.0), pad=0.0)
    assert not fr.fit(0.0, 9.0)  # inside and large enough: hysteresis keeps 0–14
    assert fr.range.end == 14.0
    fr.range.end = 20.0  # the user zoomed out
    assert not fr.fit(0.0, 9.0)
    assert fr.fit(0.0, 9.0, force=True)  # a preset frames the figure
    assert (fr.range.start, fr.range.end) == (0.0, 9.0)
    assert not fr.zoomed


@pytest.mark.parametrize("scene_cls", [HomogeneousScene, GradedScene])
def test_every_preset_frames_the_xi_axis_on_the_solution(scene_cls):
    s = scene_cls(Controls())
    s.activate()
    labels = list(s.presets)
    # each preset after every other one: the axis never keeps a previous preset's range
    for a, b in zip(labels, labels[1:] + labels[:1], strict=True):
        s.apply_preset(a)
        s.apply_preset(b)
        end = float(s._sol.default_xi_end or s._sol.domain[1])
        for fig in (s.fig_xi, s.fig_xz):
            assert fig.x_range.start == 0.0
            assert end <= fig.x_range.end <= 1.06 * end, (a, b, fig.x_range.end, end)


def test_fig8_after_fig7c_is_framed_on_its_own_solution():
    s = HomogeneousScene(Controls())
    s.activate()
    s.apply_preset(FIG_7C)
    end_7c = s._sol.default_xi_end
    s.apply_preset(FIG_8)
    end_8 = s._sol.default_xi_end
    assert end_8 < 0.7 * end_7c  # the case of the issue: 9 on a 0–14 axis
    assert abs(s.fig_xi.x_range.end - end_8) <= 0.05 * end_8


def test_a_structure_change_refits_the_axis_but_a_small_step_does_not():
    c = Controls(gamma=0.9, phi0=0.5, Sr=0.5, family="cubic")
    s = HomogeneousScene(c)
    s.activate()
    before = s.fig_xi.x_range.end
    c.phi0 = 0.505  # same structure (semi-shock + fan): the axis stays
    assert s._sol.structure == "semi-shock-fan"
    assert s.fig_xi.x_range.end == before
    c.phi0 = 0.08  # three shocks: a new structure is framed on its own
    assert s._sol.structure == "three-shock"
    end = s._sol.default_xi_end
    assert end <= s.fig_xi.x_range.end <= 1.06 * end


@pytest.mark.parametrize("scene_cls", [HomogeneousScene, GradedScene, BreakingScene])
@pytest.mark.parametrize(
    ("profile", "alpha_on", "beta_on"),
    [("linear", True, False), ("exponential", False, True), ("bagnold", False, False)],
)
def test_alpha_and_beta_are_enabled_only_for_their_profile(scene_cls, profile, alpha_on, beta_on):
    c = Controls()
    s = scene_cls(c)
    s.sidebar()
    c.profile = profile
    w = s.profile_widgets
    assert w["alpha"].disabled is (not alpha_on)
    assert w["beta"].disabled is (not beta_on)
    assert np.isfinite(c.alpha) and np.isfinite(c.beta)


def test_errata_notes_where_values_differ_from_the_thesis():
    from app.scenes.cone import ConeScene
    from app.theme import ERRATA_URL

    g = GradedScene(Controls())
    g.activate()
    g.apply_preset("§6.3: ratio 1.86 (normalised), exponential β = 3.3, ψ_A = 0.3475")
    text = g.estimate_md.object
    assert "0.3475" in text and "0.374" in text and ERRATA_URL in text
    g.controls.psiA = 0.5  # no erratum involved: no note
    assert ERRATA_URL not in g.estimate_md.object
    c = ConeScene(Controls())
    c.activate()
    assert ERRATA_URL in c.summary.object and "1.10 mm" in c.summary.object


def test_one_phi_colour_map_and_a_colour_bar_on_every_field():
    from bokeh.models import ColorBar, GlyphRenderer, Image

    from app.scenes import SCENES
    from app.theme import PHI_PALETTE

    n = 0
    for spec in SCENES:
        scene = spec.load()(Controls())
        for fig in scene.figures:
            images = [
                r
                for r in fig.renderers
                if isinstance(r, GlyphRenderer) and isinstance(r.glyph, Image)
            ]
            for r in images:
                assert list(r.glyph.color_mapper.palette) == PHI_PALETTE, (
                    spec.slug,
                    fig.title.text,
                )
                n += 1
    assert n >= 6
    h = HomogeneousScene(Controls())
    assert any(isinstance(a, ColorBar) for a in h.fig_xi.right)  # the (ξ, ψ) plot too


@pytest.mark.parametrize("slug", ["flux", "homogeneous", "graded", "breaking", "cone", "shearbox"])
def test_axis_labels_are_typeset_and_carry_units(slug):
    from app.scenes import scene_spec

    scene = scene_spec(slug).load()(Controls())
    n = 0
    for fig in scene.figures:
        for ax in (*fig.xaxis, *fig.yaxis):
            if not ax.visible:
                continue
            label = str(ax.axis_label)
            assert "$$" in label or label == "fingers (count)", (slug, label)
            # a unit or a scale: "(mm)", "(dimensionless)", "z/h (height / box height)", …
            assert label.rstrip().endswith(")"), (slug, label)
            n += 1
    assert n >= 2 * len(scene.figures) - 1


def test_fitted_range_room_on_a_forced_fit_and_one_sided_headroom():
    r = Range1d(0.0, 1.0)
    f = FittedRange(r, pad=0.0, headroom=(0.0, 0.5))
    assert f.fit(0.0, 2.0, force=True) and (r.start, r.end) == (0.0, 2.0)  # as in the paper
    assert f.fit(0.0, 2.0, force=True, room=True) and (r.start, r.end) == (0.0, 3.0)
    assert not f.fit(0.0, 2.9)  # the room above takes the growth: unchanged
    assert f.fit(0.0, 4.0) and (r.start, r.end) == (0.0, 6.0)  # a refit leaves it too


def _ranges(scene):
    out = {}
    for i, fig in enumerate(scene.figures):
        for axis in ("x_range", "y_range"):
            rng = getattr(fig, axis)
            if hasattr(rng, "start") and hasattr(rng, "end"):
                out[(i, axis)] = (rng.start, rng.end)
    return out


@pytest.mark.parametrize(
    ("scene_cls", "name"),
    [
        (HomogeneousScene, "gamma"),
        (HomogeneousScene, "phi0"),
        (HomogeneousScene, "Sr"),
        (GradedScene, "gamma"),
        (GradedScene, "psiA"),
        (GradedScene, "Sr"),
        (BreakingScene, "gamma"),
        (BreakingScene, "Sr"),
    ],
)
def test_a_slider_step_after_a_load_leaves_every_axis_alone(scene_cls, name):
    """A load frames the figures with room: one slider step either way moves no axis (a
    moved axis repaints the whole figure, not only its live curves)."""
    c = Controls()
    s = scene_cls(c)
    s.activate()
    loaded = _ranges(s)
    step = float(c.param[name].step)
    v0 = float(getattr(c, name))
    for v in (v0 + step, v0, v0 - step, v0):
        setattr(c, name, round(v, 6))
        assert _ranges(s) == loaded, (name, v)


@pytest.mark.parametrize("scene_cls", [HomogeneousScene, GradedScene])
def test_a_load_frames_the_xi_axis_with_room_and_a_preset_tightly(scene_cls):
    from app.scenes.inflow_common import XI_FRAME, XI_HEADROOM

    s = scene_cls(Controls())
    s.activate()
    end = float(s._sol.default_xi_end or s._sol.domain[1])
    assert s.fig_xi.x_range.end == pytest.approx(end * XI_HEADROOM, rel=1e-3)
    s.apply_preset(next(iter(s.presets)))
    end = float(s._sol.default_xi_end or s._sol.domain[1])
    assert s.fig_xi.x_range.end == pytest.approx(end * XI_FRAME, rel=1e-3)
