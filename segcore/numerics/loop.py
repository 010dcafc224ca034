"""The one time-stepping loop shared by the finite-volume solvers (parts 2–4 of the reference).

The ξ-march of the inflow problems (part 2, (4.3)), the shear box (part 3, (3.2)) and the
(x, z, t) solver (part 4, (1.1)) all advance a state with CFL-adaptive steps towards a final
time, store evenly spaced snapshots, report progress and can be cancelled.  They differ only
in how a step is taken, which they supply as an *advance* function

    advance(t, target, max_steps) -> (t_new, steps_taken)

that takes at most ``max_steps`` steps from ``t`` without passing ``target`` (the last step
lands on it).  A compiled kernel takes many steps per call; the numpy path one or a few.
:func:`evolve` sizes the chunks from the measured cost so that ``progress(fraction)`` is
called about every :data:`PROGRESS_S` seconds of work (and at least every 0.1 s), and a
``False`` from it cancels the run at once.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._typing import FloatArray

__all__ = ["Evolution", "evolve", "PROGRESS_S", "snapshot_times"]


#: target wall-clock time between two progress calls (s)
PROGRESS_S = 0.05
#: largest chunk of steps per advance call
_MAX_CHUNK = 1 << 20

Advance = Callable[[float, float, int], tuple[float, int]]


@dataclass
class Evolution:
    """The outcome of a time-dependent (or ξ-marched) finite-volume solve.

    Attributes
    ----------
    phi : ndarray
        Cell averages at the end (shape (N,) in 1D, (Nz, Nx) in 2D).
    steps : int
        Number of steps taken.
    t : float
        The final ξ (or t).
    runtime_s : float
        Wall-clock time of the step loop.
    mass0, mass : float
        ∫ φ (cell sum × cell size) at the start (plus any net inflow) and at the end.
    scheme : str
        The scheme name.
    history : dict
        Solver-dependent extras: ``cancelled``, stored snapshots ``t``/``phi``, grids.
    backend : str
        ``"numba"`` or ``"numpy"``: which kernels took the steps.
    """

    phi: FloatArray
    steps: int
    t: float
    runtime_s: float
    mass0: float
    mass: float
    scheme: str
    history: dict = field(default_factory=dict)
    backend: str = "numpy"

    @property
    def mass_drift(self) -> float:
        """Relative change of the mass (absolute when the initial mass is zero)."""
        return (self.mass - self.mass0) / (abs(self.mass0) if self.mass0 != 0 else 1.0)

    @property
    def min_phi(self) -> float:
        return float(np.min(self.phi))

    @property
    def max_phi(self) -> float:
        return float(np.max(self.phi))


def snapshot_times(t_end: float, snapshots: int) -> list[float]:
    """The stop times: ``snapshots`` evenly spaced ones ending at ``t_end`` (or just t_end)."""
    if t_end <= 0.0:
        return []
    if snapshots > 0:
        return [float(v) for v in np.linspace(0.0, t_end, snapshots + 1)[1:]]
    return [t_end]


def _next_chunk(chunk: int, elapsed: float) -> int:
    """Grow the chunk while a call is cheap, shrink it when it overshoots the budget."""
    if elapsed < 0.25 * PROGRESS_S:
        return min(2 * chunk, _MAX_CHUNK)
    if elapsed > PROGRESS_S:
        return max(chunk // 2, 1)
    return chunk


def evolve(
    advance: Advance,
    state: FloatArray,
    t_end: float,
    *,
    snapshots: int = 0,
    progress: Callable[[float], bool | None] | None = None,
    max_steps: int | None = None,
    on_snapshot: Callable[[float, FloatArray], None] | None = None,
) -> dict[str, Any]:
    """Advance ``state`` (updated in place by ``advance``) from 0 to ``t_end``.

    Parameters
    ----------
    advance : callable
        ``advance(t, target, max_steps) -> (t_new, steps)``, see the module docstring.
    state : ndarray
        The solver's state array (copied into the snapshots).
    t_end : float
        Final time (ξ for the inflow march), ≥ 0.
    snapshots : int
        Store this many evenly spaced states (plus t = 0).
    progress : callable, optional
        ``progress(fraction)`` about every :data:`PROGRESS_S` s; ``False`` cancels.
    max_steps : int, optional
        ``ValueError`` once more steps than this would be needed.
    on_snapshot : callable, optional
        ``on_snapshot(t, phi_copy)`` as each snapshot is stored (live animation).

    Returns
    -------
    dict
        ``t``, ``steps``, ``cancelled``, ``runtime_s`` and, with snapshots, ``hist_t`` and
        ``hist_phi`` (arrays).
    """
    hist_t, hist_phi = [0.0], [state.copy()]
    t, steps, cancelled, chunk = 0.0, 0, False, 1
    t0 = last = time.perf_counter()
    for target in snapshot_times(t_end, snapshots):
        while t < target * (1.0 - 1e-15) and not cancelled:
            n = chunk if max_steps is None else max(1, min(chunk, max_steps + 1 - steps))
            tc = time.perf_counter()
            t, k = advance(t, target, n)
            steps += k
            now = time.perf_counter()
            chunk = _next_chunk(chunk, now - tc)
            if max_steps is not None and steps > max_steps:
                raise ValueError(f"max_steps={max_steps} exceeded at t={t:g}")
            if progress is not None and now - last >= PROGRESS_S:
                last = now
                cancelled = progress(t / t_end) is False
        if cancelled:
            break
        if snapshots > 0:
            hist_t.append(t)
            hist_phi.append(state.copy())
            if on_snapshot is not None:
                on_snapshot(t, hist_phi[-1])
    out: dict[str, Any] = {"t": t, "steps": steps, "cancelled": cancelled,
           "runtime_s": time.perf_counter() - t0}  # fmt: skip
    if snapshots > 0:
        out["hist_t"] = np.array(hist_t)
        out["hist_phi"] = np.array(hist_phi)
    return out
