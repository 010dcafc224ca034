"""The fitted model: the exact inflow solutions of Gajjar (2016, thesis, part 2 §5–6).

A :class:`Model` maps a parameter vector to φ at the measured (x, z).  The parameters are
the flux family's own parameter (γ of the cubic (3.4), or of the quartic; r of the
Tunuguntla form (1.19), part 1; none for the quadratic (2.14)), the inflow value (φ₀ of
(5.1) or ψ_A of (6.1)) and S_r (2.18).

Scaling: the steady equation in streamfunction coordinates, φ_ξ − S_r ∂_ψ F(φ) = 0
((4.3), part 2), and the inflow at ξ = 0 are invariant under ξ → S_r ξ, so
φ(ξ, ψ; S_r) = φ(S_r ξ, ψ; 1).  One exact solve at S_r = 1 therefore serves every S_r, and a
solve is needed only when the flux parameter or the inflow value changes (cached).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..flux import FLUXES, make_flux
from ..params import PARAMETERS, PROBLEMS, Param
from ..profiles import VelocityProfile
from ..solution import Solution

__all__ = ["Model", "family_param", "INFLOW_PARAM", "FIT_PROBLEMS", "SR_SPAN"]


#: The inflow parameter of each fitted problem.
INFLOW_PARAM = {"homogeneous": "phi0", "graded": "psiA"}
#: The problems that can be fitted.
FIT_PROBLEMS = tuple(INFLOW_PARAM)
#: The fitted range of S_r·x_max (the largest station in units of 1/S_r): below it the
#: field hardly differs from the inflow, above it every station is fully segregated.
SR_SPAN = (0.01, 100.0)
#: Most cached exact solves per model.
_CACHE = 512


def family_param(family: str) -> Param | None:
    """The declared parameter of a flux family (``None`` for the quadratic)."""
    if family not in FLUXES:
        raise ValueError(f"family must be one of {', '.join(FLUXES)} or auto, got {family!r}")
    names = list(FLUXES[family][1])
    if not names:
        return None
    if len(names) > 1 or names[0] not in PARAMETERS:
        raise ValueError(f"family {family!r} has parameters {names}: only one can be fitted")
    return PARAMETERS[names[0]]


@dataclass
class Model:
    """φ(x, z) of one problem and flux family, on internal fit coordinates ``u``.

    ``u`` holds the flux parameter (``log10 r`` for the Tunuguntla ratio), the inflow value
    and ``log10 S_r``; :meth:`to_params` and :meth:`to_internal` convert.
    """

    problem: str
    family: str
    profile: VelocityProfile
    x_max: float = 1.0
    _cache: OrderedDict = field(default_factory=OrderedDict, repr=False)
    n_solves: int = 0

    def __post_init__(self) -> None:
        if self.problem not in INFLOW_PARAM:
            raise ValueError(
                f"problem must be one of {', '.join(FIT_PROBLEMS)}, got {self.problem!r}"
            )
        self.fparam = family_param(self.family)
        self.inflow = PROBLEMS[self.problem][INFLOW_PARAM[self.problem]]
        self.sr = PROBLEMS[self.problem]["Sr"]

    # -- parameters ----------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Names of the fitted parameters, in the order of ``u``."""
        head = () if self.fparam is None else (self.fparam.name,)
        return (*head, self.inflow.name, "Sr")

    @property
    def k(self) -> int:
        return len(self.names)

    def _log_fparam(self) -> bool:
        return self.fparam is not None and self.fparam.name == "r"

    def bounds(self) -> tuple[FloatArray, FloatArray]:
        """Lower and upper bounds of ``u`` (declared bounds; S_r·x_max in :data:`SR_SPAN`)."""
        lo, hi = [], []
        if self.fparam is not None:
            a, b = self.fparam.bounds
            a, b = float(a), float(b)  # type: ignore[arg-type]
            lo.append(math.log10(a) if self._log_fparam() else a)
            hi.append(math.log10(b) if self._log_fparam() else b)
        lo.append(0.0)
        hi.append(1.0)
        s_lo = max(SR_SPAN[0] / self.x_max, 1e-6)
        s_hi = min(SR_SPAN[1] / self.x_max, float(self.sr.bounds[1]))  # type: ignore[arg-type]
        lo.append(math.log10(s_lo))
        hi.append(math.log10(s_hi))
        return np.array(lo), np.array(hi)

    def to_params(self, u: Any) -> dict[str, float]:
        """Physical parameter values from internal coordinates."""
        u = np.asarray(u, dtype=float)
        out: dict[str, float] = {}
        i = 0
        if self.fparam is not None:
            out[self.fparam.name] = float(10 ** u[0] if self._log_fparam() else u[0])
            i = 1
        out[self.inflow.name] = float(u[i])
        out["Sr"] = float(10 ** u[i + 1])
        return out

    def to_internal(self, params: dict[str, float]) -> FloatArray:
        """Internal coordinates from physical values."""
        u = []
        if self.fparam is not None:
            v = float(params[self.fparam.name])
            u.append(math.log10(v) if self._log_fparam() else v)
        u += [float(params[self.inflow.name]), math.log10(float(params["Sr"]))]
        return np.array(u)

    # -- evaluation ----------------------------------------------------------------------
    def solution(self, params: dict[str, float], Sr: float | None = None) -> Solution:
        """The exact :class:`Solution` at ``params`` (S_r = 1 unless ``Sr`` is given)."""
        fkw = {} if self.fparam is None else {self.fparam.name: params[self.fparam.name]}
        flux = make_flux(self.family, **fkw)
        v = params[self.inflow.name]
        s = 1.0 if Sr is None else Sr
        if self.problem == "homogeneous":
            from ..inflow.homogeneous import homogeneous

            return homogeneous(v, s, flux=flux, method="closed")  # (5.12): exact for every F
        from ..inflow.graded import graded

        return graded(v, s, flux=flux)

    def _unit_solution(self, fp: float | None, v: float) -> Solution:
        key = (fp, v)
        sol = self._cache.get(key)
        if sol is not None:
            self._cache.move_to_end(key)
            return sol
        params = {self.inflow.name: v}
        if self.fparam is not None:
            params[self.fparam.name] = fp  # type: ignore[assignment]
        sol = self.solution(params)
        self.n_solves += 1
        self._cache[key] = sol
        if len(self._cache) > _CACHE:
            self._cache.popitem(last=False)
        return sol

    def predict_u(self, u: Any, x: FloatArray, psi: FloatArray) -> FloatArray:
        """φ at (x, ψ) for internal coordinates ``u`` (by the S_r scaling of the docstring)."""
        p = self.to_params(np.clip(u, *self.bounds()))
        fp = None if self.fparam is None else p[self.fparam.name]
        sol = self._unit_solution(fp, p[self.inflow.name])
        return sol.phi(p["Sr"] * x, psi)

    def predict_node(
        self, node: Any, log_sr: FloatArray, x: FloatArray, psi: FloatArray
    ) -> FloatArray:
        """φ at (x, ψ) for one (flux parameter, inflow) node and many log10 S_r: (n_sr, n)."""
        lo, hi = self.bounds()
        u = np.clip(np.append(np.asarray(node, dtype=float), 0.0), lo, hi)
        p = self.to_params(u)
        fp = None if self.fparam is None else p[self.fparam.name]
        sol = self._unit_solution(fp, p[self.inflow.name])
        sr = 10.0 ** np.asarray(log_sr, dtype=float)
        return sol.phi(sr[:, None] * x[None, :], np.broadcast_to(psi, (sr.size, psi.size)))

    def predict(self, params: dict[str, float], x: Any, z: Any) -> FloatArray:
        """φ(x, z) at physical parameter values (x, z broadcast)."""
        xa, za = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(z, dtype=float))
        return self.predict_u(self.to_internal(params), xa, self.profile.psi(za))
