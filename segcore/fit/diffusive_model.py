"""The diffusive inflow model fitted with D_r: φ(x, z) of the ξ-march, and its fit's result.

Gajjar (2016, thesis), part 2 §5 (homogeneous inflow) and §6 (normally graded inflow) with
the diffusive remixing of part 3, (3.2): in streamfunction coordinates

    φ_ξ + (−S_r F(φ))_ψ = (D_r φ_ψ)_ψ,   zero total flux through ψ = 0 and 1.

With D_r > 0 there is no closed form, so :class:`DiffusiveModel` evaluates φ(x, z) by the
finite-volume ξ-march (:func:`segcore.numerics.march_xi`, x = ξ) from the inflow cells to
each station in turn, interpolated linearly in ψ(z) of the velocity profile (4.2) between
cell centres; :mod:`segcore.fit.diffusive` fits it.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..flux import make_flux
from ..numerics.march import inflow_cells, march_xi
from ..params import PARAMETERS
from ..profiles import VelocityProfile
from ..solution import Solution
from .api import FitResult
from .model import Model

__all__ = [
    "DiffusiveModel",
    "DiffusiveFitResult",
    "check_dr",
    "SCHEME",
    "N_CELLS",
    "N_CELLS_NUMPY",
    "MAX_NODES",
    "DR_SPAN",
    "SR_WINDOW",
]


#: The march's scheme: second order, one stage per step (the cheapest per ξ).
SCHEME = "hancock-minmod"
#: Cells across the depth of the fitted march (the API's default ``n_cells``) on the compiled
#: kernels (cubic, quadratic) and on the numpy operators (~30 times dearer per step).  The
#: fit's discretisation bias falls with them: graded S_r +0.0054 at 128, +0.0022 at 256,
#: +0.0007 at 512 on noise-free data (docs/fit.md).
N_CELLS = 256
N_CELLS_NUMPY = 96
#: Most ξ nodes of one march: the distinct stations, or a uniform grid when there are more.
MAX_NODES = 64
#: Fitted range of t = √(D_r x_max): D_r x_max ≤ DR_SPAN (well mixed long before).
DR_SPAN = 10.0
#: The diffusive search keeps S_r within this factor of the D_r = 0 estimate.
SR_WINDOW = 3.0
#: Most cached marches per model.
_CACHE = 256


def check_dr(Dr: Any) -> float | str | None:
    """``Dr`` of :func:`segcore.fit.fit`: ``None`` (0), ``"fit"``, or a number in the declared
    range of D_r (``ValueError`` naming ``Dr`` otherwise)."""
    if Dr is None or (isinstance(Dr, str) and Dr.strip() == "fit"):
        return None if Dr is None else "fit"
    par = PARAMETERS["Dr"]
    try:
        return float(par.parse(Dr) if isinstance(Dr, str) else par.check(Dr))
    except ValueError:
        raise ValueError(
            f"Dr must be fit or a finite number {par.range_text()}, got {Dr!r}"
        ) from None


@dataclass
class DiffusiveModel:
    """φ(x, z) of the diffusive march for one problem and flux family, on internal ``u``.

    ``u`` = (flux parameter, inflow value, log10 S_r, t = √(D_r x_max)): the coordinates of
    :class:`segcore.fit.model.Model` followed by t.
    """

    problem: str
    family: str
    profile: VelocityProfile
    x_max: float = 1.0
    n_cells: int = N_CELLS
    #: log10 S_r of the D_r = 0 estimate: the centre of the S_r window (``None``: no window).
    sr_centre: float | None = None
    n_solves: int = 0
    _cache: OrderedDict = field(default_factory=OrderedDict, repr=False)

    def __post_init__(self) -> None:
        self.base = Model(self.problem, self.family, self.profile, x_max=self.x_max)

    @property
    def names(self) -> tuple[str, ...]:
        return (*self.base.names, "Dr")

    @property
    def k(self) -> int:
        return len(self.names)

    def bounds(self) -> tuple[FloatArray, FloatArray]:
        """Bounds of ``u``: the exact model's, S_r within :data:`SR_WINDOW`, t in [0, √DR_SPAN]."""
        lo, hi = self.base.bounds()
        if self.sr_centre is not None:
            w = math.log10(SR_WINDOW)
            lo[-1] = max(lo[-1], self.sr_centre - w)
            hi[-1] = min(hi[-1], self.sr_centre + w)
        return np.append(lo, 0.0), np.append(hi, math.sqrt(DR_SPAN))

    def to_params(self, u: Any) -> dict[str, float]:
        u = np.asarray(u, dtype=float)
        out = self.base.to_params(u[:-1])
        out["Dr"] = float(u[-1]) ** 2 / self.x_max
        return out

    def to_internal(self, params: dict[str, float]) -> FloatArray:
        t = math.sqrt(max(float(params["Dr"]), 0.0) * self.x_max)
        return np.append(self.base.to_internal(params), t)

    def nodes(self, x: FloatArray) -> FloatArray:
        """ξ nodes of the march: the distinct x, or :data:`MAX_NODES` even ones from 0."""
        xs = np.unique(x)
        return xs if xs.size <= MAX_NODES else np.linspace(0.0, float(xs[-1]), MAX_NODES)

    def profiles(self, u: Any, nodes: FloatArray) -> FloatArray:
        """Cell averages at every node, (nodes, n_cells): the march from the inflow (cached)."""
        uc = np.clip(np.asarray(u, dtype=float), *self.bounds())
        key = (uc.tobytes(), nodes.tobytes())
        got = self._cache.get(key)
        if got is not None:
            self._cache.move_to_end(key)
            return got
        p = self.to_params(uc)
        fp = self.base.fparam
        flux = make_flux(self.family, **({} if fp is None else {fp.name: p[fp.name]}))
        phi = inflow_cells(self.problem, p[self.base.inflow.name], self.n_cells)
        out = np.empty((nodes.size, self.n_cells))
        here = 0.0
        for i, xi in enumerate(nodes):
            if xi > here:  # the march is autonomous in ξ: each leg starts from the last profile
                phi = march_xi(flux, p["Sr"], phi, float(xi) - here, SCHEME, Dr=p["Dr"]).phi
                phi = np.clip(phi, 0.0, 1.0)
                here = float(xi)
            out[i] = phi
        self.n_solves += 1
        self._cache[key] = out
        if len(self._cache) > _CACHE:
            self._cache.popitem(last=False)
        return out

    def predict_u(self, u: Any, x: FloatArray, psi: FloatArray) -> FloatArray:
        """φ at (x, ψ): bilinear in (ξ between nodes, ψ between cell centres)."""
        nodes = self.nodes(x)
        prof = self.profiles(u, nodes)
        n = self.n_cells
        s = np.clip(np.asarray(psi, dtype=float) * n - 0.5, 0.0, n - 1.0)
        j = np.minimum(s.astype(int), n - 2)
        w = s - j
        k = np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, max(nodes.size - 2, 0))
        k1 = np.minimum(k + 1, nodes.size - 1)
        span = nodes[k1] - nodes[k]
        a = np.where(span > 0, (x - nodes[k]) / np.where(span > 0, span, 1.0), 0.0)
        a = np.clip(a, 0.0, 1.0)
        at_k = prof[k, j] * (1 - w) + prof[k, j + 1] * w
        at_k1 = prof[k1, j] * (1 - w) + prof[k1, j + 1] * w
        return at_k * (1 - a) + at_k1 * a

    def predict(self, params: dict[str, float], x: Any, z: Any) -> FloatArray:
        """φ(x, z) at physical parameter values (x, z broadcast)."""
        xa, za = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(z, dtype=float))
        flat = self.predict_u(self.to_internal(params), xa.ravel(), self.profile.psi(za.ravel()))
        return flat.reshape(xa.shape)


