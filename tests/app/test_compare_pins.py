"""Pin/compare in the inflow and flux scenes (issue 10 B).

A pin must hold exactly the curves that were plotted when it was made (read back from the
sources, compared with segcore's solution and flux), stay while the sliders move, be
labelled with its parameters, be bounded in number, and go with "Clear pins".
"""

from __future__ import annotations

import numpy as np
import pytest

from app.controls import Controls
from app.scenes.flux import FluxScene
from app.scenes.graded import GradedScene
from app.scenes.homogeneous import HomogeneousScene
from app.theme import MAX_PINS, PIN_STYLE
from segcore.flux import CubicFlux


def _pinned(layer, k):
    d = layer.source.data
    return [
        (np.asarray(x), np.asarray(y), n)
        for x, y, p, n in zip(d["xs"], d["ys"], d["pin"], d["name"], strict=True)
        if p == k
    ]


@pytest.mark.parametrize("scene_cls", [HomogeneousScene, GradedScene])
def test_inflow_pin_keeps_the_earlier_structure(scene_cls):
    c = Controls(gamma=0.9, Sr=0.5, family="cubic")
    s = scene_cls(c)
    s.activate()
    before = s.feat_xi.lines_by_kind()
    shocks = {n: (x, y) for k in s.PIN_KINDS for x, y, n in zip(*before[k].values(), strict=True)}
    sol_before = s._sol
    s.pin()
    setattr(c, s.inflow_param, 0.3)  # move on: the pin stays
    c.gamma = 0.35
    pins = _pinned(s.pins_xi, 0)
    assert {n.split(": ", 1)[1] for *_, n in pins} == set(shocks)
    for x, y, n in pins:
        x0, y0 = shocks[n.split(": ", 1)[1]]
        np.testing.assert_array_equal(x, x0)
        np.testing.assert_array_equal(y, y0)
    # the pinned shocks are the earlier solution's: its feature AF/AB ends where segcore says
    f = next(f for f in sol_before.features if f.kind == "shock")
    x, y, _ = next(p for p in pins if p[2].endswith(f.name))
    assert np.isclose(x[-1], f.xi[-1], rtol=1e-6) and np.isclose(y[-1], f.psi[-1], atol=1e-6)
    label = s.pins_xi.label_source.data["label"]
    assert label == [
        "γ = 0.9, " + ("φ₀" if s.inflow_param == "phi0" else "ψ_A") + " = 0.5, S_r = 0.5"
    ]
    # the scene's own curve is pinned too, and differs from the new current one
    extra = s.pin_layers()[-1]
    assert len(_pinned(extra, 0)) == 1
    assert s.pins_xi.renderer.glyph.line_dash == PIN_STYLE["line_dash"]
    s.clear_pins()
    assert all(len(layer.source.data["xs"]) == 0 for layer in s.pin_layers())
    assert s.pins_xi.label_source.data["label"] == []


def test_flux_pins_hold_the_flux_of_their_gamma_and_are_bounded():
    c = Controls(gamma=0.35, Sr=1.0, family="cubic")
    s = FluxScene(c)
    s.activate()
    s.pin()
    c.gamma = 0.9
    ((phi, F, name),) = _pinned(s.pins["F"], 0)
    np.testing.assert_allclose(F, CubicFlux(0.35).F(phi), rtol=1e-12, atol=1e-15)
    assert not np.allclose(F, np.asarray(s.src_F.data["F"]))  # the current curve moved
    (_, wl, _), (_, ws, _) = _pinned(s.pins["w"], 0)
    assert np.isclose(ws[0], CubicFlux(0.35).dF(0.0))  # |w^s| → S_r F′(0) at φ = 0
    assert s.pins["F"].label_source.data["label"] == ["cubic, γ = 0.35, S_r = 1"]
    for g in np.linspace(0.1, 0.8, 2 * MAX_PINS):
        c.gamma = float(g)
        s.pin()
    assert len(s.pins["F"].pins) == MAX_PINS
    assert len(s.pins["F"].source.data["xs"]) == MAX_PINS
    assert len(set(s.pins["F"].label_source.data["label"])) == MAX_PINS
    s.clear_pins()
    assert len(s.pins["w"].source.data["xs"]) == 0
