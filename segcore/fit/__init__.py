"""Fitting the exact segregation solutions to measured concentration fields.

Gajjar (2016, thesis), part 2 §5 (homogeneous inflow) and §6 (normally graded inflow):
given measured φ at downstream distances x and heights z (a CSV table ``x,z,phi``), find the
flux parameter (γ of the cubic (3.4)), the inflow value (φ₀ or ψ_A) and S_r, with 95 %
intervals, and compare the flux families of :data:`segcore.flux.FLUXES` by AIC::

    from segcore.fit import load_csv, fit
    res = fit("homogeneous", load_csv("flow.csv"), profile="bagnold", family="auto")
    res.to_dict()["gamma"]      # {"value": ..., "ci95": [lo, hi]}

With ``Dr="fit"`` (or a known ``Dr=0.02``) the model is the diffusive march of the same
problems with the remixing of part 3, (3.2) (:mod:`segcore.fit.diffusive`).
"""

from __future__ import annotations

from .api import MAX_BOOT, MAX_GRID, FitResult, aic, fit, fit_graded, fit_homogeneous
from .data import MAX_BYTES, MAX_ROWS, FitData, check_identifiable, load_csv, parse_csv
from .diffusive_model import DiffusiveFitResult
from .estimate import FitCancelled, budget
from .model import FIT_PROBLEMS, Model, family_param

__all__ = [
    "FIT_PROBLEMS",
    "MAX_BOOT",
    "MAX_BYTES",
    "MAX_GRID",
    "MAX_ROWS",
    "DiffusiveFitResult",
    "FitCancelled",
    "FitData",
    "FitResult",
    "Model",
    "aic",
    "budget",
    "check_identifiable",
    "family_param",
    "fit",
    "fit_graded",
    "fit_homogeneous",
    "load_csv",
    "parse_csv",
]
