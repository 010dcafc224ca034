"""Headless tests of the "Fit your data" scene: plotted field against a direct exact solve,
escaping of everything derived from an upload, downloads, cancel."""

from __future__ import annotations

import html
import json

import numpy as np
import pytest

from app.controls import Controls
from app.safe import escape_text
from app.scenes import scene_spec
from app.scenes.fit import RASTER, FitScene
from segcore.inflow.graded import graded
from segcore.inflow.homogeneous import homogeneous
from segcore.profiles import parse_profile

EVIL = "<script>alert(1)</script>`code`[link](http://x)$x^2$|*b*_i_"


def _scene(**params):
    s = FitScene(Controls())
    s.param.update(**params)
    s.activate()
    return s


def test_registered():
    spec = scene_spec("fit")
    assert spec.title == "Fit your data" and spec.load() is FitScene


@pytest.mark.parametrize("problem", ["homogeneous", "graded"])
def test_example_fit_field_equals_direct_solution(problem):
    s = _scene(problem=problem, profile="bagnold", family="cubic")
    s.load_example()
    assert s.wait(300)
    assert not s.alert.visible
    res = s.result["fit"]
    p = res.params
    prof = parse_profile("bagnold")
    d = s.src_img.data
    nx, nz = RASTER
    x = np.linspace(0.0, float(d["dw"][0]), nx)
    z = np.linspace(0.0, 1.0, nz)
    if problem == "homogeneous":
        sol = homogeneous(p["phi0"], p["Sr"], gamma=p["gamma"])
    else:
        sol = graded(p["psiA"], p["Sr"], gamma=p["gamma"])
    direct = sol.phi_xz(x[None, :], z[:, None], prof)
    np.testing.assert_allclose(np.asarray(d["image"][0]), direct, atol=1e-12)
    assert float(d["dw"][0]) == pytest.approx(1.05 * s.data.x.max())
    # the data points and the residuals against the same direct solve
    np.testing.assert_array_equal(s.src_pts.data["phi"], s.data.phi)
    resid = s.data.phi - sol.phi_xz(s.data.x, s.data.z, prof)
    np.testing.assert_allclose(s.src_obs.data["res"], resid, atol=1e-12)
    assert len(s.src_prof.data["xs"]) == s.data.stations.size
    assert "γ" in s.table.object and "95 % interval" in s.table.object
    assert "synthetic" in s.data_info.object
    out = json.loads(s._json_file().getvalue())
    assert out["family"] == "cubic" and out["n_data"] == s.data.n
    csv_lines = s._csv_file().getvalue().splitlines()
    assert csv_lines[0] == "x,z,phi,phi_fit,residual" and len(csv_lines) == s.data.n + 1


def test_upload_text_is_escaped():
    s = _scene()
    rows = "\n".join(f"1,{z},0.5" for z in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6))
    assert not s.set_data(f"x,z,phi\n{rows}\n1,0.7,{EVIL}\n".encode(), EVIL + ".csv")
    assert s.alert.visible
    shown = s.alert.object
    for bad in ("<script", "`", "[", "$", "|"):
        assert bad not in shown
    assert "not a number" in shown and escape_text("<script>") in shown  # escaped once
    good = "x,z,phi\n" + "\n".join(f"{x},{z},{z}" for x in (0, 1) for z in (0.1, 0.4, 0.7, 0.9))
    assert s.set_data(good.encode(), EVIL + ".csv")
    for bad in ("<script", "`", "[", "$"):
        assert bad not in s.data_info.object
    assert html.unescape(escape_text("a<b")) == "a<b" and "<" not in escape_text("a<b")


def test_no_data_and_cancel():
    s = _scene()
    with pytest.raises(ValueError, match="no data"):
        s.job()
    s.set_data(b"", "empty.csv")
    assert s.alert.visible and "empty" in s.alert.object
    s.family = "auto"
    s.load_example()
    s.cancel_run()
    assert s.wait(120)
    assert s.result is None and "cancelled" in s.status.object
