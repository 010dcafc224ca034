"""The p95 ratio interval of ``benchmarks/bench_browser.py`` against known true ratios."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_browser.py"
_spec = importlib.util.spec_from_file_location("bench_browser", _PATH)
assert _spec is not None and _spec.loader is not None
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)


def _trials(rng: np.random.Generator, n: int, scale: float = 1.0) -> np.ndarray:
    """Latencies like the harness's: a floor and a right tail (ms)."""
    return scale * (55.0 + rng.gamma(2.0, 6.0, n))


@pytest.mark.parametrize("scale", [1.0, 1.5])
def test_a_scaled_copy_of_the_baseline_holds_its_scale(scale):
    base = _trials(np.random.default_rng(3), 18)
    lo, hi = bench.p95_ratio_interval(scale * base, base)
    point = np.percentile(scale * base, 95) / np.percentile(base, 95)
    assert point == pytest.approx(scale, rel=1e-12)
    assert lo <= scale <= hi
    assert lo < hi


def test_the_interval_is_the_same_for_the_same_trials():
    rng = np.random.default_rng(5)
    a, b = _trials(rng, 24), _trials(rng, 18)
    assert bench.p95_ratio_interval(a, b) == bench.p95_ratio_interval(a, b)


@pytest.mark.parametrize(("n", "m"), [(24, 18), (12, 18)])
def test_the_interval_covers_the_true_ratio_about_as_often_as_it_says(n, m):
    """Slider and baseline drawn from one law (true p95 ratio 1): the 95 % interval holds 1
    in 88–99 % of 200 simulated runs (a percentile bootstrap of a tail quantile from a few
    dozen trials is only approximately exact)."""
    rng = np.random.default_rng(11)
    hits = 0
    for k in range(200):
        lo, hi = bench.p95_ratio_interval(_trials(rng, n), _trials(rng, m), resamples=1000, seed=k)
        hits += lo <= 1.0 <= hi
    assert 0.88 <= hits / 200 <= 0.99


def test_an_empty_sample_gives_no_interval():
    lo, hi = bench.p95_ratio_interval([], [60.0, 70.0])
    assert np.isnan(lo) and np.isnan(hi)
