"""CLI: segcore cone-fit, cone and cone-sim (JSON keys, values, exit code 2 on bad input)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from segcore.cli import main
from segcore.cone.data import load_fingering_runs


def _json(capsys, argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_cone_fit_keys_and_values(capsys):
    d = _json(capsys, ["cone-fit"])
    runs = load_fingering_runs()
    k, e = np.polyfit(runs.Q_cm3s, runs.r_crit_mm, 1)
    assert d["k_mm_per_cm3s"] == pytest.approx(k)
    assert d["e_mm"] == pytest.approx(e)
    assert d["h_crit_mm"] == pytest.approx(1.08, abs=0.005)
    assert d["h_stop_mm"] == pytest.approx(0.525, abs=5e-4)
    assert d["h_start_mm"] == pytest.approx(1.09, abs=5e-3)
    assert d["fingers_slope_per_cm3s"] == pytest.approx(0.97, abs=0.005)
    assert d["fingers_offset"] == pytest.approx(31.8, abs=0.05)
    assert d["theory_slope_mm_per_cm3s"] > 0


def test_cone_fit_data_option(capsys, tmp_path):
    p = tmp_path / "b.csv"
    p.write_text(
        "run,flux_cm3_per_s,r_crit_mm,r_crit_err_mm,n_fingers\n1,10,100,5,40\n2,20,150,5,50\n3,30,200,5,60\n"
    )
    d = _json(capsys, ["cone-fit", "--data", str(p)])
    assert d["k_mm_per_cm3s"] == pytest.approx(5.0)
    assert d["e_mm"] == pytest.approx(50.0)


def test_cone_steady_keys(capsys):
    d = _json(capsys, ["cone", "--Q", "15", "--r", "100", "200"])
    h = np.array(d["h_mm"])
    u = np.array(d["u_mm_s"])
    assert h.size == 2 and u.size == 2 and len(d["Fr"]) == 2
    # (5.58): r ū h = Q/2π in mm³/s
    np.testing.assert_allclose(np.array([100, 200]) * h * u, 15e3 / (2 * np.pi), rtol=1e-12)
    assert h[0] / h[1] == pytest.approx(2**0.4)
    # (5.63) with h_crit
    hc = d["h_crit_mm"] * 1e-3
    assert d["r_crit_mm"] * 1e-3 == pytest.approx(
        15e-6 / (2 * np.pi * d["U0_SI"] * hc**2.5), rel=1e-12
    )


def test_cone_sim_keys(capsys):
    d = _json(capsys, ["cone-sim", "--Q", "20", "--t", "2", "--n", "60"])
    for key in ("front_r_mm", "t_s", "r_thin_mm", "mass_error", "runtime_s"):
        assert key in d
    assert len(d["front_r_mm"]) == len(d["t_s"])
    assert d["t_s"][-1] == pytest.approx(2.0)
    assert d["mass_error"] < 1e-12
    assert np.all(np.diff(d["front_r_mm"]) >= 0)


@pytest.mark.parametrize(
    ("argv", "word"),
    [
        (["cone", "--Q", "0"], "Q"),
        (["cone", "--Q", "-3"], "Q"),
        (["cone", "--Q", "10", "--zeta", "35"], "zeta"),
        (["cone", "--Q", "10", "--zeta", "20"], "zeta"),
        (["cone", "--Q", "10", "--L", "-0.5"], "L"),
        (["cone", "--Q", "10", "--r", "-10"], "r"),
        (["cone", "--Q", "10", "--h-crit", "-1"], "h-crit"),
        (["cone-sim", "--Q", "-1", "--t", "1"], "Q"),
        (["cone-sim", "--Q", "10", "--t", "-1"], "t"),
        (["cone-sim", "--Q", "10", "--t", "1", "--r0", "-5"], "r0"),
        (["cone-sim", "--Q", "10", "--t", "1", "--n", "3"], "n"),
        (["cone-fit", "--data", "/nonexistent/file.csv"], "data"),
    ],
)
def test_bad_input_exit_2(capsys, argv, word):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert word in err and "error" in err


def test_metric_option(capsys):
    d = _json(capsys, ["cone-fit", "--metric", "cone"])
    from segcore.cone.material import table_a_material

    m = table_a_material()
    k = d["k_mm_per_cm3s"] * 1e3
    assert d["h_crit_mm"] * 1e-3 == pytest.approx(
        (2 * np.pi * k * m.U0 * np.cos(m.zeta)) ** -0.4, rel=1e-12
    )
    assert d["metric"] == "cone"
    # argparse's own choice check: main returns its exit code 2 (it never raises SystemExit)
    assert main(["cone", "--Q", "10", "--metric", "flat"]) == 2
    assert "metric" in capsys.readouterr().err
