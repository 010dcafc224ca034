"""The bracketed root solver of the wave solutions: :func:`segcore.roots.anderson_bjorck`.

Used to invert the implicit characteristic families of the non-centred fan EAFE (2.27) and
the compression wave FGAF (2.30) of Gajjar et al. (2016), J. Fluid Mech. 794 (part 4), and
the implicit particle paths of §3.  ``illinois`` is its historical name here: the method is
regula falsi with the Anderson–Björck weighting (the Illinois halving only as the fallback).
"""

from __future__ import annotations

from ..roots import anderson_bjorck as illinois

__all__ = ["illinois"]
