"""Compile (and cache) the numba kernels of :mod:`segcore.numerics.kernels` ahead of use.

``python -m segcore.numerics.warm`` runs one tiny ξ-march with diffusion (part 2 (4.3) with
the remixing term of part 3 (3.2)) and one tiny (x, z) solve (part 4 (1.1)), which compiles
every kernel once: the limiter and the time integrator are run-time codes, so one
compilation covers every scheme.  With ``cache=True`` the machine code is written to numba's
cache (``NUMBA_CACHE_DIR`` or ``__pycache__`` beside the package) and later processes load it
instead of compiling.  The Docker image runs this at build time.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from ..flux import CubicFlux
from ..profiles import LinearProfile
from . import kernels as K
from .march import march_xi
from .solver2d import solve_2d

__all__ = ["warm"]


def warm() -> dict[str, float]:
    """Compile the 1D and 2D kernels; returns the wall-clock seconds of each first call."""
    if K.backend() != "numba":
        return {}
    t0 = time.perf_counter()
    march_xi(CubicFlux(0.9), 1.0, np.full(8, 0.5), 0.1, "muscl-vanleer", Dr=1e-3)
    t1 = time.perf_counter()
    solve_2d(CubicFlux(0.9), LinearProfile(0.5), 1.0, 0.05, 8, 4, Dr=1e-3)
    t2 = time.perf_counter()
    return {"column_s": t1 - t0, "plane_s": t2 - t1}


def main() -> int:
    times = warm()
    if not times:
        print("segcore kernels: numpy backend (numba not selected), nothing to compile")
        return 0
    print(f"segcore kernels: 1D {times['column_s']:.2f} s, 2D {times['plane_s']:.2f} s "
          "(compile or cache load)")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
