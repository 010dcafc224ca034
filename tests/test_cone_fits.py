"""Fits of Tables B and C against independent least squares and the thesis's numbers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from segcore.cone.data import load_channel_widths, load_fingering_runs
from segcore.cone.fits import cone_fit, linear_fit

RUNS = load_fingering_runs()


def test_tables_shipped_intact():
    assert len(RUNS) == 33
    assert len(load_channel_widths()) == 12
    assert RUNS.run[0] == 26 and RUNS.Q_cm3s[-1] == pytest.approx(34.83)


def test_r_crit_fit_erratum_1():
    fit = cone_fit()
    k, e = np.polyfit(RUNS.Q_cm3s, RUNS.r_crit_mm, 1)
    assert fit.r_crit.slope == pytest.approx(k, rel=1e-12)
    assert fit.r_crit.offset == pytest.approx(e, rel=1e-12)
    assert fit.r_crit.slope == pytest.approx(5.485, abs=5e-4)  # erratum 1
    assert fit.r_crit.offset == pytest.approx(86.0, abs=0.05)
    assert fit.h_crit * 1e3 == pytest.approx(1.08, abs=0.005)
    lo, hi = fit.h_crit_ci
    assert lo < fit.h_crit < hi


def test_confidence_intervals_match_scipy():
    lr = stats.linregress(RUNS.Q_cm3s, RUNS.r_crit_mm)
    f = linear_fit(RUNS.Q_cm3s, RUNS.r_crit_mm)
    t = stats.t.ppf(0.975, len(RUNS) - 2)
    assert f.slope_se == pytest.approx(lr.stderr, rel=1e-10)
    assert f.offset_se == pytest.approx(lr.intercept_stderr, rel=1e-10)
    assert f.slope_ci[1] - f.slope == pytest.approx(t * lr.stderr, rel=1e-10)
    assert f.r2 == pytest.approx(lr.rvalue**2, rel=1e-10)
    lo, hi = f.band(np.array([RUNS.Q_cm3s.mean()]))
    assert (hi - lo)[0] / 2 == pytest.approx(t * f._s / np.sqrt(f.n), rel=1e-12)


def test_fingers_fit_matches_thesis():
    fit = cone_fit()
    a, b = np.polyfit(RUNS.Q_cm3s, RUNS.n_fingers, 1)
    assert fit.fingers.slope == pytest.approx(a, rel=1e-12)
    # §5.1.4: gradient 9.7×10⁵ m⁻³ s = 0.97 per (cm³/s), offset +31.8
    assert fit.fingers.slope == pytest.approx(0.97, abs=0.005)
    assert fit.fingers.offset == pytest.approx(31.8, abs=0.05)


def test_theory_slope_beside_k():
    fit = cone_fit()
    d = fit.to_dict()
    # the steady-theory slope with h_start lies inside the 95% interval of the fitted k
    lo, hi = d["k_ci_mm_per_cm3s"]
    assert lo < d["theory_slope_mm_per_cm3s"] < hi
    assert d["theory_slope_mm_per_cm3s"] == pytest.approx(5.3, abs=0.05)
    # but the fitted offset e is far from the theory's zero
    assert d["e_ci_mm"][0] > 50


def test_table_c_width_statistics():
    w = load_channel_widths()
    fit = cone_fit()
    ws = fit.widths
    assert ws.weighted_mean == pytest.approx(np.average(w.mean_width_mm, weights=w.n_channels))
    assert ws.weighted_mean == pytest.approx(18.0, abs=0.5)  # "a constant value ~ 18 mm"
    lo, hi = ws.width_vs_Q.slope_ci
    assert lo < 0 < hi  # no detectable trend with Q
    # pooled s.d. exceeds the smallest within-run spread and is below the largest plus spread
    assert w.std_width_mm.min() < ws.pooled_std < w.std_width_mm.max() + w.mean_width_mm.std()


def test_fit_from_directory_and_bad_path(tmp_path):
    import shutil

    from segcore.cone.data import data_path

    for name in ("runs", "widths", "parameters"):
        shutil.copy(data_path(name), tmp_path)
    assert cone_fit(tmp_path).r_crit.slope == pytest.approx(cone_fit().r_crit.slope)
    with pytest.raises(ValueError, match="data"):
        cone_fit(tmp_path / "missing.csv")


def test_linear_fit_validation():
    with pytest.raises(ValueError):
        linear_fit(np.ones(5), np.arange(5.0))
    with pytest.raises(ValueError):
        linear_fit(np.arange(2.0), np.arange(2.0))
