"""segcore.fit: recovery of known parameters from finite-volume data (an independent route).

The synthetic fields come from the finite-volume ξ-march (:mod:`segcore.fit.synthetic`), not
from the exact solutions the fit evaluates; tolerances reflect the FV error at 400 cells.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from segcore.cli import main
from segcore.fit import FitCancelled, budget, fit
from segcore.fit.model import Model
from segcore.fit.synthetic import add_noise, fv_data
from segcore.inflow.graded import graded
from segcore.inflow.homogeneous import homogeneous
from segcore.profiles import parse_profile

Z = np.linspace(0.025, 0.975, 20)
#: problem → (truth, stations, profile)
CASES = {
    "homogeneous": ({"gamma": 0.9, "phi0": 0.6, "Sr": 1.0}, [0.5, 1.0, 2.0, 3.0], "bagnold"),
    "graded": ({"gamma": 0.8, "psiA": 0.4, "Sr": 1.0}, [0.4, 0.8, 1.6, 2.4], "bagnold"),
}
#: absolute tolerance per parameter on noise-free FV data (S_r relative)
TOL = {"gamma": 0.02, "phi0": 0.01, "psiA": 0.01, "Sr": 0.03}


@pytest.fixture(scope="module")
def clean():
    return {p: fv_data(p, t, "cubic", st, Z, prof, 400) for p, (t, st, prof) in CASES.items()}


@pytest.mark.parametrize("problem", list(CASES))
def test_sr_scaling_matches_direct_solve(problem):
    """The model's φ(S_r ξ, ψ; 1) equals a direct solve at S_r (invariance of (4.3))."""
    prof = parse_profile("bagnold")
    model = Model(problem, "cubic", prof, x_max=4.0)
    x = np.linspace(0.0, 4.0, 41)[:, None]
    z = np.linspace(0.0, 1.0, 33)[None, :]
    for sr in (0.3, 2.5):
        params = {"gamma": 0.7, model.inflow.name: 0.45, "Sr": sr}
        make = homogeneous if problem == "homogeneous" else graded
        direct = make(0.45, sr, gamma=0.7).phi_xz(x, z, prof)
        np.testing.assert_allclose(model.predict(params, x, z), direct, atol=1e-12)


@pytest.mark.parametrize("problem", list(CASES))
def test_recovers_truth_from_noise_free_fv(clean, problem):
    truth, _, prof = CASES[problem]
    data = clean[problem]
    res = fit(problem, data, prof, "cubic", n_boot=0)
    for k, v in truth.items():
        tol = TOL[k] * (v if k == "Sr" else 1.0)
        assert abs(res.params[k] - v) < tol, (k, res.params[k], v)
    # the search found a minimum at least as deep as the truth's residual
    truth_rms = np.sqrt(np.mean((res.model.predict(truth, data.x, data.z) - data.phi) ** 2))
    assert res.residual_rms <= truth_rms + 1e-12 and res.residual_rms < 0.005
    assert all(ci is None for ci in res.ci95.values())


@pytest.mark.parametrize("problem", list(CASES))
def test_noisy_ci_contains_truth(clean, problem):
    truth, _, prof = CASES[problem]
    data = add_noise(clean[problem], 0.03, np.random.default_rng(7))
    res = fit(problem, data, prof, "cubic", n_boot=40, seed=1)
    for k, v in truth.items():
        lo, hi = res.ci95[k]
        assert lo <= res.params[k] <= hi
        assert lo <= v <= hi, (k, lo, v, hi)
        assert hi - lo < (0.2 if k != "Sr" else 0.3)  # informative, not the whole range
    assert 0.01 < res.residual_rms < 0.04
    assert res.n_solves <= budget(3, 7)


