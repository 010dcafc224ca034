"""The result contract shared by every exact solution.

Every exact solution (part 2 §5–6 inflow problems, part 4 breaking waves, …) is returned as
a :class:`Solution`.  Plots, the CLI, particle paths and the comparisons with the numerics
consume only this contract:

- ``structure`` — a name such as ``"semi-shock-fan"`` or ``"lens-tail"``;
- ``params`` — the parameters it was built from;
- ``points`` — the paper's named points, letter → (ξ, ψ);
- ``features`` — curves tagged by ``kind`` (:data:`FEATURE_KINDS`) and ``name`` (``"AF"``…);
- ``phi(xi, psi)`` — the concentration, vectorised over arrays of any shape;
- ``to_physical(profile)`` / ``phi_xz(x, z, profile)`` — the same in physical (x, z).

A problem module builds one by supplying a vectorised ``phi`` callable (region masks plus
per-region closed-form or bracketed inverses: no Python loops over points).

A solution is immutable: its fields cannot be assigned, ``params``, ``values`` and ``points``
are read-only mappings (:class:`FrozenMap`) and ``features`` is a tuple, so that one object
can be shared (cached) between callers without any of them changing it for the others.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike

from ._typing import FloatArray

__all__ = [
    "FEATURE_KINDS",
    "Feature",
    "CoordinateMap",
    "Solution",
    "PhysicalSolution",
    "FrozenMap",
    "line",
    "jsonable",
]


#: The kinds a feature curve may carry (styled as in the papers by the plots).
FEATURE_KINDS = (
    "shock",
    "semi-shock",
    "fan-edge",
    "compression-edge",
    "characteristic",
    "boundary",
)


class FrozenMap(Mapping[str, Any]):
    """A read-only mapping (a copy of the given one): no item can be set or deleted.

    Unlike ``types.MappingProxyType`` it can be pickled and copied.
    """

    __slots__ = ("_d",)
    _d: dict[str, Any]

    def __init__(self, data: Mapping[str, Any] | None = None) -> None:
        object.__setattr__(self, "_d", dict(data or {}))

    def __getitem__(self, key: str) -> Any:
        return self._d[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("FrozenMap is read-only")

    def __repr__(self) -> str:
        return f"FrozenMap({self._d!r})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (FrozenMap, (self._d,))


@dataclass(frozen=True)
class Feature:
    """A feature curve in (ξ, ψ): a shock, semi-shock, fan edge, compression edge, …"""

    name: str
    kind: str
    xi: FloatArray
    psi: FloatArray

    def __post_init__(self) -> None:
        if self.kind not in FEATURE_KINDS:
            raise ValueError(f"feature kind must be one of {FEATURE_KINDS}, got {self.kind!r}")
        for name in ("xi", "psi"):  # read-only copies: a shared feature cannot be changed
            arr = np.array(getattr(self, name), dtype=float)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        if self.xi.shape != self.psi.shape:
            raise ValueError(f"feature {self.name}: xi and psi differ in shape")


def line(
    name: str, kind: str, p0: tuple[float, float], p1: tuple[float, float], n: int = 2
) -> Feature:
    """A straight feature from p0 to p1 (ξ, ψ) sampled at ``n`` points."""
    t = np.linspace(0.0, 1.0, n)
    return Feature(name, kind, p0[0] + t * (p1[0] - p0[0]), p0[1] + t * (p1[1] - p0[1]))


class CoordinateMap(Protocol):
    """Anything mapping ψ ↔ z: every :class:`~segcore.profiles.VelocityProfile` is one."""

    def psi(self, z: ArrayLike) -> FloatArray: ...

    def z_of_psi(self, psi: ArrayLike) -> FloatArray: ...


@dataclass(frozen=True)
class PhysicalSolution:
    """Points and features of a :class:`Solution` mapped to physical (x, z)."""

    solution: Solution
    profile: Any
    points: dict[str, tuple[float, float]]
    features: list[Feature]

    def phi(self, x: ArrayLike, z: ArrayLike) -> FloatArray:
        """φ(x, z), vectorised."""
        return self.solution.phi_xz(x, z, self.profile)


@dataclass(frozen=True, eq=False)
class Solution:
    """An exact solution in the streamfunction coordinates (ξ, ψ); immutable.

    Parameters
    ----------
    problem : str
        The problem family (``"homogeneous"``, ``"graded"``, ``"breaking-wave"``, …).
    structure : str
        The structure name.
    params : mapping
        The parameters it was built from (JSON-ready scalars); stored read-only.
    points : mapping
        Letter → (ξ, ψ) for the paper's named points; stored read-only.
    features : sequence of Feature
        Feature curves, each with a kind and a name; stored as a tuple.
    phi_fn : callable
        Vectorised φ(ξ, ψ) on broadcastable arrays.
    values : mapping
        Named scalars of the structure (``xi_F``, ``xi_E``, …), ``None`` where undefined;
        stored read-only.
    characteristics_fn : callable, optional
        ``characteristics(n)`` → list of Feature of kind ``"characteristic"`` for drawing.
    domain : tuple
        (ξ_min, ξ_max, ψ_min, ψ_max): the region the scene should show, and the domain of
        :meth:`phi` (coordinates outside it are refused).
    default_xi_end : float or None
        The ξ_max the solver would choose without ``xi_end`` (inflow solutions).
    """

    problem: str
    structure: str
    params: Mapping[str, Any]
    points: Mapping[str, tuple[float, float]]
    features: tuple[Feature, ...]
    phi_fn: Callable[[FloatArray, FloatArray], FloatArray] | None
    values: Mapping[str, float | None] = field(default_factory=dict)
    characteristics_fn: Callable[[int], list[Feature]] | None = None
    domain: tuple[float, float, float, float] = (0.0, 1.0, 0.0, 1.0)
    flux: Any = None
    #: The domain end ξ the solver chose by itself (before any ``xi_end`` widening).
    default_xi_end: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__  # frozen: the only assignments are these, at construction
        set_(self, "params", FrozenMap(self.params))
        set_(self, "values", FrozenMap(self.values))
        set_(self, "points", FrozenMap({k: tuple(v) for k, v in self.points.items()}))
        set_(self, "features", tuple(self.features))
        set_(self, "domain", tuple(float(v) for v in self.domain))

    def check_coordinates(self, xi: ArrayLike, psi: ArrayLike) -> None:
        """``ValueError`` naming ξ or ψ if a coordinate is NaN or outside the domain.

        ψ must lie in [ψ_min, ψ_max] of :attr:`domain` (to 1e-12) — [0, 1] for the inflow
        problems — and ξ must be finite.  ξ < 0 (upstream of the inflow) is accepted and
        gives the inflow state, as the solution is continued upstream unchanged.
        """
        x, p = np.asarray(xi, dtype=float), np.asarray(psi, dtype=float)
        lo, hi = min(self.domain[2], self.domain[3]), max(self.domain[2], self.domain[3])
        tol = 1e-12 * max(1.0, hi - lo)
        if p.size and not (np.all(p >= lo - tol) and np.all(p <= hi + tol)):
            bad = float(p[~((p >= lo - tol) & (p <= hi + tol))].ravel()[0])
            raise ValueError(f"psi must lie in [{lo:g}, {hi:g}], got {bad!r}")
        if x.size and not np.all(np.isfinite(x)):
            raise ValueError(f"xi must be finite, got {float(x[~np.isfinite(x)].ravel()[0])!r}")

    # -- evaluation ---------------------------------------------------------------------
    def phi(self, xi: ArrayLike, psi: ArrayLike) -> FloatArray:
        """φ(ξ, ψ), vectorised over broadcastable arrays; result clipped to [0, 1].

        Raises ``ValueError`` for coordinates outside the domain (:meth:`check_coordinates`).
        """
        self.check_coordinates(xi, psi)
        x, p = np.broadcast_arrays(np.asarray(xi, dtype=float), np.asarray(psi, dtype=float))
        if self.phi_fn is None:
            raise TypeError(f"{type(self).__name__} has no phi_fn (and does not override phi)")
        out = np.asarray(self.phi_fn(x, p), dtype=float)
        return np.clip(out, 0.0, 1.0)

    def phi_xz(self, x: ArrayLike, z: ArrayLike, profile: CoordinateMap) -> FloatArray:
        """φ(x, z) for a velocity profile (x = ξ, ψ = ψ(z), (4.2))."""
        return self.phi(x, profile.psi(np.asarray(z, dtype=float)))

    def feature(self, name: str) -> Feature:
        """The feature called ``name``."""
        for f in self.features:
            if f.name == name:
                return f
        raise KeyError(name)

    def features_of_kind(self, kind: str) -> list[Feature]:
        """All features of one kind."""
        return [f for f in self.features if f.kind == kind]

    def characteristics(self, n: int = 20) -> list[Feature]:
        """A family of about ``n`` characteristics for drawing (kind ``"characteristic"``)."""
        return [] if self.characteristics_fn is None else self.characteristics_fn(n)

    def profile_at(
        self,
        xi: float,
        n: int = 101,
        profile: CoordinateMap | None = None,
        *,
        max_work: float | None = None,
    ) -> dict[str, Any]:
        """φ on ``n`` points spread evenly in ψ over [0, 1] at fixed ξ (the CLI's profile).

        ``n`` is checked against the work budget (:mod:`segcore.budget`, ``max_work``).
        """
        from .budget import check_work, estimate_points
        from .params import PARAMETERS

        n = PARAMETERS["n"].check(n)
        check_work(estimate_points(n), "n", max_work)
        psi = np.linspace(self.domain[2], self.domain[3], int(n))
        out: dict[str, Any] = {
            "xi": float(xi),
            "psi": psi,
            "phi": self.phi(np.full_like(psi, xi), psi),
        }
        if profile is not None:
            out["z"] = profile.z_of_psi(psi)
        return out

    def raster(
        self,
        nx: int = 400,
        nz: int = 200,
        profile: CoordinateMap | None = None,
        xlim: tuple[float, float] | None = None,
        *,
        max_work: float | None = None,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """φ on a regular (x, z) raster (or (ξ, ψ) when ``profile`` is None): (x, z, φ[nz, nx]).

        ``nx`` × ``nz`` is checked against the work budget (:mod:`segcore.budget`).
        """
        from .budget import check_work, estimate_raster
        from .params import check_integer

        nx, nz = check_integer("nx", nx, 2), check_integer("nz", nz, 2)
        check_work(estimate_raster(nx, nz), "nx and nz", max_work)
        x0, x1 = xlim if xlim is not None else self.domain[:2]
        x = np.linspace(x0, x1, nx)
        z = np.linspace(self.domain[2], self.domain[3], nz)
        if profile is None:
            return x, z, self.phi(x[None, :], z[:, None])
        return x, z, self.phi_xz(x[None, :], z[:, None], profile)

    # -- physical space -----------------------------------------------------------------
    def to_physical(self, profile: CoordinateMap) -> PhysicalSolution:
        """Map named points and feature curves to physical (x, z)."""
        pts = {
            k: (float(v[0]), float(profile.z_of_psi(np.asarray(v[1]))))
            for k, v in self.points.items()
        }
        feats = [
            Feature(f.name, f.kind, f.xi.copy(), profile.z_of_psi(f.psi)) for f in self.features
        ]
        return PhysicalSolution(self, profile, pts, feats)

    # -- serialisation ------------------------------------------------------------------
    def to_dict(self, profile: CoordinateMap | None = None) -> dict[str, Any]:
        """A JSON-ready summary: structure, params, values, points (and ``points_xz``)."""
        out: dict[str, Any] = {
            "problem": self.problem,
            "structure": self.structure,
            "params": jsonable(self.params),
            **jsonable(self.values),
            "points": {k: [float(v[0]), float(v[1])] for k, v in self.points.items()},
        }
        if profile is not None:
            out["points_xz"] = {k: list(v) for k, v in self.to_physical(profile).points.items()}
        return out


def jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays (and NaN/inf) into JSON-ready Python objects."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [jsonable(v) for v in obj.tolist()]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    return obj
