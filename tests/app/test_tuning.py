"""The version-specific tuning (app/tuning.py) applies only where it was tested, and says so."""

from __future__ import annotations

import logging
import re
import tomllib
from pathlib import Path

import panel as pn
import pytest

from app import tuning

ROOT = Path(__file__).resolve().parents[2]


def test_installed_versions_are_inside_the_tested_range():
    """An upgrade past the tested versions fails here instead of silently losing the tuning."""
    for package in tuning.TESTED:
        assert tuning.tuning_applies(package), package


def test_pyproject_upper_bounds_match_the_tested_range():
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    app = " ".join(deps["optional-dependencies"]["app"])
    for package, (low, high) in tuning.TESTED.items():
        m = re.search(rf"{package}>=([\d.]+),<([\d.]+)", app)
        assert m, package
        assert tuple(int(v) for v in m.group(1).split(".")[:2]) == low
        assert tuple(int(v) for v in m.group(2).split(".")[:2]) == high


def test_outside_the_range_the_tuning_is_skipped_with_one_log_line(monkeypatch, caplog):
    monkeypatch.setitem(tuning.TESTED, "bokeh", ((0, 1), (0, 2)))
    monkeypatch.setattr(tuning, "_reported", set())
    caplog.set_level(logging.WARNING, logger="app.tuning")

    class Doc:
        def js_on_event(self, *args):  # pragma: no cover - must not be reached
            raise AssertionError("patch installed on an untested Bokeh")

    assert tuning.install_paint_fix(Doc()) is False
    assert tuning.install_paint_fix(Doc()) is False
    lines = [r for r in caplog.records if "outside the tested range" in r.getMessage()]
    assert len(lines) == 1 and "bokeh" in lines[0].getMessage()


def test_paint_fix_can_be_switched_off(monkeypatch):
    monkeypatch.setenv("SEGCORE_EXPLORER_PAINT_FIX", "0")
    assert tuning.install_paint_fix(object()) is False


def test_sliders_are_panel_sliders_with_the_debounce_removed():
    assert issubclass(tuning.LiveSlider, pn.widgets.EditableFloatSlider)
    assert issubclass(tuning.PromptFloatSlider, pn.widgets.FloatSlider)
    assert tuning.PromptFloatSlider._debounce == 0
    assert tuning.LiveSlider._slider_widget is tuning.PromptFloatSlider
    assert issubclass(tuning.PromptIntSlider, pn.widgets.IntSlider)
    assert tuning.PromptIntSlider._debounce == 0 and pn.widgets.IntSlider._debounce > 0


@pytest.mark.parametrize("slug", ["flux", "homogeneous", "graded", "breaking", "cone"])
def test_every_live_slider_is_prompt(slug):
    """No slider that redraws at once waits for Panel's debounce (the inflow scenes'
    "characteristics drawn" did); the cone's simulation sliders feed a background run."""
    from app.shell import Explorer

    scene = Explorer().ensure(slug)
    kinds = (pn.widgets.IntSlider, pn.widgets.FloatSlider, pn.widgets.EditableFloatSlider)
    found = pn.Column(*scene.sidebar()).select(lambda w: isinstance(w, kinds) and bool(w.name))
    live = getattr(scene, "live_sliders", None)
    if live is not None:
        labels = {scene.param[n].label for n in live}
        found = [w for w in found if w.name in labels]
    assert len(found) >= 3

    def browser_side(w):  # an editable slider's browser slider is its _slider_widget
        return w._slider_widget if isinstance(w, pn.widgets.EditableFloatSlider) else type(w)

    waits = [(w.name, browser_side(w).__name__) for w in found if browser_side(w)._debounce]
    assert not waits, waits


def test_outside_the_range_the_sliders_are_panels_own(monkeypatch, caplog):
    """Outside TESTED (Panel), the explorer's sliders are Panel's public ones, logged once."""
    monkeypatch.setitem(tuning.TESTED, "panel", ((0, 1), (0, 2)))
    monkeypatch.setattr(tuning, "_reported", set())
    caplog.set_level(logging.WARNING, logger="app.tuning")
    assert tuning._prompt_slider() is pn.widgets.FloatSlider
    assert tuning._prompt_slider() is pn.widgets.FloatSlider
    monkeypatch.setattr(tuning, "PromptFloatSlider", pn.widgets.FloatSlider)
    assert tuning._live_slider() is pn.widgets.EditableFloatSlider
    lines = [r for r in caplog.records if "outside the tested range" in r.getMessage()]
    assert len(lines) == 1 and "panel" in lines[0].getMessage()


def test_main_edits_no_sys_path():
    src = (ROOT / "app" / "main.py").read_text()
    assert "import sys" not in src and "sys.path.insert" not in src
