"""``segcore solve`` and ``segcore sweep``: JSON contract, tidy tables, refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest

from segcore.cli import main

KEYS = {"runtime_s", "steps", "l1_error", "mass_drift", "min_phi", "max_phi"}


def _json(capsys, argv):
    assert main(argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_solve_homogeneous_json(capsys):
    d = _json(capsys, ["solve", "homogeneous", "--gamma", "0.9", "--phi0", "0.8", "--Sr", "0.5",
                       "--xi", "4", "--n", "100"])  # fmt: skip
    assert KEYS <= set(d) and d["structure"] == "fan"
    assert 0 < d["l1_error"] < 2e-3 and abs(d["mass_drift"]) < 1e-13
    assert d["steps"] > 0 and 0 <= d["min_phi"] <= d["max_phi"] <= 1
    prof = d["profile"]
    assert len(prof["psi"]) == len(prof["phi"]) == len(prof["phi_exact"]) == 100
    # the cell mean of φ is the inflow concentration (mass (3.16)-like invariant of (4.3))
    assert np.mean(prof["phi"]) == pytest.approx(0.8, abs=1e-13)


def test_solve_graded_with_scheme_and_cfl(capsys):
    d = _json(capsys, ["solve", "graded", "--gamma", "0.65", "--psiA", "0.5", "--xi", "1.2",
                       "--n", "80", "--scheme", "hancock-minmod", "--cfl", "1.0"])  # fmt: skip
    assert d["scheme"] == "hancock-minmod" and d["structure"] == "nonconvex-shock"
    assert d["l1_error"] < 5e-3


def test_solve_shearbox_json(capsys):
    d = _json(capsys, ["solve", "shearbox", "--kappa", "0.89", "--Phi", "0.5", "--Sr", "0.03",
                       "--Dr", "0.001", "--t", "50", "--n", "40"])  # fmt: skip
    assert KEYS <= set(d)
    assert d["l1_error"] is None and d["l1_steady"] > 0  # no exact transient with D_r > 0
    assert len(d["profile"]["z"]) == 40
    assert d["profile"]["z"][-1] == pytest.approx(np.sqrt(3) * (1 - 0.5 / 40))
    d0 = _json(capsys, ["solve", "shearbox", "--kappa", "0.89", "--Phi", "0.5", "--Sr", "0.03",
                        "--t", "20", "--n", "40"])  # fmt: skip
    assert d0["l1_error"] is not None and d0["l1_error"] < 0.03  # n = 40, semi-shock


def test_solve_breaking_wave_json(capsys):
    d = _json(capsys, ["solve", "breaking-wave", "--gamma", "0.0", "--alpha", "0.5", "--t", "3",
                       "--n", "12"])  # fmt: skip
    assert KEYS <= set(d) and d["structure"] == "convex-lens"
    f = d["field"]
    assert np.array(f["phi"]).shape == (12, 24) and len(f["x"]) == 24
    assert abs(d["mass_drift"]) < 1e-12


def test_solve_readable_summary(capsys):
    assert main(["solve", "homogeneous", "--gamma", "0.5", "--phi0", "0.3", "--xi", "0.5",
                 "--n", "20"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "L1 error" in out and "steps" in out


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_sweep_tidy_table(tmp_path, capsys, fmt):
    import pandas as pd  # a test dependency (the sweep extra)

    out = tmp_path / f"sweep.{fmt}"
    argv = ["sweep", "homogeneous", "--gamma", "0.9", "--Sr", "0.5", "--xi", "1",
            "--grid", "phi0=0.2,0.8", "--n", "50,100", "--scheme", "godunov,muscl-mc",
            "--out", str(out), "--workers", "1", "--threads"]  # fmt: skip
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "8/8 runs done" in err
    # one progress line per finished run, each ending in a newline
    lines = [ln for ln in err.split("\n") if "runs done" in ln]
    assert [ln.strip() for ln in lines] == [f"sweep: {k}/8 runs done" for k in range(1, 9)]
    assert "\r" not in err and err.endswith("\n")
    df = pd.read_csv(out) if fmt == "csv" else pd.read_parquet(out)
    assert len(df) == 8
    assert {"phi0", "n", "scheme", "l1_error", "runtime_s", "mass_drift"} <= set(df.columns)
    assert df["error"].isna().all()
    assert sorted(df["structure"].unique()) == ["fan", "semi-shock-fan"]
    # finer grids are more accurate, for each (scheme, φ₀)
    for _, g in df.groupby(["scheme", "phi0"]):
        g = g.sort_values("n")
        assert g["l1_error"].iloc[1] < g["l1_error"].iloc[0]


def test_sweep_linspace_grid_and_refusals(tmp_path, capsys):
    from segcore.cli.sweep import parse_values

    assert parse_values("phi0", "0.1:0.9:5") == pytest.approx([0.1, 0.3, 0.5, 0.7, 0.9])
    assert main(["sweep", "graded", "--gamma", "0.5", "--xi", "1", "--grid", "bogus=1",
                 "--out", str(tmp_path / "a.csv")]) == 2  # fmt: skip
    assert "--grid NAME" in capsys.readouterr().err
    assert main(["sweep", "graded", "--gamma", "0.5", "--xi", "1", "--grid", "psiA=a,b",
                 "--out", str(tmp_path / "a.csv")]) == 2  # fmt: skip
    assert "psiA" in capsys.readouterr().err
    assert main(["sweep", "graded", "--gamma", "0.5", "--xi", "1", "--out", "x.txt"]) == 2
    assert "--out" in capsys.readouterr().err


def test_sweep_on_an_existing_scheduler(tmp_path, capsys):
    import pandas as pd  # a test dependency (the sweep extra)
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster:  # fmt: skip
        out = tmp_path / "s.csv"
        argv = ["sweep", "shearbox", "--kappa", "0.89", "--Sr", "0.03", "--Dr", "0.001",
                "--t", "20", "--grid", "Phi=0.25,0.75", "--n", "20", "--out", str(out),
                "--scheduler", cluster.scheduler_address]  # fmt: skip
        assert main(argv) == 0
    df = pd.read_csv(out)
    assert len(df) == 2 and df["error"].isna().all()
    assert (df["mass_drift"].abs() < 1e-12).all() and df["l1_error"].isna().all()


@pytest.mark.parametrize(
    "grid,rng",
    [
        ("phi0=0.2,1.5", "[0, 1]"),
        ("gamma=-0.1", "[0, 1]"),
        ("Sr=0", "[1e-06, 1e+06]"),  # the declared range of S_r (segcore.params)
        ("alpha=1", "[0, 1)"),
        ("r=0.5", "[1, 100]"),
    ],
)
def test_sweep_rejects_out_of_range_grid_values_up_front(tmp_path, capsys, grid, rng):
    # φ₀ ∈ [0, 1] etc. are the physical ranges; nothing is run (no Dask cluster starts)
    out = tmp_path / "bad.csv"
    argv = ["sweep", "homogeneous", "--gamma", "0.9", "--Sr", "0.5", "--xi", "2",
            "--grid", grid, "--n", "50", "--threads", "--workers", "1", "--out", str(out)]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    name = grid.split("=")[0]
    assert len(err) == 1 and f"--grid {name}" in err[0] and rng in err[0]
    assert not out.exists()


def test_solve_Dr_is_passed_to_the_inflow_march(capsys):
    base = ["solve", "homogeneous", "--gamma", "0.9", "--phi0", "0.5", "--Sr", "0.5", "--xi",
            "2", "--n", "100"]  # fmt: skip
    d0 = _json(capsys, base)
    d = _json(capsys, base + ["--Dr", "0.002"])
    assert d["params"]["Dr"] == 0.002 and d["l1_error"] is None
    assert abs(d["mass_drift"]) <= 1e-12
    # remixing changes the profile by far more than the D_r = 0 scheme's own error
    diff = np.abs(np.array(d["profile"]["phi"]) - np.array(d0["profile"]["phi"])).mean()
    assert diff > 3 * d0["l1_error"]
    assert d["l1_exact_Dr0"] == pytest.approx(
        np.abs(np.array(d["profile"]["phi"]) - np.array(d["profile"]["phi_exact"])).mean()
    )


@pytest.mark.parametrize("bad", ["nan", "-0.01"])
def test_solve_bad_Dr_exits_2_naming_Dr(capsys, bad):
    argv = ["solve", "graded", "--gamma", "0.9", "--psiA", "0.5", "--xi", "1", "--n", "20",
            "--Dr", bad]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Dr" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_sweep_workers_are_warmed_and_run_the_compiled_kernels(tmp_path, capsys, monkeypatch):
    import pandas as pd

    from segcore.numerics import kernels, warm

    calls = []
    real = warm.warm
    # thread workers share this process: count the warm-ups their setup hook runs
    monkeypatch.setattr(warm, "warm", lambda: (calls.append(1), real())[1])
    out = tmp_path / "s.csv"
    argv = ["sweep", "graded", "--gamma", "0.9", "--psiA", "0.5", "--xi", "0.5", "--n", "40",
            "--out", str(out), "--workers", "2", "--threads"]  # fmt: skip
    assert main(argv) == 0
    capsys.readouterr()
    assert len(calls) == 2  # the setup hook ran once on each worker
    df = pd.read_csv(out)
    assert list(df["backend"]) == ["numba" if kernels.HAVE_NUMBA else "numpy"]
