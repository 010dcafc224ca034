"""CLI: the ``graded`` and ``shearbox`` subcommands, JSON keys, values and exit codes."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from segcore.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize(
    "gamma,structure",
    [("0.35", "convex"), ("0.65", "nonconvex-shock"), ("0.9", "nonconvex-semi-shock")],
)
def test_graded_json_keys_and_structures(capsys, gamma, structure):
    code, out, _ = run(capsys, "graded", "--gamma", gamma, "--psiA", "0.5", "--Sr", "0.5", "--json")
    assert code == 0
    data = json.loads(out)
    for key in ("structure", "xi_B", "xi_C", "xi_F", "phi_F", "points"):
        assert key in data
    assert data["structure"] == structure
    g = float(gamma)
    A = 27 * g**2 / (4 * (-2 * g**3 + 3 * g**2 + 3 * g - 2 + 2 * (g * g - g + 1) ** 1.5))
    assert data["xi_B"] == pytest.approx(0.5 / (0.5 * A), rel=1e-9)  # (6.3)
    assert data["points"]["A"] == [0.0, 0.5]
    assert set(data["points"]) >= {"A", "B", "C", "F"}
    if structure == "nonconvex-semi-shock":
        assert set(data["points"]) >= {"D", "E"}


def test_graded_profile_bagnold(capsys):
    code, out, _ = run(
        capsys,
        "graded",
        "--gamma",
        "0.65",
        "--psiA",
        "0.5",
        "--Sr",
        "0.5",
        "--profile",
        "bagnold",
        "--at-xi",
        "2.0",
        "--n",
        "11",
        "--json",
    )
    assert code == 0
    prof = json.loads(out)["profile"]
    assert set(prof) >= {"xi", "psi", "z", "phi"}
    assert len(prof["psi"]) == len(prof["z"]) == len(prof["phi"]) == 11
    assert prof["psi"] == pytest.approx(np.linspace(0, 1, 11))
    assert prof["z"][5] == pytest.approx(0.676, abs=5e-4)  # ψ = 0.5 ↦ z = 0.676 (fig. 13)
    assert all(0.0 <= v <= 1.0 for v in prof["phi"])
    # mass ∫φ dψ ≈ 1 − ψ_A on the coarse grid (trapezoid, a few cells smeared)
    assert np.trapezoid(prof["phi"], prof["psi"]) == pytest.approx(0.5, abs=0.06)


def test_graded_ratio_estimates_gamma(capsys):
    code, out, _ = run(
        capsys, "graded", "--psiA", "0.374", "--ratio", "1.86", "--normalised", "--json"
    )
    assert code == 0
    data = json.loads(out)
    assert round(data["gamma_estimate"], 2) == 0.46
    code, out, _ = run(capsys, "graded", "--psiA", "0.374", "--ratio", str(0.53 / 0.17), "--json")
    assert round(json.loads(out)["gamma_estimate"], 2) == 0.46


def test_graded_nulls_where_undefined(capsys):
    code, out, _ = run(capsys, "graded", "--gamma", "1", "--psiA", "0.5", "--json")
    data = json.loads(out)
    assert code == 0 and data["xi_F"] is None  # F at infinity (F′(1) = 0)
    code, out, _ = run(capsys, "graded", "--gamma", "0.5", "--psiA", "0", "--json")
    data = json.loads(out)
    assert code == 0 and data["xi_C"] is None  # no large particles at all


def test_graded_readable_summary(capsys):
    code, out, _ = run(capsys, "graded", "--gamma", "0.9", "--psiA", "0.5")
    assert code == 0 and "nonconvex-semi-shock" in out and "xi_F" in out


def test_shearbox_json(capsys):
    code, out, _ = run(
        capsys, "shearbox", "--kappa", "0", "--Phi", "0.25", "--Sr", "0.016", "--json"
    )
    assert code == 0
    data = json.loads(out)
    assert data["t_s"] == pytest.approx((math.sqrt(0.75) + math.sqrt(0.25)) ** 2 / 0.016)
    assert "steady" not in data
    code, out, _ = run(
        capsys,
        "shearbox",
        "--kappa",
        "0.89",
        "--Phi",
        "0.5",
        "--Sr",
        "0.03",
        "--Dr",
        str(0.03 / 29.6),
        "--n",
        "51",
        "--json",
    )
    data = json.loads(out)
    z, phi = np.array(data["steady"]["z"]), np.array(data["steady"]["phi"])
    assert len(z) == len(phi) == 51
    assert z == pytest.approx(np.linspace(0, 1, 51))
    assert np.all(np.diff(phi) <= 0)
    assert np.trapezoid(phi, z) == pytest.approx(0.5, abs=2e-3)


def test_shearbox_kappa_1_is_null(capsys):
    code, out, _ = run(capsys, "shearbox", "--kappa", "1", "--Phi", "0.5", "--json")
    data = json.loads(out)
    assert code == 0 and data["t_s"] is None  # never completes (F′(1) = 0)
    assert data["t_s_infinite"] is True  # told apart from "undefined"


def test_shearbox_kappa_1_Phi_0_is_the_finite_limit(capsys):
    """Φ = 0 at κ = 1: the shock-branch limit 1/(S_r F′(0)) = 16/(27 S_r) (A = 27/16)."""
    code, out, _ = run(capsys, "shearbox", "--kappa", "1", "--Phi", "0", "--Sr", "2", "--json")
    data = json.loads(out)
    assert code == 0 and data["t_s_infinite"] is False
    assert data["t_s"] == pytest.approx(16.0 / 27.0 / 2.0, rel=1e-14)


@pytest.mark.parametrize(
    "argv,word",
    [
        (["graded", "--gamma", "1.5", "--psiA", "0.5"], "gamma"),
        (["graded", "--gamma", "-0.1", "--psiA", "0.5"], "gamma"),
        (["graded", "--gamma", "0.5", "--psiA", "1.2"], "psiA"),
        (["graded", "--gamma", "0.5", "--psiA", "-0.2"], "psiA"),
        (["graded", "--gamma", "0.5", "--psiA", "0.5", "--Sr", "0"], "Sr"),
        (["graded", "--gamma", "0.5", "--psiA", "0.5", "--Sr", "-2"], "Sr"),
        (["graded", "--gamma", "0.5", "--psiA", "0.5", "--at-xi", "1", "--n", "1"], "--n"),
        (["graded", "--gamma", "0.5", "--psiA", "0.5", "--profile", "linear:2"], "alpha"),
        (["graded", "--gamma", "0.5", "--psiA", "0.5", "--profile", "wobbly"], "profile"),
        (["graded", "--psiA", "0.5", "--ratio", "9"], "ratio"),
        (["graded", "--psiA", "0.5"], "gamma"),
        (["shearbox", "--kappa", "1.5", "--Phi", "0.5"], "kappa"),
        (["shearbox", "--kappa", "0.5", "--Phi", "1.5"], "Phi"),
        (["shearbox", "--kappa", "0.5", "--Phi", "0.5", "--Sr", "0"], "Sr"),
        (["shearbox", "--kappa", "0.5", "--Phi", "0.5", "--Dr", "0"], "Dr"),
        (["shearbox", "--kappa", "0.5", "--Phi", "0.5", "--Dr", "-1"], "Dr"),
        (["shearbox", "--kappa", "0.5", "--Phi", "0.5", "--Dr", "0.1", "--n", "1"], "--n"),
    ],
)
def test_bad_input_exit_2_one_line_naming_parameter(capsys, argv, word):
    code, out, err = run(capsys, *argv)
    assert code == 2
    lines = [ln for ln in err.strip().splitlines() if ln]
    assert len(lines) == 1 and word in lines[0], err


def test_console_script_runs_graded():
    r = subprocess.run(
        [sys.executable, "-m", "segcore", "graded", "--gamma", "0.9", "--psiA", "2"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and "psiA" in r.stderr