def test_crossings_of_a_parabola_are_exact():
    """On an excess c (t − t₀)² the √excess interpolation gives t₀ ± √(thr/c) exactly; a dip
    under the threshold beyond a bump is inside the hull; a hull at the end is flagged."""
    from segcore.fit.profile import _crossings

    t = np.linspace(-1.0, 1.0, 11)
    c, t0, thr = 40.0, 0.03, 3.9
    lo, hi, edge = _crossings(t, c * (t - t0) ** 2, thr, 5)
    assert lo == pytest.approx(t0 - np.sqrt(thr / c), abs=1e-12)
    assert hi == pytest.approx(t0 + np.sqrt(thr / c), abs=1e-12) and not edge
    bumpy = c * (t - t0) ** 2
    bumpy[6] = 10 * thr  # a jump up, then back under the threshold at t[7]
    bumpy[7] = 0.5 * thr
    lo2, hi2, _ = _crossings(t, bumpy, thr, 5)
    assert lo2 == pytest.approx(lo, abs=1e-12) and hi2 > t[7]
    _, _, edge = _crossings(t, 0.1 * (t - t0) ** 2, thr, 5)
    assert edge


def test_profile_of_sr_matches_a_direct_minimisation():
    """The lattice profile RSS of S_r (quadratic flux: ψ_A and S_r) against a direct
    minimisation over ψ_A (a dense scan refined by Brent's method) at every eighth profiled
    S_r: never lower, and within a quarter σ² wherever the direct profile is within twice the
    interval's threshold (the only values the interval depends on; far out, a lattice around
    the covariance's regression line can miss a bending valley, which only overstates an
    excess that is already too large)."""
    from scipy import optimize, stats

    from segcore.fit import estimate as E
    from segcore.fit import profile as P

    prof = parse_profile("bagnold")
    truth = {"psiA": 0.4, "Sr": 1.0}
    data = add_noise(fv_data("graded", truth, "quadratic", [0.4, 1.2], Z, "bagnold", 400),
                     0.03, np.random.default_rng(5))  # fmt: skip
    model = Model("graded", "quadratic", prof, x_max=1.2)
    x, psi, y = data.x, prof.psi(data.z), data.phi
    counter = E.Counter(10**6)
    u0, rss0 = E.fit_point(model, x, psi, y, 7, counter)
    u_hat, rss, boot = E.bootstrap(model, x, psi, y, u0, rss0, 40, np.random.default_rng(0),
                                   counter)  # fmt: skip
    t, p = P.profile_rss(model, x, psi, y, u_hat, np.cov(boot.T), 1, P.PROF_HALF, counter)
    sigma2 = rss / (x.size - 2)
    thr = sigma2 * stats.f.ppf(0.95, 1, x.size - 2)

    def rss_at(a: float, log_sr: float) -> float:
        r = model.predict_u(np.array([a, log_sr]), x, psi) - y
        return float(r @ r)

    checked = 0
    for i in range(0, t.size, 8):
        scan = np.linspace(u_hat[0] - 0.04, u_hat[0] + 0.04, 101)
        f = [rss_at(a, t[i]) for a in scan]
        j = int(np.argmin(f))
        br = optimize.minimize_scalar(rss_at, args=(t[i],), method="bounded",
                                      bounds=(scan[max(j - 1, 0)], scan[min(j + 1, 100)]))  # fmt: skip
        direct = min(f[j], float(br.fun))
        assert p[i] >= direct - 1e-12
        if direct - rss <= 2 * thr:
            checked += 1
            assert p[i] <= direct + 0.25 * sigma2, (i, p[i], direct, sigma2)
    assert checked >= 5


@pytest.mark.slow  # four families, the quartic through its numerical fallbacks
def test_auto_picks_generating_family_cli(clean, tmp_path, capsys):
    """Clear data from the cubic: ``--family auto`` fits every family and picks the cubic."""
    path = tmp_path / "h.csv"
    path.write_text(clean["homogeneous"].to_csv())
    code = main(["fit", "homogeneous", "--data", str(path), "--profile", "bagnold",
                 "--family", "auto", "--boot", "10", "--grid", "5", "--json"])  # fmt: skip
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["family"] == "cubic"
    fams = {c["family"]: c for c in out["candidates"]}
    assert set(fams) == {"quadratic", "cubic", "quartic", "tunuguntla"}
    assert fams["quadratic"]["n_params"] == 2 and "gamma" not in fams["quadratic"]["params"]
    best = fams["cubic"]["aic"]
    assert all(best < c["aic"] - 10 for f, c in fams.items() if f != "cubic")
    for key in ("gamma", "phi0", "Sr"):
        v = out[key]
        assert v["ci95"][0] <= v["value"] <= v["ci95"][1]
    assert abs(out["gamma"]["value"] - 0.9) < 0.02
    assert out["n_data"] == clean["homogeneous"].n
    assert out["aic"] == pytest.approx(best)


