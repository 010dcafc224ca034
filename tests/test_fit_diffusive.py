"""segcore.fit with D_r: recovery of a known remixing number from an independent march.

The synthetic diffusive fields are the same PDE, φ_ξ − S_r F(φ)_ψ = D_r φ_ψψ (part 2 (4.3)
with the remixing of part 3 (3.2)), marched here on 600 cells with the third-order
Runge–Kutta van Leer scheme — not the MUSCL–Hancock march the fit evaluates (128 cells here,
for speed; 256 by default); the D_r = 0 data are the exact solution.  Tolerances reflect the
fit model's discretisation error (noise-free: D_r 3.6 % low, γ 0.004 high at 128 cells,
docs/fit.md).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from segcore.cli import main
from segcore.fit import fit
from segcore.fit.data import FitData
from segcore.fit.diffusive import march_budget
from segcore.fit.diffusive_model import DiffusiveFitResult
from segcore.fit.synthetic import add_noise
from segcore.flux import make_flux
from segcore.inflow.homogeneous import homogeneous
from segcore.numerics import inflow_cells, march_xi
from segcore.profiles import parse_profile

Z = np.linspace(0.025, 0.975, 20)
STATIONS = np.array([0.5, 1.0, 2.0, 3.0])
TRUTH = {"gamma": 0.9, "phi0": 0.6, "Sr": 1.0, "Dr": 0.02}
PROFILE = "bagnold"
#: The example data sets shipped with segcore.
DATA = Path(__file__).resolve().parents[1] / "segcore" / "data"


def fine_march(truth: dict[str, float], n: int = 600) -> FitData:
    """φ at (station, z) from a fine RK3 van Leer march of homogeneous inflow (§5)."""
    psi_c = (np.arange(n) + 0.5) / n
    psi = parse_profile(PROFILE).psi(Z)
    flux = make_flux("cubic", gamma=truth["gamma"])
    phi, here, rows = inflow_cells("homogeneous", truth["phi0"], n), 0.0, []
    for xi in STATIONS:
        phi = march_xi(flux, truth["Sr"], phi, xi - here, "muscl-vanleer-rk3", Dr=truth["Dr"]).phi
        here = xi
        rows.append(np.interp(psi, psi_c, phi))
    phi_all = np.clip(np.concatenate(rows), 0.0, 1.0)
    return FitData(np.repeat(STATIONS, Z.size), np.tile(Z, STATIONS.size), phi_all, "fine march")


@pytest.fixture(scope="module")
def clean() -> FitData:
    return fine_march(TRUTH)


def test_recovers_dr_from_noise_free_fine_march(clean):
    res = fit("homogeneous", clean, PROFILE, Dr="fit", n_boot=0, n_cells=128)
    assert isinstance(res, DiffusiveFitResult) and not res.Dr_fixed
    p = res.params
    assert abs(p["Dr"] - 0.02) < 0.002, p
    assert abs(p["gamma"] - 0.9) < 0.02 and abs(p["phi0"] - 0.6) < 0.005, p
    assert abs(p["Sr"] - 1.0) < 0.02, p
    # far better than the best exact (D_r = 0) fit, which cannot make the mixed layers
    assert res.residual_rms < 0.002 < 0.02 < res.start["residual_rms"]
    assert all(ci is None for ci in res.ci95.values())
    np.testing.assert_allclose(res.predict(clean.x, clean.z), clean.phi, atol=0.01)


def test_noisy_profile_intervals_contain_truth(clean):
    data = add_noise(clean, 0.02, np.random.default_rng(0))
    res = fit("homogeneous", data, PROFILE, Dr="fit", n_boot=1, n_cells=128)
    for k, v in TRUTH.items():
        lo, hi = res.ci95[k]
        assert lo <= res.params[k] <= hi, (k, lo, res.params[k], hi)
        assert lo <= v <= hi, (k, lo, v, hi)
    lo, hi = res.ci95["Dr"]
    assert 0.01 < lo and hi < 0.03  # D_r detected, and resolved
    assert 0.015 < res.residual_rms < 0.025  # the noise level
    out = res.to_dict()
    assert out["Dr"]["ci95"] == [lo, hi] and out["interval"] == "profile likelihood"
    assert 0 < out["n_marches"] <= march_budget(4, free_dr=True, intervals=True)


def test_dr_near_zero_on_exact_data():
    """Data of the exact D_r = 0 solution (5.12): the fitted D_r is ≈ 0, its interval from 0."""
    st = np.array([0.5, 1.5])
    z = np.linspace(0.04, 0.96, 12)
    x, zz = np.repeat(st, z.size), np.tile(z, st.size)
    sol = homogeneous(0.6, 1.0, gamma=0.9)
    data = FitData(x, zz, sol.phi_xz(x, zz, parse_profile(PROFILE)), "exact")
    res = fit("homogeneous", data, PROFILE, Dr="fit", n_boot=1, n_cells=64, n_grid=5)
    lo, hi = res.ci95["Dr"]
    assert res.params["Dr"] < 2e-4 and lo < 1e-5 and hi < 2e-3, res.ci95
    assert abs(res.params["gamma"] - 0.9) < 0.05 and abs(res.params["Sr"] - 1.0) < 0.05


def test_fixed_dr_fits_the_others(clean, tmp_path, capsys):
    path = tmp_path / "d.csv"
    path.write_text(clean.to_csv())
    code = main(["fit", "homogeneous", "--data", str(path), "--profile", PROFILE, "--Dr", "0.02",
                 "--boot", "0", "--grid", "5", "--json"])  # fmt: skip
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["Dr"] == {"value": 0.02, "ci95": None} and out["Dr_fixed"] is True
    assert abs(out["gamma"]["value"] - 0.9) < 0.02 and abs(out["phi0"]["value"] - 0.6) < 0.005
    assert abs(out["Sr"]["value"] - 1.0) < 0.02 and out["residual_rms"] < 0.002
    assert out["n_marches"] > 0 and out["scheme"] == "hancock-minmod"
    assert main(["fit", "homogeneous", "--data", str(path), "--profile", PROFILE, "--Dr", "0.02",
                 "--boot", "0", "--grid", "5"]) == 0  # fmt: skip
    text = capsys.readouterr().out
    assert "D_r  = 0.02   (fixed)" in text and "no intervals" in text and "marches" in text


def test_cli_dr_fit_json(capsys):
    argv = ["fit", "graded", "--data", f"{DATA}/fit_example_graded.csv", "--profile", "bagnold",
            "--Dr", "fit", "--boot", "0", "--grid", "3", "--json"]  # fmt: skip
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["Dr"]) == {"value", "ci95"} and out["Dr"]["value"] >= 0.0
    assert out["Dr"]["ci95"] is None and out["Dr_fixed"] is False and out["n_cells"] == 256
    assert set(out["start"]["params"]) == {"gamma", "psiA", "Sr"}
    # the data are of D_r = 0 (the exact solution, FV at 400 cells): no D_r to speak of
    assert out["Dr"]["value"] < 1e-3


@pytest.mark.parametrize("bad", ["abc", -1.0, float("nan"), float("inf"), 1e4, True, "", [0.1]])
def test_bad_dr_is_refused(clean, bad):
    with pytest.raises(ValueError, match="Dr"):
        fit("homogeneous", clean, PROFILE, Dr=bad)


def test_dr_with_auto_family_or_over_budget_is_refused(clean):
    with pytest.raises(ValueError, match="Dr.*auto"):
        fit("homogeneous", clean, PROFILE, "auto", Dr="fit")
    # the Tunuguntla flux marches on the numpy operators, with r up to 100: over the limit
    with pytest.raises(ValueError, match="Dr: the diffusive fit .* over the limit"):
        fit("homogeneous", clean, PROFILE, "tunuguntla", Dr="fit", n_grid=3)
    with pytest.raises(ValueError, match="n_cells"):
        fit("homogeneous", clean, PROFILE, Dr="fit", n_cells=3)


@pytest.mark.parametrize("bad", ["nan", "-1", "fitt", "1e308", ""])
def test_cli_bad_dr_exits_2(clean, tmp_path, capsys, bad):
    path = tmp_path / "d.csv"
    path.write_text(clean.to_csv())
    assert main(["fit", "homogeneous", "--data", str(path), "--Dr", bad, "--boot", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Dr" in err[0]


def test_progress_reaches_the_marches_and_cancels(clean):
    """Progress is reported through the marches too (the D_r = 0 stage has at most 261 nodes at
    ``n_grid=3``, so the 400th report is a march), and ``False`` cancels the fit."""
    from segcore.fit import FitCancelled

    seen: list[float] = []

    def progress(frac: float) -> bool:
        seen.append(frac)
        return len(seen) < 400

    with pytest.raises(FitCancelled):
        fit("homogeneous", clean, PROFILE, Dr="fit", n_cells=32, n_grid=3, progress=progress)
    assert len(seen) == 400 and all(0 < f < 1 for f in seen) and seen == sorted(seen)