@dataclass
class DiffusiveFitResult(FitResult):
    """A fit with D_r: values, profile-likelihood 95 % intervals, residual level and AIC.

    :attr:`model` is the exact D_r = 0 model; :attr:`march_model` and :meth:`predict` are
    the diffusive march at the fit.
    """

    Dr_fixed: bool = False
    n_marches: int = 0
    n_cells: int = N_CELLS
    #: The exact D_r = 0 fit that started the search (parameters and its residual rms).
    start: dict[str, Any] = field(default_factory=dict)

    @property
    def march_model(self) -> DiffusiveModel:
        return DiffusiveModel(self.problem, self.family, self.profile, self.x_max, self.n_cells)

    def predict(self, x: Any, z: Any) -> FloatArray:
        """The fitted φ(x, z) (the march at the fitted parameters)."""
        return self.march_model.predict(self.params, x, z)

    def solution(self) -> Solution:
        """The exact D_r = 0 :class:`Solution` at the fitted flux, inflow and S_r (the
        diffusive field itself has no closed form: :meth:`predict`)."""
        return self.model.solution(self.params, Sr=self.params["Sr"])

    def to_dict(self) -> dict[str, Any]:
        """The JSON shape of ``segcore fit --Dr … --json``."""
        out = super().to_dict()
        out.update(
            Dr_fixed=self.Dr_fixed, interval="profile likelihood", n_marches=self.n_marches,
            n_cells=self.n_cells, scheme=SCHEME, start=self.start,
        )  # fmt: skip
        return out
