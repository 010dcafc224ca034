"""CLI ``segcore homogeneous``: JSON keys, values against part 2 §5, profiles, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from segcore.cli import main


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def run_json(capsys, *argv):
    code, out, err = run(capsys, *argv, "--json")
    assert code == 0, err
    return json.loads(out)


def A_of(gamma):
    res = minimize_scalar(
        lambda p: -p * (1 - p) * (1 - gamma * p),
        bounds=(0, 1),
        method="bounded",
        options={"xatol": 1e-12},
    )
    return 0.25 / -res.fun


@pytest.mark.parametrize(
    "gamma,phi0,structure",
    [
        (0.9, 0.08, "three-shock"),
        (0.9, 0.5, "semi-shock-fan"),
        (0.9, 0.75, "fan"),
        (0.35, 0.5, "three-shock"),
    ],
)
def test_json_keys_and_values(capsys, gamma, phi0, structure):
    d = run_json(capsys, "homogeneous", "--gamma", gamma, "--phi0", phi0, "--Sr", 0.5)
    for key in ("structure", "xi_F", "xi_E", "points"):
        assert key in d
    assert d["structure"] == structure
    A = A_of(gamma)
    pD = (1 - gamma) / gamma if gamma > 0.5 else 2
    want = 1 / (0.5 * A * (1 - gamma * phi0)) if phi0 <= pD else phi0 / (0.5 * A * (1 - gamma))
    assert d["xi_F"] == pytest.approx(want, rel=1e-9)  # (5.14)
    assert d["points"]["A"] == [0.0, 0.0] and d["points"]["B"] == [0.0, 1.0]
    assert d["points"]["F"] == pytest.approx([want, phi0], rel=1e-9)
    if structure == "three-shock":
        assert d["xi_E"] is None and "E" not in d["points"]
    else:
        assert d["xi_E"] > 0 and d["points"]["E"][0] == pytest.approx(d["xi_E"])


def test_profile_three_shock_against_5_2_5_3(capsys):
    g, p0, sr, xi, n = 0.35, 0.4, 0.5, 1.0, 201
    d = run_json(
        capsys, "homogeneous", "--gamma", g, "--phi0", p0, "--Sr", sr, "--at-xi", xi, "--n", n
    )
    prof = d["profile"]
    assert set(prof) >= {"xi", "psi", "z", "phi"} and prof["xi"] == xi
    psi = np.array(prof["psi"])
    assert psi.size == n and np.allclose(psi, np.linspace(0, 1, n))
    np.testing.assert_allclose(prof["z"], psi)  # plug flow: z = ψ
    F0 = A_of(g) * p0 * (1 - p0) * (1 - g * p0)
    lo, hi = sr * F0 / (1 - p0) * xi, 1 - sr * F0 / p0 * xi  # (5.2), (5.3)
    want = np.where(psi < lo, 1.0, np.where(psi > hi, 0.0, p0))
    np.testing.assert_array_equal(np.array(prof["phi"]), want)


def test_bagnold_profile_maps_psi_half_to_0_676(capsys):
    # §6.4: ψ = 1/2 ↦ z = 0.676 on the Bagnold profile
    d = run_json(
        capsys,
        "homogeneous",
        "--gamma",
        0.9,
        "--phi0",
        0.5,
        "--Sr",
        0.5,
        "--profile",
        "bagnold",
        "--at-xi",
        2.0,
        "--n",
        3,
    )
    assert d["profile"]["psi"] == [0.0, 0.5, 1.0]
    assert round(d["profile"]["z"][1], 3) == 0.676
    assert d["profile"]["z"][0] == pytest.approx(0) and d["profile"]["z"][2] == pytest.approx(1)


@pytest.mark.parametrize("spec", ["plug", "bagnold", "linear:0.5", "exponential:3.3", "linear:0"])
def test_profiles_accepted(capsys, spec):
    d = run_json(
        capsys,
        "homogeneous",
        "--gamma",
        0.65,
        "--phi0",
        0.7,
        "--Sr",
        1,
        "--profile",
        spec,
        "--at-xi",
        1.0,
        "--n",
        11,
    )
    z = np.array(d["profile"]["z"])
    assert np.all(np.diff(z) > 0) and z[0] == pytest.approx(0) and z[-1] == pytest.approx(1)
    phi = np.array(d["profile"]["phi"])
    assert np.all((phi >= 0) & (phi <= 1))


@pytest.mark.parametrize(
    "argv",
    [
        ["--gamma", 0.0, "--phi0", 0.5],
        ["--gamma", 0.5, "--phi0", 0.5],
        ["--gamma", 1.0, "--phi0", 0.5],
        ["--gamma", 1.0, "--phi0", 1.0],
        ["--gamma", 1.0, "--phi0", 0.0],
        ["--gamma", 0.9, "--phi0", 0.0],
        ["--gamma", 0.9, "--phi0", 1.0],
        ["--gamma", 0.9, "--phi0", 1 / 9],  # on φ_D
        ["--gamma", 0.9, "--phi0", 1.9 / 2.7],  # on φ_inf
        ["--family", "quadratic", "--phi0", 0.3],
        ["--family", "quartic", "--gamma", 0.9, "--phi0", 0.3],
        ["--family", "tunuguntla", "--r", 3, "--phi0", 0.6],
    ],
)
def test_degenerate_and_other_families_give_valid_json(capsys, argv):
    d = run_json(capsys, "homogeneous", *argv, "--Sr", 0.5, "--at-xi", 1.5, "--n", 7)
    assert d["structure"] in ("three-shock", "semi-shock-fan", "fan")
    phi = np.array(d["profile"]["phi"], dtype=float)
    assert np.all(np.isfinite(phi)) and np.all((phi >= 0) & (phi <= 1))
    for v in d["points"].values():
        assert all(isinstance(c, float) for c in v)


def test_gamma_1_fan_has_no_finite_xi_F(capsys):
    # "as γ → 1, the rarefaction fan becomes infinitely wide" (§5.4)
    d = run_json(capsys, "homogeneous", "--gamma", 1, "--phi0", 0.5, "--Sr", 0.5)
    assert d["xi_F"] is None and "F" not in d["points"] and d["xi_E"] > 0


def test_readable_summary(capsys):
    code, out, _ = run(capsys, "homogeneous", "--gamma", 0.9, "--phi0", 0.5, "--Sr", 0.5)
    assert code == 0 and "semi-shock-fan" in out and "xi_F" in out


@pytest.mark.parametrize(
    "argv,word",
    [
        (["--gamma", 1.5, "--phi0", 0.5], "gamma"),
        (["--gamma", -0.1, "--phi0", 0.5], "gamma"),
        (["--gamma", 0.5, "--phi0", 1.2], "phi0"),
        (["--gamma", 0.5, "--phi0", -0.2], "phi0"),
        (["--gamma", 0.5, "--phi0", 0.5, "--Sr", 0], "Sr"),
        (["--gamma", 0.5, "--phi0", 0.5, "--Sr", -2], "Sr"),
        (["--gamma", 0.5, "--phi0", 0.5, "--profile", "linear:abc"], "profile"),
        (["--gamma", 0.5, "--phi0", 0.5, "--profile", "wobbly"], "profile"),
        (["--gamma", 0.5, "--phi0", 0.5, "--profile", "linear:1.5"], "alpha"),
        (["--gamma", 0.5, "--phi0", 0.5, "--at-xi", 1, "--n", 1], "--n"),
        (["--gamma", 0.5, "--phi0", 0.5, "--at-xi", -1], "at-xi"),
        (["--phi0", 0.5], "gamma"),
        (["--gamma", 0.5, "--phi0", 0.5, "--family", "nope"], "family"),
    ],
)
def test_bad_input_exit_2_one_line(capsys, argv, word):
    code, out, err = run(capsys, "homogeneous", *argv)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and word in lines[0]


def test_module_entry_point_exit_codes():
    ok = subprocess.run(
        [
            sys.executable,
            "-m",
            "segcore",
            "homogeneous",
            "--gamma",
            "0.9",
            "--phi0",
            "0.5",
            "--Sr",
            "0.5",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert ok.returncode == 0 and json.loads(ok.stdout)["structure"] == "semi-shock-fan"
    bad = subprocess.run(
        [sys.executable, "-m", "segcore", "homogeneous", "--gamma", "2", "--phi0", "0.5"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert (
        bad.returncode == 2 and "gamma" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
    )
