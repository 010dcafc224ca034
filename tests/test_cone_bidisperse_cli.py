"""CLI: segcore cone-bidisperse and cone-fingering (values against the API, exit code 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from segcore.cli import main
from segcore.cone.bidisperse import simulate_bidisperse, steady_concentration


def test_cone_bidisperse_json_matches_the_api(capsys):
    argv = ["cone-bidisperse", "--Q", "15", "--t-end", "1.6", "--n", "40", "--alpha", "0.3"]
    assert main([*argv, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    ref = simulate_bidisperse(15e-6, 1.6, n=40, alpha=0.3, dt_out=0.2)
    np.testing.assert_allclose(d["front_r_mm"], ref.r_front * 1e3, rtol=1e-12)
    assert d["phi_steady"] == pytest.approx(steady_concentration(0.7, 0.3))
    # φ̄ is undefined (null) exactly where the API's front cell is dry, equal elsewhere
    dry = np.isnan(ref.phi_front)
    assert [v is None for v in d["phi_front"]] == dry.tolist() and dry[0]
    got = np.array([np.nan if v is None else v for v in d["phi_front"]])
    np.testing.assert_allclose(got[~dry], ref.phi_front[~dry], rtol=1e-12)
    assert d["mass_error_small"] < 1e-13 and d["mass_error_large"] < 1e-13
    assert d["steps"] <= d["steps_estimated"]


@pytest.mark.parametrize(
    ("argv", "name"),
    [(["cone-bidisperse", "--phi0", "1.2"], "phi0"),
     (["cone-bidisperse", "--n", "ten"], "n"),
     (["cone-bidisperse", "--dzeta", "nan"], "dzeta"),
     (["cone-bidisperse", "--t-end", "200", "--n", "4000"], "t_end"),
     (["cone-fingering", "--mode", "0"], "mode"),
     (["cone-fingering", "--t-seed", "-1"], "t-seed"),
     (["cone-fingering", "--window", "60"], "window")],
)  # fmt: skip
def test_bad_options_exit_2_with_one_line(capsys, argv, name):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert name in err and len(err.splitlines()) == 1


def test_cone_fingering_text_output(capsys):
    argv = ["cone-fingering", "--Q", "30", "--n", "30", "--n-theta", "4", "--t-seed", "0.3",
            "--window", "0.2"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "σ =" in out and "fig. 5.11" in out
