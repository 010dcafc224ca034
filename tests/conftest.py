"""Shared test configuration: floating-point errors raise in every test.

``np.seterr(all="raise")`` turns division by zero, invalid operations (NaN) and overflow into
exceptions.  Underflow is the one exception we leave quiet: gradual underflow to a subnormal
or to zero is the correctly rounded IEEE result (e.g. ψ = 1e-307 mapped through a profile), not
a loss of accuracy in anything the tests assert.

Nothing is written into the source tree: hypothesis keeps its example database in the system's
temporary directory.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings
from hypothesis.database import DirectoryBasedExampleDatabase

settings.register_profile(
    "segcore",
    database=DirectoryBasedExampleDatabase(Path(tempfile.gettempdir()) / "segcore-hypothesis"),
)
settings.load_profile("segcore")

os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(tempfile.gettempdir(), "segcore-numba"))


@pytest.fixture(autouse=True)
def _raise_on_fp_errors():
    old = np.seterr(all="raise")
    np.seterr(under="ignore")
    try:
        yield
    finally:
        np.seterr(**old)
