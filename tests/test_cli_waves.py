"""The ``segcore breaking-wave`` and ``segcore paths`` subcommands (JSON keys, exit codes)."""

from __future__ import annotations

import json
import math

import pytest

from segcore.cli import main

WAVE = ["--alpha", "0.5", "--Hup", "0.9", "--Hdown", "0.1", "--Sr", "1"]


def run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.mark.parametrize(
    "g,structure", [(0.35, "convex-lens"), (0.65, "nonconvex-lens"), (0.9, "lens-tail")]
)
def test_breaking_wave_json(capsys, g, structure):
    rc, out, _ = run(capsys, ["breaking-wave", "--gamma", str(g), *WAVE, "--json"])
    assert rc == 0
    d = json.loads(out)
    for k in (
        "structure",
        "u_wave",
        "psi_R",
        "z_R",
        "lens_length",
        "wave_length",
        "points",
        "points_xz",
    ):
        assert k in d
    assert d["structure"] == structure
    assert d["u_wave"] == pytest.approx(1.0)  # (2.41)
    assert d["psi_R"] == pytest.approx(-0.1)  # (2.43)
    assert d["z_R"] == pytest.approx(0.5)
    letters = "ABCD" if structure != "lens-tail" else "ABCDEFG"
    assert set(d["points"]) == set(letters) == set(d["points_xz"])
    for k, (xi, _psi) in d["points"].items():
        assert d["points_xz"][k][0] == pytest.approx(0.8 * xi)
    if structure != "lens-tail":
        assert d["lens_length"] == pytest.approx(0.5 * 0.8**2)
        assert d["wave_length"] == pytest.approx(d["lens_length"])
    else:
        assert d["wave_length"] > 1.5 * d["lens_length"]
        assert d["wave_length"] == pytest.approx(d["points_xz"]["C"][0] - d["points_xz"]["F"][0])


def test_breaking_wave_profile_at_x(capsys):
    rc, out, _ = run(
        capsys, ["breaking-wave", "--gamma", "0.9", *WAVE, "--at-x", "0.0", "--n", "21", "--json"]
    )
    assert rc == 0
    prof = json.loads(out)["profile"]
    assert prof["x"] == 0.0 and len(prof["z"]) == len(prof["phi"]) == 21
    assert prof["z"][0] == 0.0 and prof["z"][-1] == 1.0
    assert prof["phi"][0] == 1.0 and prof["phi"][-1] == 0.0  # pure phases outside
    assert all(0.0 <= v <= 1.0 for v in prof["phi"])


def test_breaking_wave_other_profile_and_text(capsys):
    rc, out, _ = run(capsys, ["breaking-wave", "--gamma", "1", "--profile", "bagnold", "--json"])
    assert rc == 0
    d = json.loads(out)
    assert d["structure"] == "lens-tail" and d["wave_length"] is None  # unbounded tail at γ = 1
    assert d["wave_length_infinite"] is True
    assert d["points"]["F"][0] is None and d["points_xz"]["F"][0] is None
    rc, out, _ = run(capsys, ["breaking-wave", "--gamma", "0.35", *WAVE])
    assert rc == 0 and "convex-lens" in out
    rc, out, _ = run(capsys, ["breaking-wave", "--gamma", "1", *WAVE])
    assert rc == 0 and "infinite wave length" in out and "F: (xi, psi) = (-inf" in out


def test_breaking_wave_finite_length_flag(capsys):
    rc, out, _ = run(capsys, ["breaking-wave", "--gamma", "0.999", *WAVE, "--json"])
    d = json.loads(out)
    assert rc == 0 and d["wave_length_infinite"] is False
    # ξ_F ∝ 1/F′(1) ∝ 1/(1 − γ): the wave length diverges as γ → 1⁻
    rc, out, _ = run(capsys, ["breaking-wave", "--gamma", "0.9999", *WAVE, "--json"])
    d2 = json.loads(out)
    assert d2["wave_length"] / d["wave_length"] == pytest.approx(10.0, rel=2e-3)


def test_paths_small_at_gamma_one(capsys):
    """The audit's command: exit 0, finite default start line, exit height 1 − z (same ψ)."""
    base = ["paths", "--gamma", "1", *WAVE, "--species", "small", "--z-enter", "0.7", "--json"]
    rc, out, _ = run(capsys, base)
    assert rc == 0
    d = json.loads(out)
    assert math.isfinite(d["x_start"]) and d["x_start"] < 0.0  # upstream of the lens centre
    assert d["paths"][0]["z_exit"] == pytest.approx(0.3, abs=1e-8)
    assert all(v is not None for v in d["critical_heights"].values())
    rc, out, _ = run(capsys, [*base, "--x-start", "-0.44"])
    assert rc == 0
    p = json.loads(out)["paths"][0]
    assert p["regions"] == ["tail", "lens", "tail"] and p["z_exit"] == pytest.approx(0.3, abs=1e-8)
    assert p["x"][0] == pytest.approx(-0.44) and p["x"][-1] == pytest.approx(-0.44)
    assert math.isfinite(p["recirculation_time"])


