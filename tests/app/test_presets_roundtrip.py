"""Every preset of every scene round-trips through the URL (issue 10 A).

For each preset: apply it as a visitor does (the preset selector), read the widget values
and every plotted ``ColumnDataSource``, then build a fresh :class:`~app.shell.Explorer` from
the resulting URL query and assert the same widget values and the same plotted data.  The
preset's own values are also checked to be the ones the visible scene uses (a scene's own
``Sr`` is not the global one).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from bokeh.models import ColumnDataSource

from app.controls import URL_PARAMETERS
from app.scenes import SCENES
from app.shell import Explorer
from app.urlstate import preset_ids

CASES = [
    pytest.param(spec.slug, label, id=f"{spec.slug}:{pid}")
    for spec in SCENES
    for pid, label in preset_ids(spec.load().presets).items()
]


#: Small resolutions for the background solvers (the presets set physics, not resolution),
#: so every round trip stays fast; they travel in the link like any other value.
CHEAP = {
    "wave-formation": "&wave-formation.n=16&wave-formation.t_end=2",
    "shearbox": "&shearbox.n=20&shearbox.t_end=20",
    "solver-lab": "&solver-lab.n=50",
}


def _settle(scene: Any) -> None:
    if hasattr(scene, "wait"):
        assert scene.wait(120), "the background run did not finish"


def _widgets(ex: Explorer, slug: str) -> dict[str, Any]:
    scene = ex.scenes[slug]
    out = {n: getattr(ex.controls, n) for n in URL_PARAMETERS}
    out.update({f"{slug}.{n}": getattr(scene, n) for n in scene.url_parameters})
    out["preset"] = scene.preset.value
    return out


def _plotted(scene: Any) -> list[dict[str, Any]]:
    out = []
    for fig in scene.figures:
        # select() has no fixed order: sort a figure's sources by their content
        datas = [
            {k: src.data[k] for k in sorted(src.data)} for src in fig.select(type=ColumnDataSource)
        ]
        out.extend(sorted(datas, key=lambda d: (tuple(d), str(d))))
    return out


def _assert_same_data(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> None:
    assert len(a) == len(b)
    for da, db in zip(a, b, strict=True):
        assert list(da) == list(db)
        for k in da:
            va, vb = da[k], db[k]
            if len(va) and isinstance(va[0], str):
                assert list(va) == list(vb), k
                continue
            try:
                xa = np.asarray(va, dtype=float)
                xb = np.asarray(vb, dtype=float)
            except (TypeError, ValueError):  # ragged lines: compare one by one
                assert len(va) == len(vb), k
                for ra, rb in zip(va, vb, strict=True):
                    np.testing.assert_array_equal(np.asarray(ra), np.asarray(rb), err_msg=k)
                continue
            np.testing.assert_array_equal(xa, xb, err_msg=k)


@pytest.mark.parametrize(("slug", "label"), CASES)
def test_preset_link_reopens_the_same_state(slug, label):
    ex = Explorer(query=f"?scene={slug}{CHEAP.get(slug, '')}")
    assert not ex.url_alert.visible, ex.url_alert.object
    scene = ex.scenes[slug]
    _settle(scene)
    scene.preset.value = label  # as chosen in the selector
    _settle(scene)
    assert not scene.alert.visible, scene.alert.object
    # the preset set what the visible scene uses: its own names on the scene
    ctrl, own = scene.split_preset(dict(scene.presets[label]))
    for name, value in own.items():
        assert getattr(scene, name) == pytest.approx(value, abs=0), name
    for name, value in ctrl.items():
        assert getattr(ex.controls, name) == pytest.approx(value, abs=0), name
    query = ex.url.search
    assert "preset=" in query
    before_w, before_d = _widgets(ex, slug), _plotted(scene)

    fresh = Explorer(query=query)
    assert fresh.scene == slug and not fresh.url_alert.visible, fresh.url_alert.object
    again = fresh.scenes[slug]
    _settle(again)
    assert not again.alert.visible, again.alert.object
    assert _widgets(fresh, slug) == before_w
    _assert_same_data(_plotted(again), before_d)
    assert fresh.url.search == query  # and the reopened page writes the same link


def test_scene_own_sr_is_not_the_global_one():
    """The shear box's S_r = 0.03 of fig. 5(c) stays 0.03 whatever the global S_r is."""
    ex = Explorer(query="?scene=shearbox&Sr=1.5")
    sb = ex.scenes["shearbox"]
    assert ex.controls.Sr == 1.5 and sb.Sr == 0.03
    label = next(k for k in sb.presets if k.startswith("Fig. 5(c)"))
    sb.preset.value = label
    assert sb.Sr == 0.03 and ex.controls.Sr == 1.5
    assert "shearbox.Sr=0.03" in ex.url.search and "&Sr=1.5" in ex.url.search


def test_url_values_are_rounded_to_the_step():
    ex = Explorer(query="?scene=flux")
    ex.controls.Sr = 1.6100000000000003  # float noise of slider arithmetic
    assert "Sr=1.61&" in ex.url.search + "&"
    probe = ex.scenes["flux"].probe = 0.72873456  # off the 0.005 grid: kept exactly
    assert f"flux.probe={probe!r}" in ex.url.search
