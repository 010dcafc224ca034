"""Array type aliases of segcore, declared once for every module.

The solvers and exact solutions of Gajjar & Gray (parts 1–5 of the reference) work on float
arrays of numpy; :data:`FloatArray` is their annotation.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["FloatArray"]

#: A numpy array of float64 values (cell averages, heights, concentrations…).
FloatArray = NDArray[np.float64]