def test_paths_json(capsys):
    rc, out, _ = run(
        capsys,
        [
            "paths",
            "--gamma",
            "0.9",
            *WAVE,
            "--species",
            "large",
            "--z-enter",
            "0.102",
            "0.3",
            "--x-start",
            "0.1888",
            "--json",
        ],
    )
    assert rc == 0
    d = json.loads(out)
    assert len(d["paths"]) == 2
    p0, p1 = d["paths"]
    for p in d["paths"]:
        for k in ("z_enter", "z_exit", "recirculation_time", "regions", "x", "z"):
            assert k in p
        assert len(p["x"]) == len(p["z"]) > 10
        assert p["x"][0] == pytest.approx(0.1888) and p["x"][-1] == pytest.approx(0.1888)
        assert math.isfinite(p["recirculation_time"]) and p["recirculation_time"] > 0
        assert p["z_exit"] == pytest.approx(1.0 - p["z_enter"], abs=1e-8)  # same ψ, mirror height
    assert p0["regions"] == ["lens", "tail", "lens"] and p1["regions"] == ["lens"]
    assert d["critical_heights"]["Z_A_large"] == pytest.approx(0.1042, abs=5e-5)


def test_paths_small_default_start(capsys):
    rc, out, _ = run(
        capsys, ["paths", "--gamma", "0.35", *WAVE, "--species", "small", "--z-enter", "0.7"]
    )
    assert rc == 0 and "z_exit = 0.3" in out


@pytest.mark.parametrize(
    "argv,word",
    [
        (["breaking-wave", "--gamma", "0.5", *WAVE[:2], "--Hup", "0.2", "--Hdown", "0.4"], "Hdown"),
        (["breaking-wave", "--gamma", "0.5", "--alpha", "0.5", "--Hup", "1.5"], "Hup"),
        (["breaking-wave", "--gamma", "0.5", "--alpha", "0.5", "--Hdown", "-0.2"], "Hdown"),
        (["breaking-wave", "--gamma", "0.5", "--alpha", "1.0"], "alpha"),
        (["breaking-wave", "--gamma", "2", "--alpha", "0.5"], "gamma"),
        (["breaking-wave", "--alpha", "0.5"], "gamma"),
        (["breaking-wave", "--gamma", "0.5"], "alpha"),
        (["breaking-wave", "--gamma", "0.5", "--alpha", "0.5", "--Sr", "0"], "Sr"),
        (["breaking-wave", "--gamma", "0.5", "--alpha", "0.5", "--at-x", "0", "--n", "1"], "--n"),
        (["breaking-wave", "--gamma", "0.5", "--profile", "plug"], "profile"),
        (["breaking-wave", "--gamma", "0.5", "--alpha", "0.5", "--profile", "bagnold"], "alpha"),
        (
            [
                "paths",
                "--gamma",
                "0.9",
                "--alpha",
                "0.3",
                "--profile",
                "linear:0.5",
                "--species",
                "large",
                "--z-enter",
                "0.3",
            ],
            "alpha",
        ),
        (
            [
                "paths",
                "--gamma",
                "1",
                *WAVE,
                "--species",
                "small",
                "--z-enter",
                "0.7",
                "--x-start=-inf",
            ],
            "x_start",
        ),
        (["paths", "--gamma", "0.9", *WAVE, "--species", "large", "--z-enter", "0.6"], "z_enter"),
        (["paths", "--gamma", "0.9", *WAVE, "--species", "small", "--z-enter", "0.3"], "z_enter"),
        (["paths", "--gamma", "0.9", *WAVE, "--species", "small", "--z-enter", "0.95"], "z_enter"),
        (
            [
                "paths",
                "--gamma",
                "0.9",
                *WAVE,
                "--species",
                "small",
                "--z-enter",
                "0.7",
                "--x-start",
                "0",
            ],
            "x_start",
        ),
    ],
)
def test_bad_input_exit_2(capsys, argv, word):
    rc, out, err = run(capsys, argv)
    assert rc == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and word in lines[0]
