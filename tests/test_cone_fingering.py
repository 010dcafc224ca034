"""Fingering onset on a cone (§5.3.3): seeded azimuthal modes in the (r, θ) model."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

from segcore.cone.data import load_fingering_runs
from segcore.cone.fingering import (
    MAX_WORK_2D,
    FingeringJob,
    SeedRun,
    fingers_fit,
    mode_amplitude,
    onset_radius,
    seeded_growth,
)
from segcore.cone.simulation import ConeSimConfig


@lru_cache(maxsize=4)
def _seed(Q_cm3s: float, t_seed: float, mode: int = 44) -> SeedRun:
    cfg = ConeSimConfig(Q=Q_cm3s * 1e-6, t_end=1.0, n=40, R=0.25)
    return seeded_growth(cfg, t_seed, window=0.3, mode=mode, amp=0.05, n_theta=4, n_out=3)


def test_fig_5_11_fit_is_the_least_squares_fit_of_table_b():
    runs = load_fingering_runs()
    a, b = np.polyfit(runs.Q_cm3s, runs.n_fingers, 1)
    assert a == pytest.approx(0.970, abs=5e-4) and b == pytest.approx(31.8, abs=0.05)
    np.testing.assert_allclose(fingers_fit(runs.Q_cm3s), a * runs.Q_cm3s + b, atol=0.05)


def test_mode_amplitude_of_a_known_cosine():
    n = 16
    ph = 2 * np.pi * (np.arange(n) + 0.5) / n
    v = np.stack([3.0 * (1 + 0.2 * np.cos(ph + 0.7)), np.full(n, 2.0)])
    np.testing.assert_allclose(mode_amplitude(v), [0.2, 0.0], atol=1e-14)


def test_seed_keeps_the_mass_and_sets_the_amplitude():
    run = _seed(34.67, 0.3)
    assert run.mass_error < 1e-12
    assert run.amp_volume[0] == pytest.approx(0.05, rel=1e-10)  # 1 + ε cos on every cell
    assert run.t[0] == 0.0 and run.t[-1] == pytest.approx(0.3)


def test_m44_decays_above_and_below_h_start():
    """The hypothesis predicts σ > 0 below h_start; the monodisperse model damps m = 44.

    Seeded in a thick front (h_f > h_start, Q = 34.67 cm³/s at 0.3 s) and in a thin one
    (h_f < h_start, Q = 12.97 cm³/s at 2.5 s), the mode of Table B's finger count decays.
    """
    thick, thin = _seed(34.67, 0.3), _seed(12.97, 2.5)
    assert thick.h_front > thick.h_start and not thick.thin
    assert thin.h_front < thin.h_start and thin.thin
    for run in (thick, thin):
        assert run.growth_volume < 0 and run.amp_volume[-1] < run.amp_volume[0]
    # decay slows as the front thins and slows down
    assert abs(thin.growth_volume) < abs(thick.growth_volume)


def _fake(r: float, sigma: float) -> SeedRun:
    z = np.zeros(2)
    return SeedRun(1e-5, 8, 1.0, r, 1e-3, 1.09e-3, z, z, z, sigma, sigma, 0.0, 1)


def test_onset_radius_interpolates_the_sign_change():
    runs = [_fake(0.2, 1.0), _fake(0.1, -2.0), _fake(0.15, -1.0)]
    assert onset_radius(runs) == pytest.approx(0.15 + 0.05 * 1.0 / 2.0)
    assert onset_radius([_fake(0.1, -1.0)]) is None
    assert onset_radius([_fake(0.1, 0.5)]) == pytest.approx(0.1)


@pytest.mark.parametrize(
    ("kw", "name"),
    [({"mode": 0}, "mode"), ({"amp": 0.7}, "amp"), ({"n_theta": 2}, "n_theta"),
     ({"window": 50.0}, "window"), ({"t_seed": -1.0}, "t_seed")],
)  # fmt: skip
def test_bad_seed_options(kw, name):
    cfg = ConeSimConfig(Q=15e-6, t_end=1.0, n=40, R=0.25)
    args = {"t_seed": 1.0, **kw}
    with pytest.raises(ValueError, match=name):
        seeded_growth(cfg, **args)


def test_scan_work_is_declared_and_bounded():
    cfg = ConeSimConfig(Q=15e-6, t_end=1.0, n=1000, R=0.45)
    with pytest.raises(ValueError, match="n_theta"):
        FingeringJob(cfg, (1.0, 2.0, 4.0), mode=120, n_theta=64, window=5.0)
    ok = FingeringJob(ConeSimConfig(Q=15e-6, t_end=1.0, n=40, R=0.25), (0.5,), window=0.3)
    assert 0 < ok.work() <= MAX_WORK_2D
    with pytest.raises(ValueError, match="t_seeds"):
        FingeringJob(cfg, ())
