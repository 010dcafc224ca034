"""The steady breaking wave with remixing D_r: part 4 (1.1) relaxed from the exact D_r = 0 wave.

The references are outside the code under test:

- the exact D_r = 0 wave of part 4 §2 (:func:`segcore.waves.breaking.breaking_wave`): as
  D_r → 0 the relaxed state comes back to it, closer as the grid is refined (the L1 distance
  over the domain, minimised over a shift in x, :func:`segcore.numerics.problems.wave_l1`);
- at D_r > 0, a finer grid (64 × 128 cells) averaged onto the coarse ones: the distance
  falls with the resolution;
- invariants: the mass balance (initial mass + net inflow = final mass) to 1e-12, and
  0 ≤ φ ≤ 1.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from segcore.numerics import kernels
from segcore.numerics.problems import wave_l1
from segcore.numerics.wave_diffusion import (
    diffusive_wave,
    estimate_diffusive_wave,
    exact_wave_cells,
    wave_time_scale,
)
from segcore.waves.breaking import breaking_wave


@functools.cache
def _wave(gamma: float = 0.9):
    return breaking_wave(gamma=gamma, alpha=0.5, Hup=0.9, Hdown=0.1, Sr=1.0)


@functools.cache
def _relaxed(Dr: float, nz: int, chunks: int | None = None):
    sol = _wave()
    x0, x1 = sol.x_range(0.6)
    t_max = None if chunks is None else chunks * wave_time_scale(sol, x0, x1)
    return diffusive_wave(sol, Dr, 2 * nz, nz, t_max=t_max, max_work=1e9)


def test_exact_cells_are_the_exact_wave():
    sol = _wave()
    x0, x1 = sol.x_range(0.6)
    phi = exact_wave_cells(sol, 64, 32, x0, x1)
    # far upstream small grains below H_up = 0.9, far downstream below H_down = 0.1 (to the
    # 4 midpoints per cell: at most 1/8 of the one cell the interface crosses)
    assert phi[:, 0] @ np.full(32, 1 / 32) == pytest.approx(0.9, abs=1 / (8 * 32))
    assert phi[:, -1] @ np.full(32, 1 / 32) == pytest.approx(0.1, abs=1 / (8 * 32))
    assert wave_l1(sol, phi, x0, x1)[0] < 2e-3


def test_dr_to_zero_recovers_the_exact_wave():
    """D_r = 0: the scheme's steady state from the exact cell averages; L1 falls with N."""
    l1 = [_l1(_relaxed(0.0, n, 10)) for n in (16, 32, 48)]
    assert l1[0] > l1[1] > l1[2]
    assert l1[2] < 0.01
    assert l1[0] / l1[2] > 2.5  # about first order in the cell size (shocks)


def _l1(w) -> float:
    return wave_l1(_wave(), w.phi, w.x0, w.x1)[0]


def test_small_dr_is_close_to_the_exact_wave():
    """The distance from the exact wave grows with D_r (at D_r = 0 it is the scheme's error)."""
    assert _l1(_relaxed(0.0, 32, 10)) < _l1(_relaxed(0.002, 32, 10)) < _l1(_relaxed(0.02, 32))


def test_converges_with_resolution_at_positive_dr():
    ref = _relaxed(0.02, 64)
    assert ref.converged
    err = []
    for nz in (16, 32):
        k = 64 // nz
        coarse = ref.phi.reshape(nz, k, 2 * nz, k).mean(axis=(1, 3))
        w = _relaxed(0.02, nz)
        err.append(np.sum(np.abs(w.phi - coarse)) * (w.x1 - w.x0) / w.phi.size)
    assert err[1] < 0.5 * err[0]
    assert err[1] < 5e-3


@pytest.mark.parametrize("Dr", [0.0, 0.002, 0.02])
def test_mass_balance_and_bounds(Dr):
    w = _relaxed(Dr, 32, 10)
    assert abs(w.mass_drift) < 1e-12
    assert 0.0 <= w.phi.min() and w.phi.max() <= 1.0
    assert w.phi.shape == (32, 64) and w.steps > 0


def test_steady_in_the_corrected_frame():
    """With D_r > 0 the frame moves faster than u_wave (1.13) by O(D_r): the tail that leaks."""
    w, w2 = _relaxed(0.02, 32), _relaxed(0.002, 32, 10)
    assert w.converged and w.residual <= 1e-3
    assert 0.0 < w.u_frame - w.u_wave < 0.01
    assert abs(w2.u_frame - w2.u_wave) < abs(w.u_frame - w.u_wave)
    # the relaxed state is a steady state of (1.1) in that frame: a further march moves it little
    more = diffusive_wave(_wave(), 0.02, 64, 32, phi0=w.phi, u_frame=w.u_frame, t_max=1.0)
    assert np.max(np.abs(more.phi - w.phi)) <= 1.5e-3


def test_warm_start_reaches_the_same_state_faster():
    w = _relaxed(0.02, 32)
    near = diffusive_wave(_wave(), 0.021, 64, 32, phi0=w.phi, u_frame=w.u_frame)
    cold = diffusive_wave(_wave(), 0.021, 64, 32)
    assert near.converged and cold.converged
    assert near.t < cold.t
    assert np.sum(np.abs(near.phi - cold.phi)) / near.phi.size < 2e-3


def test_numpy_backend_agrees(monkeypatch):
    fast = diffusive_wave(_wave(), 0.02, 24, 12, t_max=2.0)
    monkeypatch.setenv("SEGCORE_KERNELS", "numpy")
    slow = diffusive_wave(_wave(), 0.02, 24, 12, t_max=2.0)
    assert slow.backend == "numpy"
    assert abs(slow.mass_drift) < 1e-12
    if kernels.HAVE_NUMBA:
        assert np.max(np.abs(slow.phi - fast.phi)) < 1e-10


def test_bad_input_names_the_parameter():
    sol = _wave()
    with pytest.raises(ValueError, match="Dr"):
        diffusive_wave(sol, -0.1)
    with pytest.raises(ValueError, match="tol"):
        diffusive_wave(sol, 0.01, tol=0.0)
    with pytest.raises(ValueError, match="nx, nz and t_max"):
        diffusive_wave(sol, 0.01, 4000, 2000)
    with pytest.raises(ValueError, match="phi0"):
        diffusive_wave(sol, 0.01, 64, 32, phi0=np.zeros((3, 3)))
    assert estimate_diffusive_wave(sol, 128, 64, 40.0) > estimate_diffusive_wave(sol, 64, 32, 40.0)
