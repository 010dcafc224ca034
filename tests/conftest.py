"""Shared test configuration: floating-point errors raise in every test."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(autouse=True)
def _raise_on_fp_errors():
    old = np.seterr(all="raise")
    try:
        yield
    finally:
        np.seterr(**old)