def test_quadratic_fit_has_no_gamma(clean, capsys, tmp_path):
    path = tmp_path / "g.csv"
    path.write_text(clean["graded"].to_csv())
    code = main(["fit", "graded", "--data", str(path), "--family", "quadratic", "--boot", "5",
                 "--grid", "4", "--json"])  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["gamma"] is None and out["family"] == "quadratic"
    assert set(out) >= {"psiA", "Sr", "residual_rms", "aic", "n_data"}


def test_text_output_and_cancel(clean, tmp_path, capsys):
    path = tmp_path / "h.csv"
    path.write_text(clean["homogeneous"].to_csv())
    assert main(["fit", "homogeneous", "--data", str(path), "--profile", "bagnold",
                 "--boot", "4", "--grid", "3"]) == 0  # fmt: skip
    text = capsys.readouterr().out
    assert "γ" in text and "95 % CI" in text and "AIC" in text
    seen = []

    def progress(frac):
        seen.append(frac)
        return len(seen) < 5

    with pytest.raises(FitCancelled):
        fit("homogeneous", clean["homogeneous"], "bagnold", n_boot=4, progress=progress)
    assert len(seen) == 5 and all(0 < f <= 1 for f in seen)


def test_principal_axes_lattice_nodes_are_exact_solves():
    """Every node of the principal-axes lattice is φ at u = û + L w (the map of its refits),
    and a checked refit is never worse, by its exact RSS, than the lattice's best node."""
    from segcore.fit import estimate as E

    prof = parse_profile("bagnold")
    model = Model("graded", "cubic", prof, x_max=2.4)
    x = np.repeat([0.4, 1.6], 12)
    z = np.tile(np.linspace(0.05, 0.95, 12), 2)
    psi = prof.psi(z)
    u0 = model.to_internal({"gamma": 0.8, "psiA": 0.4, "Sr": 1.0})
    cov = np.array([[4e-4, -1e-4, 1e-4], [-1e-4, 6e-5, -2e-5], [1e-4, -2e-5, 8e-5]])
    counter = E.Counter(10**6)
    lat = E.whitened_lattice(model, x, psi, u0, cov, 2.0, counter)
    assert counter.done == E.BOOT_NODES**2 and lat.pred.shape == (81, E.WHITE_SR, x.size)
    np.testing.assert_allclose(lat.basis @ lat.basis.T, cov, rtol=0, atol=1e-6)
    assert np.allclose(np.triu(lat.basis, 1), 0.0)  # solved coordinates ignore w_Sr
    for a, b in [(0, 0), (8, 3), (4, 8)]:
        for m in (0, 60, 120):
            w = np.array([lat.axes[0][a], lat.axes[1][b], lat.axes[2][m]])
            u = lat.to_u(w)
            np.testing.assert_allclose(
                lat.pred[a * 9 + b, m], model.predict_u(u, x, psi), atol=1e-12
            )
    rng = np.random.default_rng(3)
    ys = np.clip(model.predict_u(u0, x, psi) + 0.03 * rng.standard_normal((20, x.size)), 0, 1)
    refits, _ = E._checked_refits(model, x, psi, lat, ys, counter)
    node_best = lat.rss(ys).reshape(20, -1).min(axis=1)
    got = np.array(
        [((model.predict_u(u, x, psi) - y) ** 2).sum() for u, y in zip(refits, ys, strict=True)]
    )
    assert np.all(got <= node_best + 1e-12)
