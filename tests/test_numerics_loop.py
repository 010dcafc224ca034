"""The shared time-stepping loop: chunking, progress cadence, cancel latency, snapshots.

A fake clock (1 ms of "work" per step) makes the cadence deterministic: the progress
callback must come at least every 0.1 s of work and a cancel must stop the run within 0.5 s.
"""

from __future__ import annotations

import numpy as np
import pytest

from segcore.flux import CubicFlux
from segcore.numerics import loop
from segcore.numerics.march import inflow_cells, march_xi


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


@pytest.mark.parametrize("cost", [1e-5, 1e-3, 0.02])
def test_progress_every_tenth_of_a_second_and_prompt_cancel(monkeypatch, cost):
    clock = FakeClock()
    monkeypatch.setattr(loop.time, "perf_counter", clock)
    state = np.zeros(3)
    dt = 1e-4

    def advance(t, target, max_steps):
        k = 0
        while t < target * (1 - 1e-15) and k < max_steps:
            t = min(t + dt, target)
            k += 1
            clock.now += cost
        state[:] = t
        return t, k

    calls = []

    def progress(frac):
        calls.append((clock.now, frac))
        return True

    out = loop.evolve(advance, state, 10.0 * cost / dt * 1e-1, progress=progress)
    stamps = [0.0] + [c[0] for c in calls] + [clock.now]
    assert max(np.diff(stamps)) <= 0.1 + cost
    assert out["steps"] == pytest.approx(out["t"] / dt, rel=1e-9, abs=1)
    # cancel: returning False stops the run within 0.5 s of work
    clock.now = 0.0
    stop_at = []

    def cancel(frac):
        if clock.now >= 0.3:
            stop_at.append(clock.now)
            return False
        return True

    out = loop.evolve(advance, state, 1e9, progress=cancel)
    assert out["cancelled"] and clock.now - stop_at[0] <= 0.5 and clock.now < 1.0


def test_snapshots_are_evenly_spaced_and_reported_live():
    seen = []
    r = march_xi(CubicFlux(0.9), 1.0, inflow_cells("graded", 0.5, 40), 1.0, snapshots=4)
    r2 = march_xi(CubicFlux(0.9), 1.0, inflow_cells("graded", 0.5, 40), 1.0, snapshots=4,
                  on_snapshot=lambda t, phi: seen.append((t, phi.copy())))  # fmt: skip
    np.testing.assert_allclose(r.history["t"], [0, 0.25, 0.5, 0.75, 1.0], rtol=1e-14)
    assert [s[0] for s in seen] == list(r2.history["t"][1:])
    np.testing.assert_array_equal(seen[-1][1], r2.phi)
    np.testing.assert_array_equal(r.phi, r2.phi)


def test_max_steps_is_a_ValueError():
    with pytest.raises(ValueError, match="max_steps=10 exceeded"):
        march_xi(CubicFlux(0.9), 1.0, inflow_cells("graded", 0.5, 40), 1.0, max_steps=10)


def test_unknown_backend_is_refused(monkeypatch):
    monkeypatch.setenv("SEGCORE_KERNELS", "cuda")
    with pytest.raises(ValueError, match="SEGCORE_KERNELS"):
        march_xi(CubicFlux(0.9), 1.0, inflow_cells("graded", 0.5, 8), 0.1)
