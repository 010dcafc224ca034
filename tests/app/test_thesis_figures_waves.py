"""Figs 13 and 16 of part 4 (Gajjar et al. 2016) as drawn by the breaking-wave scene.

References: the captions (x = 0.1888 start line, H_down = 0.1, the critical height
Z*_A = 0.1042 of the lens-tail quoted in §3 of part 4), segcore's own particle paths and
critical heights, and the geometry of the drawn paths.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.controls import Controls
from app.scenes.breaking import FIG16_GAMMAS, BreakingScene
from segcore.waves.breaking import breaking_wave
from segcore.waves.paths import critical_heights, particle_path

FIG16 = "Fig. 16: recirculation times of the three structures (large particles)"


@pytest.fixture(scope="module")
def scene():
    s = BreakingScene(Controls())
    s.activate()
    s.apply_preset(FIG16)
    return s


def test_fig16_has_the_three_structures_in_their_styles(scene):
    assert scene.fig_time_inset.visible
    dashes = {"solid": [], "dashed": [6], "dashdot": [6, 4, 2, 4]}
    rend = {
        r.data_source: r for r in scene.fig16_renderers if r.data_source in scene.fig16_src.values()
    }
    for gam, dash in FIG16_GAMMAS:
        r = rend[scene.fig16_src[gam]]
        assert r.visible and list(r.glyph.line_dash) == dashes[dash]
        d = scene.fig16_src[gam].data
        z, t = np.asarray(d["z"]), np.asarray(d["t"])
        assert z[0] < 0.1 + 2e-4  # the curve reaches down to H_down = 0.1
        assert np.all(np.isfinite(t)) and np.all(t > 0)
        # one point again, straight from segcore (start line x = 0.1888 of the caption)
        sol = breaking_wave(gamma=gam, alpha=0.5, Hup=0.9, Hdown=0.1, Sr=1.0)
        k = len(z) // 2
        ref = particle_path(sol, "large", float(z[k]), 0.1888, n=30).recirculation_time
        assert np.isclose(t[k], ref, rtol=1e-9)


def test_fig16_shows_the_corner_at_Z_A_of_the_lens_tail(scene):
    zc = critical_heights(breaking_wave(gamma=0.9, alpha=0.5, Hup=0.9, Hdown=0.1, Sr=1.0))[
        "Z_A_large"
    ]
    assert abs(zc - 0.1042) < 5e-5  # the value quoted in part 4
    assert np.isclose(scene.fig16_zc.location, zc) and scene.fig16_zc.visible
    d = scene.fig16_inset_src[0.9].data
    z, t = np.asarray(d["z"]), np.asarray(d["t"])
    assert scene.fig_time_inset.x_range.start < zc < scene.fig_time_inset.x_range.end
    below = (z < zc) & (z > zc - 1.5e-4)
    above = (z > zc) & (z < zc + 1.5e-4)
    assert below.sum() >= 3 and above.sum() >= 3
    # steep below Z*_A (those grains also cross the tail), nearly flat above it
    slope_below = (t[below][0] - t[below][-1]) / (z[below][-1] - z[below][0])
    slope_above = abs(t[above][-1] - t[above][0]) / (z[above][-1] - z[above][0])
    assert slope_below > 20 * slope_above
    # the lens-tail's times grow markedly as z_enter → H_down (the inset), the lenses' do not
    rise = {}
    for gam, _ in FIG16_GAMMAS:
        d = scene.fig16_inset_src[gam].data
        z, t = np.asarray(d["z"]), np.asarray(d["t"])
        rise[gam] = t[0] - np.interp(zc, z, t)
    assert rise[0.9] > 1.0
    assert abs(rise[0.35]) < 0.1 and abs(rise[0.65]) < 0.1


def test_the_current_curve_reaches_H_down(scene):
    z = np.asarray(scene.time_src.data["z"])
    assert z[0] < 0.1 + 1e-3


@pytest.mark.parametrize("species", ["large", "small"])
def test_fig13_paths_dashed_small_solid_large_with_arrows(species):
    s = BreakingScene(Controls(gamma=0.65, alpha=0.5, Sr=1.0, profile="linear"))
    s.activate()
    s.species = species
    d = s.path_src.data
    assert d["species"] and set(d["species"]) == {species}
    for dash in d["dash"]:
        assert (len(dash) > 0) == (species == "small")
    a = s.arrow_src[species].data
    assert len(a["x0"]) == len(d["xs"])
    for x0, y0, x1, y1, xs, ys in zip(
        a["x0"], a["y0"], a["x1"], a["y1"], d["xs"], d["ys"], strict=True
    ):
        xs, ys = np.asarray(xs), np.asarray(ys)
        # both ends lie on the path, the head further along it than the tail
        i0 = np.argmin(np.hypot(xs - x0, ys - y0))
        i1 = np.argmin(np.hypot(xs - x1, ys - y1))
        assert i1 >= i0 and np.hypot(x1 - x0, y1 - y0) > 0
        assert np.hypot(xs[i0] - x0, ys[i0] - y0) < 0.05


def test_part4_fig9_time_series_panels():
    from app.scenes.wave_formation import FIG9_TIMES, WaveFormationScene

    s = WaveFormationScene(Controls())
    s.param.update(gamma=0.0, alpha=0.5, Sr=1.0, t_end=2.0, n=16, fig9=True)
    s.activate()
    assert s.wait(120)
    r = s.result
    t = np.asarray(r["history"]["t"])
    assert all(g.visible for g in s.fig9_figs) and len(s.fig9_figs) == len(FIG9_TIMES) + 1
    for v, src, g in zip(FIG9_TIMES, s.fig9_src, s.fig9_figs, strict=False):
        k = int(np.flatnonzero(np.isclose(t, v, atol=1e-9))[0])  # the snapshot at that time
        np.testing.assert_array_equal(src.data["image"][0], r["history"]["phi"][k])
        assert f"t = {v:g}" in g.title.text
    np.testing.assert_array_equal(s.fig9_src[-1].data["image"][0], r["history"]["phi"][-1])
    # (a) the initial monotone interface; the steady panel carries the exact wave's lines
    assert np.all(np.diff(s.fig9_src[0].data["image"][0], axis=0) <= 1e-12)
    assert len(s.src_feat.data["xs"]) > 0
    s.fig9 = False
    assert not any(g.visible for g in s.fig9_figs)
