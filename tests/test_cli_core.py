"""CLI: flux and map subcommands, JSON keys and exit codes."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from segcore.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_flux_json_keys(capsys):
    code, out, _ = run(capsys, "flux", "--gamma", "0.9", "--json")
    data = json.loads(out)
    assert code == 0
    for key in ["gamma", "A", "phi_max", "phi_inf", "phi_crit", "phi_D", "convex"]:
        assert key in data
    assert data["phi_D"] == pytest.approx(1 / 9)
    assert data["convex"] is False


def test_flux_convex_has_nulls(capsys):
    code, out, _ = run(capsys, "flux", "--gamma", "0.3", "--json")
    data = json.loads(out)
    assert data["phi_inf"] is None and data["phi_crit"] is None and data["convex"] is True


@pytest.mark.parametrize(
    "argv,word",
    [
        (["flux", "--gamma", "2"], "gamma"),
        (["flux", "--family", "nope", "--gamma", "0.5"], "family"),
        (["map", "--profile", "linear:1.5", "--z", "0.5"], "alpha"),
        (["map", "--profile", "bagnold", "--z", "1.5"], "--z"),
    ],
)
def test_bad_input_exit_2(capsys, argv, word):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert word in err and len(err.strip().splitlines()) == 1


def test_map_bagnold(capsys):
    code, out, _ = run(capsys, "map", "--profile", "bagnold", "--psi", "0.5", "--json")
    assert round(json.loads(out)["z"][0], 3) == 0.676


def test_python_m_segcore():
    r = subprocess.run(
        [sys.executable, "-m", "segcore", "flux", "--gamma", "0.5", "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert json.loads(r.stdout)["phi_inf"] == pytest.approx(1.0)


def test_flux_wrong_parameter_names_the_family_parameter_and_range(capsys):
    # Tunuguntla et al.'s flux is parametrised by the size ratio r, TunuguntlaFlux accepts
    # r in [1, 100]; the message names it and the range, and the range is the one enforced
    code, _, err = run(capsys, "flux", "--family", "tunuguntla", "--gamma", "0.5")
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "--r in [1, 100]" in err and "--gamma" in err
    assert run(capsys, "flux", "--family", "tunuguntla", "--r", "1")[0] == 0
    assert run(capsys, "flux", "--family", "tunuguntla", "--r", "100")[0] == 0
    assert run(capsys, "flux", "--family", "tunuguntla", "--r", "0.999")[0] == 2
    assert run(capsys, "flux", "--family", "tunuguntla", "--r", "100.001")[0] == 2
    code, _, err = run(capsys, "flux", "--family", "cubic", "--gamma", "0.5", "--r", "2")
    assert code == 2 and "--gamma in [0, 1]" in err
