"""Results for the cone's open questions (part 5 of Gajjar's thesis, §5.3.3 and §5.5).

1. Fingering onset, per run of Table B: the measured r_crit and finger count against
   * the steady theory's radius where h = h_start, (5.63);
   * the axisymmetric simulation's radius where the layer first stays below h_start;
   * the growth rate σ of the seeded azimuthal mode m = (measured finger count), seeded when
     the simulated front reaches the measured r_crit; the computed onset is that radius only
     if σ > 0 there;
   * the fig. 5.11 fit 0.970 Q + 31.8 of the finger count.
2. The mode number dependence of σ at the measured r_crit for four runs spanning Table B (the
   computed "finger count" would be the fastest-growing m).
3. The bidisperse front (5.84)–(5.85): front position and φ̄ at the front and at the gate
   over time, with the monodisperse front for comparison.

Run: ``python benchmarks/bench_cone_open.py [--quick]``; writes
``benchmarks/results/cone_open_questions.md`` (and prints it).  With ``--resolution`` it
writes ``benchmarks/results/cone_open_resolution.md`` instead: σ of m = 4, 8, 44 for run 48,
seeded thick and thin, on the scan's grid and on a finer one.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

from segcore.cone.bidisperse import simulate_bidisperse, steady_concentration  # noqa: E402
from segcore.cone.data import load_fingering_runs  # noqa: E402
from segcore.cone.fingering import fingers_fit, seeded_growth  # noqa: E402
from segcore.cone.simulation import ConeSimConfig, simulate  # noqa: E402
from segcore.cone.steady import SteadyCone  # noqa: E402

OUT = Path(__file__).resolve().parent / "results" / "cone_open_questions.md"
N_1D, N_2D, N_THETA, WINDOW = 100, 50, 4, 0.5
MODES = (4, 8, 16, 32, 44, 64)
MODE_RUNS = (26, 38, 50, 48)


def _time_at(res, r: float) -> float | None:
    """First snapshot time at which the simulated front reaches r (linear in between)."""
    rf, t = res.r_front, res.t
    i = np.nonzero(rf >= r)[0]
    if i.size == 0 or i[0] == 0:
        return None
    k = int(i[0])
    return float(t[k - 1] + (t[k] - t[k - 1]) * (r - rf[k - 1]) / (rf[k] - rf[k - 1]))


def _seed(Q: float, t: float, mode: int):
    cfg = ConeSimConfig(Q=Q, t_end=1.0, n=N_2D, R=0.45)
    return seeded_growth(cfg, t, window=WINDOW, mode=mode, n_theta=N_THETA)


def fingering_table(quick: bool) -> tuple[list[str], dict[int, tuple[float, float]]]:
    runs = load_fingering_runs()
    idx = range(0, len(runs.run), 8) if quick else range(len(runs.run))
    rows = [
        "| run | Q (cm³/s) | r_crit measured (mm) | steady r(h_start) (mm) | simulated "
        "r(h < h_start) (mm) | h_f at r_crit (mm) | σ of m = fingers at r_crit (1/s) | "
        "computed onset | fingers measured | fit 0.970Q + 31.8 | computed fingers |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    seeds: dict[int, tuple[float, float]] = {}
    for i in idx:
        run, Q = int(runs.run[i]), float(runs.Q_cm3s[i])
        rc, err, nf = float(runs.r_crit_mm[i]), float(runs.r_crit_err_mm[i]), int(runs.n_fingers[i])
        res = simulate(Q * 1e-6, 20.0, n=N_1D, dt_out=0.25, R=0.45)
        steady = SteadyCone(Q * 1e-6).r_crit() * 1e3
        thin = "—" if res.r_thin is None else f"{res.r_thin * 1e3:.1f}"
        t = _time_at(res, rc * 1e-3)
        if t is None:
            rows.append(f"| {run} | {Q:.2f} | {rc:.1f} ± {err:.0f} | {steady:.1f} | {thin} | "
                        f"front never reaches r_crit | — | — | {nf} | {fingers_fit(Q):.1f} | — |")  # fmt: skip
            continue
        seeds[run] = (Q * 1e-6, t)
        s = _seed(Q * 1e-6, t, nf)
        onset = f"{s.r_front * 1e3:.1f} mm" if s.growth_volume > 0 else "none (σ < 0)"
        count = "—" if s.growth_volume > 0 else "none"
        rows.append(
            f"| {run} | {Q:.2f} | {rc:.1f} ± {err:.0f} | {steady:.1f} | {thin} | "
            f"{s.h_front * 1e3:.3f} | {s.growth_volume:.2f} | {onset} | {nf} | "
            f"{fingers_fit(Q):.1f} | {count} |"
        )
        print(rows[-1], flush=True)
    return rows, seeds


def mode_table(seeds: dict[int, tuple[float, float]], quick: bool) -> list[str]:
    modes = (8, 44) if quick else MODES
    rows = [
        "| run | Q (cm³/s) | " + " | ".join(f"σ(m = {m})" for m in modes) + " | fastest m |",
        "|---|---|" + "---|" * (len(modes) + 1),
    ]
    for run in MODE_RUNS:
        if run not in seeds:
            continue
        Q, t = seeds[run]
        sig = [_seed(Q, t, m).growth_volume for m in modes]
        best = modes[int(np.argmax(sig))]
        rows.append(f"| {run} | {Q * 1e6:.2f} | " + " | ".join(f"{s:.2f}" for s in sig)
                    + f" | {best} (σ {'> 0' if max(sig) > 0 else '< 0'}) |")  # fmt: skip
        print(rows[-1], flush=True)
    return rows


def bidisperse_table(quick: bool) -> list[str]:
    Q, T = 15e-6, (6.0 if quick else 20.0)
    n = 100 if quick else 200
    bi = simulate_bidisperse(Q, T, n=n, phi0=0.7, alpha=0.0, dzeta_deg=2.0, dt_out=1.0)
    mono = simulate(Q, T, n=n, dt_out=1.0)
    rows = [
        f"Q = 15 cm³/s, φ₀ = 0.7 (the §5.5 mixture), α = 0, Δζ = 2°, {n} cells; steady "
        f"w(φ̄) = φ₀ gives φ̄ = {steady_concentration(0.7, 0.0):.4f} behind the front. Phase mass "
        f"errors {bi.mass_error_small:.1e} (small), {bi.mass_error_large:.1e} (large); "
        f"{bi.steps} steps (estimated ≤ {bi.work[1]}), {bi.runtime_s:.1f} s.",
        "",
        "| t (s) | front, mixture (mm) | front, monodisperse (mm) | φ̄ at the front | "
        "φ̄ at the gate | large-rich zone: r where φ̄ < φ̄_gate/2 (mm) | tan ζ₁ front / gate |",
        "|---|---|---|---|---|---|---|",
    ]
    for k in range(1, bi.t.size):
        ph = bi.phi[k]
        low = np.nonzero(np.isfinite(ph) & (ph < 0.5 * bi.phi_source[k]) & (bi.h[k] > 5e-5))[0]
        zone = f"{bi.r[low[0]] * 1e3:.1f}–{bi.r_front[k] * 1e3:.1f}" if low.size else "—"
        rows.append(
            f"| {bi.t[k]:.0f} | {bi.r_front[k] * 1e3:.1f} | {mono.r_front[k] * 1e3:.1f} | "
            f"{bi.phi_front[k]:.3f} | {bi.phi_source[k]:.4f} | {zone} | "
            f"{bi.mu_front[k]:.4f} / {bi.mu_source[k]:.4f} |"
        )
    return rows


def resolution_table() -> list[str]:
    """Run 48 (Q = 34.67 cm³/s): σ of long and short modes, thick and thin, on a finer grid."""
    Q = 34.67e-6
    res = simulate(Q, 20.0, n=N_1D, dt_out=0.25, R=0.45)
    t_rc = _time_at(res, 0.259)
    rows = [
        "| m | seed time (s) | front (mm) | h_f (mm) | grid (radial × θ per wavelength) | "
        "window (s) | σ frontal volume (1/s) | σ front radius (1/s) | amplitude at the end |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for mode in (4, 8, 44):
        for t in (0.5, t_rc):
            for n, nth in ((N_2D, N_THETA), (100, 8)):
                cfg = ConeSimConfig(Q=Q, t_end=1.0, n=n, R=0.45)
                s = seeded_growth(cfg, t, window=1.0, mode=mode, n_theta=nth)
                rows.append(
                    f"| {mode} | {t:.2f} | {s.r_front * 1e3:.1f} | {s.h_front * 1e3:.3f} | "
                    f"{n} × {nth} | 1.0 | {s.growth_volume:.3f} | {s.growth_front:.3f} | "
                    f"{s.amp_volume[-1]:.4f} (seed 0.05) |"
                )
                print(rows[-1], flush=True)
    return rows


def main_resolution() -> None:
    """``--resolution``: write ``cone_open_resolution.md`` only."""
    t0 = time.perf_counter()
    rows = resolution_table()
    text = "\n".join(
        [
            "# Fingering test: resolution check (run 48 of Table B)",
            "",
            f"Written by `benchmarks/bench_cone_open.py --resolution` in "
            f"{time.perf_counter() - t0:.0f} s. Seeds at 0.5 s (front thicker than h_start) "
            "and when the front reaches the measured r_crit = 259 mm (thinner).",
            "",
            *rows,
            "",
        ]
    )
    (OUT.parent / "cone_open_resolution.md").write_text(text)
    print(text)


def main() -> None:
    if "--resolution" in sys.argv:
        main_resolution()
        return
    quick = "--quick" in sys.argv
    t0 = time.perf_counter()
    fing, seeds = fingering_table(quick)
    modes = mode_table(seeds, quick)
    bid = bidisperse_table(quick)
    text = "\n".join(
        [
            "# The cone's open questions: computed results",
            "",
            "Written by `benchmarks/bench_cone_open.py`"
            + (" (--quick: a subset)" if quick else "")
            + f" in {time.perf_counter() - t0:.0f} s. Gajjar's thesis, part 5; see docs/cone.md.",
            "",
            "## 1. Fingering onset per run of Table B",
            "",
            f"Axisymmetric runs: {N_1D} cells, R = 450 mm. Seeded runs: the (r, θ) solver on one "
            f"wavelength (wedge 2π/m, {N_THETA} θ-cells, {N_2D} radial cells), seeded with "
            f"1 + 0.05 cos when the front reaches the measured r_crit, followed {WINDOW} s; σ is "
            "the growth rate of the mode in the frontal volume (40 mm behind the front), h_f the "
            "axisymmetric layer's largest thickness there.",
            "",
            *fing,
            "",
            "## 2. Growth rate against the mode number at the measured r_crit",
            "",
            *modes,
            "",
            "## 3. Bidisperse front, (5.84)–(5.85)",
            "",
            *bid,
            "",
        ]
    )
    OUT.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
