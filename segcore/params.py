"""Declared parameters: each physical or numerical parameter is declared once here.

A :class:`Param` holds a parameter's name, kind, default, hard bounds (what the core
accepts), soft bounds (the physical range a slider spans), step, label, paper symbol and
equation reference (Gajjar 2016, thesis; Gajjar & Gray 2014; Gajjar *et al.* 2016).
Validation (:meth:`Param.check`), parsing of text from a command line or a URL
(:meth:`Param.parse`), the CLI options, the explorer's widgets, URL keys, presets and cache
keys all derive from these declarations.

A :class:`Problem` lists the parameters one problem (homogeneous inflow, graded inflow,
shear box, …) takes, with its own defaults where they differ from the catalogue
(:meth:`Param.replace`); :meth:`Problem.values` validates a set of keyword values and
returns a frozen, hashable :class:`ParamSet` (a cache key, not a positional tuple).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal

__all__ = [
    "Param",
    "ParamSet",
    "Problem",
    "PARAMETERS",
    "PROBLEMS",
    "register_problem",
    "check_number",
    "check_integer",
]

Kind = Literal["number", "integer", "boolean", "choice", "text"]

#: Longest text accepted for any parameter value (URL or CLI), in characters.
MAX_TEXT = 200


def _fmt(v: float) -> str:
    return f"{v:g}"


def _range_text(lo: float | None, hi: float | None, open_lo: bool, open_hi: bool) -> str:
    """``"in (0, 100]"``, ``">= 0"``, ``"> 0"``, ``"a finite number"``."""
    if lo is not None and hi is not None:
        return f"in {'(' if open_lo else '['}{_fmt(lo)}, {_fmt(hi)}{')' if open_hi else ']'}"
    if lo is not None:
        return f"{'>' if open_lo else '>='} {_fmt(lo)}"
    if hi is not None:
        return f"{'<' if open_hi else '<='} {_fmt(hi)}"
    return "finite"


def _finite_float(value: Any, bad: ValueError) -> float:
    """``value`` as a finite float; ``bad`` is raised for a bool, None, text, NaN or ±inf."""
    if isinstance(value, bool) or value is None or isinstance(value, str | bytes):
        raise bad
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise bad from None
    if not math.isfinite(v):
        raise bad
    return v


def check_number(
    name: str,
    value: Any,
    lo: float | None = None,
    hi: float | None = None,
    *,
    open_lo: bool = False,
    open_hi: bool = False,
) -> float:
    """``value`` as a finite float within the bounds, or ``ValueError`` naming ``name``.

    Booleans are refused (``True`` is not a number here), as are NaN and ±inf.
    """
    where = _range_text(lo, hi, open_lo, open_hi)
    bad = ValueError(f"{name} must be a finite number {where}, got {value!r}")
    v = _finite_float(value, bad)
    if lo is not None and (v < lo or (open_lo and v == lo)):
        raise bad
    if hi is not None and (v > hi or (open_hi and v == hi)):
        raise bad
    return v


def check_integer(name: str, value: Any, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an int within ``[lo, hi]`` (integral floats accepted), else ``ValueError``."""
    where = _range_text(lo, hi, False, False)
    bad = ValueError(f"{name} must be an integer {where}, got {value!r}")
    f = _finite_float(value, bad)
    if f != int(f):
        raise bad
    v = int(f)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise bad
    return v


@dataclass(frozen=True)
class Param:
    """One declared parameter.

    Parameters
    ----------
    name : str
        The code name (also the CLI option ``--name`` and the URL key).
    kind : {"number", "integer", "boolean", "choice", "text"}
    default : object
        The default value.
    bounds : (lo, hi)
        Hard bounds accepted by the core (``None`` for unbounded); ``open_lo``/``open_hi``
        make an end exclusive (``S_r > 0``).
    soft : (lo, hi)
        The physical range a slider spans (defaults to ``bounds``).
    step : float
        Slider step; URL values are rounded to it.
    label, symbol, equation, doc : str
        UI label, paper symbol (``"S_r"``), equation reference (``"(2.18), part 2"``) and a
        one-line description.
    choices : tuple of str
        Allowed values of a ``"choice"`` parameter.
    """

    name: str
    kind: Kind = "number"
    default: Any = None
    bounds: tuple[float | None, float | None] = (None, None)
    soft: tuple[float, float] | None = None
    step: float | None = None
    label: str = ""
    symbol: str = ""
    equation: str = ""
    doc: str = ""
    choices: tuple[str, ...] = ()
    open_lo: bool = False
    open_hi: bool = False
    unit: str = ""

    def __post_init__(self) -> None:
        if self.kind == "choice" and not self.choices:
            raise ValueError(f"choice parameter {self.name!r} needs choices")
        if self.default is not None:
            self.check(self.default)

    # -- derived -------------------------------------------------------------------------
    @property
    def soft_bounds(self) -> tuple[float | None, float | None]:
        """The slider range: ``soft`` if declared, else the hard bounds."""
        return self.soft if self.soft is not None else self.bounds

    def range_text(self) -> str:
        """The accepted range in words, as used in error messages."""
        if self.kind == "choice":
            return "one of " + ", ".join(self.choices)
        if self.kind == "boolean":
            return "true or false"
        lo, hi = self.bounds
        return _range_text(lo, hi, self.open_lo, self.open_hi)

    def replace(self, **changes: Any) -> Param:
        """A copy with some fields changed (a problem's own default or range)."""
        return replace(self, **changes)

    # -- validation ----------------------------------------------------------------------
    def check(self, value: Any) -> Any:
        """The validated value, or ``ValueError`` naming the parameter and its range."""
        if self.kind == "number":
            lo, hi = self.bounds
            return check_number(
                self.name, value, lo, hi, open_lo=self.open_lo, open_hi=self.open_hi
            )
        if self.kind == "integer":
            lo, hi = self.bounds
            return check_integer(
                self.name,
                value,
                None if lo is None else int(lo),
                None if hi is None else int(hi),
            )
        if self.kind == "boolean":
            if not isinstance(value, bool):
                raise ValueError(f"{self.name} must be true or false, got {value!r}")
            return value
        if self.kind == "choice":
            if not isinstance(value, str) or value not in self.choices:
                raise ValueError(
                    f"{self.name} must be one of {', '.join(self.choices)}, got {value!r}"
                )
            return value
        if not isinstance(value, str) or len(value) > MAX_TEXT:
            raise ValueError(f"{self.name} must be a text of at most {MAX_TEXT} characters")
        return value

    def parse(self, text: str) -> Any:
        """Parse a value from text (CLI or URL) and validate it.

        Numbers accept Python float syntax only (no ``True``, no ``[0.5]``); booleans accept
        ``true``/``false``/``1``/``0`` (any case); text longer than :data:`MAX_TEXT` is
        refused before it is parsed.
        """
        if not isinstance(text, str):
            return self.check(text)
        if len(text) > MAX_TEXT:
            raise ValueError(f"{self.name}: value longer than {MAX_TEXT} characters")
        s = text.strip()
        if self.kind == "number":
            try:
                v: Any = float(s)
            except ValueError:
                raise ValueError(
                    f"{self.name} must be a finite number {self.range_text()}, got {text!r}"
                ) from None
            return self.check(v)
        if self.kind == "integer":
            try:
                v = float(s) if any(c in s for c in ".eE") else int(s)
            except (ValueError, OverflowError):
                raise ValueError(
                    f"{self.name} must be an integer {self.range_text()}, got {text!r}"
                ) from None
            return self.check(v)
        if self.kind == "boolean":
            low = s.lower()
            if low in ("true", "1", "yes", "on"):
                return True
            if low in ("false", "0", "no", "off"):
                return False
            raise ValueError(f"{self.name} must be true or false, got {text!r}")
        return self.check(s)

    def round_to_step(self, value: Any) -> Any:
        """``value`` rounded to the slider step (for URLs free of float noise)."""
        if self.kind != "number" or self.step is None or not isinstance(value, float):
            return value
        decimals = max(0, -math.floor(math.log10(self.step)) + 1) if self.step < 1 else 0
        return round(round(value / self.step) * self.step, decimals + 1)


class ParamSet(Mapping[str, Any]):
    """A frozen, hashable mapping of validated values (a cache key)."""

    __slots__ = ("_items", "_hash", "problem")

    def __init__(self, problem: str, values: Mapping[str, Any]) -> None:
        self.problem = problem
        self._items = tuple(sorted(values.items()))
        self._hash = hash((problem, self._items))

    def __getitem__(self, key: str) -> Any:
        for k, v in self._items:
            if k == key:
                return v
        raise KeyError(key)

    def __iter__(self) -> Iterator[str]:
        return (k for k, _ in self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ParamSet):
            return NotImplemented
        return self.problem == other.problem and self._items == other._items

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self._items)
        return f"ParamSet({self.problem!r}, {inner})"

    def replace(self, **changes: Any) -> ParamSet:
        """A copy with some values changed (validated again by the problem)."""
        return PROBLEMS[self.problem].values(**{**dict(self._items), **changes})


@dataclass(frozen=True)
class Problem:
    """A problem and the parameters it takes (with its own defaults)."""

    name: str
    title: str
    params: tuple[Param, ...]
    reference: str = ""
    doc: str = field(default="", compare=False)

    def __getitem__(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(f"problem {self.name!r} has no parameter {name!r}")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.params}

    def values(self, **given: Any) -> ParamSet:
        """Validate ``given`` (defaults fill the rest) into a frozen :class:`ParamSet`.

        Raises ``ValueError`` on an unknown name or an invalid value.
        """
        unknown = sorted(set(given) - set(self.names))
        if unknown:
            raise ValueError(
                f"{self.name} takes {', '.join(self.names)}; unknown: {', '.join(unknown)}"
            )
        out = {}
        for p in self.params:
            v = given.get(p.name, p.default)
            out[p.name] = v if v is None else p.check(v)
        return ParamSet(self.name, out)


#: The catalogue of parameters (part 2 notation unless stated).
PARAMETERS: dict[str, Param] = {
    p.name: p
    for p in [
        Param("gamma", default=0.9, bounds=(0.0, 1.0), step=0.005,
              label="γ (flux asymmetry)", symbol="γ", equation="(3.4), part 2",
              doc="Cubic asymmetry parameter; γ > 1/2 makes −F non-convex."),
        Param("phi0", default=0.5, bounds=(0.0, 1.0), step=0.005,
              label="φ₀ (inflow concentration)", symbol="φ₀", equation="(5.1), part 2",
              doc="Homogeneous inflow concentration of small particles."),
        Param("psiA", default=0.5, bounds=(0.0, 1.0), step=0.005,
              label="ψ_A (interface height)", symbol="ψ_A", equation="(6.1), part 2",
              doc="Height of the normally graded inflow discontinuity."),
        Param("Sr", default=0.5, bounds=(1e-6, 1e6), soft=(0.05, 2.0),
              step=0.01, label="S_r (segregation number)", symbol="S_r",
              equation="(2.18), part 2", doc="Non-dimensional segregation number."),
        Param("Dr", default=0.0, bounds=(0.0, 1e3), soft=(0.0, 0.05), step=0.0005,
              label="D_r (diffusive remixing)", symbol="D_r", equation="(2.18), part 2",
              doc="Non-dimensional diffusion number; 0 is the exact hyperbolic limit."),
        Param("r", default=2.0, bounds=(1.0, 100.0), soft=(1.0, 10.0), step=0.1,
              label="r (Tunuguntla size ratio)", symbol="ŝ^a", equation="(1.19), part 1",
              doc="Tunuguntla flux ratio r = ŝ^a ≥ 1."),
        Param("alpha", default=0.5, bounds=(0.0, 1.0), open_hi=True, soft=(0.0, 0.99),
              step=0.01, label="α (linear profile: basal slip)", symbol="α",
              equation="(2.40), part 4", doc="Linear profile u = α + 2(1−α)z."),
        Param("beta", default=3.3, bounds=(0.0, 700.0), open_lo=True, soft=(0.1, 20.0),
              step=0.1, label="β (exponential profile)", symbol="β",
              equation="(6.30), part 2", doc="Exponential profile u = β e^{βz}/(e^β − 1)."),
        Param("family", kind="choice", default="cubic",
              choices=("quadratic", "cubic", "quartic", "tunuguntla"),
              label="Flux family", symbol="F", equation="§3, part 2",
              doc="Segregation flux family: cubic (3.4), quadratic (2.14), …"),
        Param("profile", kind="choice", default="bagnold",
              choices=("bagnold", "linear", "exponential", "plug"),
              label="Velocity profile u(z)", symbol="u", equation="(4.2), part 2",
              doc="Profile of the map (4.2)."),
        # -- flux parameters beyond γ ----------------------------------------------------
        Param("kappa", default=0.9, bounds=(0.0, 1.0), step=0.005,
              label="κ (flux asymmetry)", symbol="κ", equation="(3.5), part 3",
              doc="The cubic asymmetry of part 3 (γ of part 2)."),
        # -- shear box (part 3) ---------------------------------------------------------
        Param("Phi", default=0.5, bounds=(0.0, 1.0), step=0.005,
              label="Φ (small-particle fraction)", symbol="Φ", equation="§3.2, part 3",
              doc="Depth-averaged small-particle fraction of the shear box."),
        Param("theta_max", default=30.0, bounds=(0.0, 90.0), open_lo=True, open_hi=True,
              soft=(5.0, 60.0), step=0.5, unit="deg",
              label="θ_max (shear-box angle)", symbol="θ_max", equation="fig. 5, part 3",
              doc="Largest shear-box angle; the box height is 1/tan θ_max."),
        # -- breaking wave (part 4) -----------------------------------------------------
        Param("Hup", default=0.9, bounds=(0.0, 1.0), step=0.005,
              label="H_up (upstream interface)", symbol="H_up", equation="(1.13), part 4",
              doc="Height of the upstream interface of the wave."),
        Param("Hdown", default=0.1, bounds=(0.0, 1.0), step=0.005,
              label="H_down (downstream interface)", symbol="H_down", equation="(1.13), part 4",
              doc="Height of the downstream interface (< H_up)."),
        # -- coordinates and positions --------------------------------------------------
        Param("xi", bounds=(0.0, 1e6), soft=(0.0, 10.0), step=0.01,
              label="ξ (downstream distance)", symbol="ξ", equation="(4.2), part 2",
              doc="Downstream distance of a march or a profile section."),
        Param("psi", bounds=(0.0, 1.0), step=0.005, label="ψ (depth-integrated flux)",
              symbol="ψ", equation="(4.2), part 2", doc="Streamfunction coordinate."),
        Param("z", bounds=(0.0, 1.0), step=0.005, label="z (height)", symbol="z",
              equation="(4.2), part 2", doc="Non-dimensional height."),
        Param("x", bounds=(-1e6, 1e6), step=0.01, label="x (downstream position)",
              symbol="x", equation="(4.2), part 2", doc="Physical downstream position."),
        Param("t", bounds=(0.0, 1e6), soft=(0.0, 10.0), step=0.01, label="t (time)",
              symbol="t̂", equation="(3.2), part 3", doc="Final time of a time-dependent solve."),
        # -- resolution and the finite-volume method ------------------------------------
        Param("n", kind="integer", default=101, bounds=(2, 10**7), soft=(2, 2000), step=1,
              label="N (points or cells)", symbol="N",
              doc="Points of a profile or cells across the depth."),
        Param("nx", kind="integer", bounds=(4, 10**7), soft=(4, 4000), step=1,
              label="N_x (x cells)", symbol="N_x", doc="Cells along x (2D solve)."),
        Param("cfl", bounds=(0.0, 1.0), open_lo=True, step=0.01, label="CFL number",
              symbol="ν", doc="Courant number; each scheme has its own upper limit."),
        Param("scheme", kind="text", default="muscl-vanleer", label="Scheme",
              doc="godunov, muscl-<limiter>[-rk3] or hancock-minmod."),
        Param("max_work", default=2e8, bounds=(1.0, 1e13), label="Work limit",
              doc="Limit of the estimated work of one computation (segcore.budget)."),
        Param("ratio", bounds=(0.0, 1e6), open_lo=True, label="ξ_C/ξ_B (measured)",
              symbol="ξ_C/ξ_B", equation="(6.28)–(6.29), part 2",
              doc="Measured ratio used to estimate γ (§6.3, part 2)."),
        # -- the cone of part 5 (laboratory units) --------------------------------------
        Param("Q", bounds=(1e-3, 1e5), soft=(10.0, 200.0), unit="cm³/s",
              label="Q (volume flux)", symbol="Q", equation="(5.58), part 5",
              doc="Volume flux out of the gate."),
        Param("zeta", bounds=(0.0, 90.0), open_lo=True, open_hi=True, unit="deg",
              label="ζ (cone inclination)", symbol="ζ", equation="Table A, part 5"),
        Param("zeta1", bounds=(0.0, 90.0), open_lo=True, open_hi=True, unit="deg",
              label="ζ₁ (friction angle)", symbol="ζ₁", equation="Table A, part 5"),
        Param("zeta2", bounds=(0.0, 90.0), open_lo=True, open_hi=True, unit="deg",
              label="ζ₂ (friction angle)", symbol="ζ₂", equation="Table A, part 5"),
        Param("zeta3", bounds=(0.0, 90.0), open_lo=True, open_hi=True, unit="deg",
              label="ζ₃ (friction angle)", symbol="ζ₃", equation="Table A, part 5"),
        Param("L", bounds=(1e-3, 1e4), unit="mm", label="𝓛 (friction length scale)",
              symbol="𝓛", equation="Table A, part 5"),
        Param("d", bounds=(1e-3, 100.0), unit="mm", label="d (grain size)", symbol="d",
              equation="Table A, part 5"),
        Param("cone_beta", bounds=(1e-3, 10.0), label="β (Pouliquen coefficient)",
              symbol="β", equation="Table A, part 5"),
        Param("nu", bounds=(0.0, 1.0), open_lo=True, label="ν (solids fraction)",
              symbol="ν", equation="Table A, part 5"),
        Param("radius", bounds=(1e-3, 1e5), unit="mm", label="r (radius from the apex)",
              symbol="r", equation="(5.58), part 5"),
        Param("h_crit", bounds=(1e-4, 1e3), unit="mm", label="h_crit (critical height)",
              symbol="h_crit", equation="erratum 1, part 5"),
        Param("r0", bounds=(1e-2, 1e4), unit="mm", label="r₀ (gate radius)", symbol="r₀",
              equation="§5.4, part 5"),
        Param("V", bounds=(1e-3, 1e7), unit="cm³", label="V (hopper volume)", symbol="V",
              equation="§5.4, part 5"),
        Param("t_cone", bounds=(0.0, 1e4), open_lo=True, unit="s", label="t (simulated time)",
              symbol="t", equation="§5.4, part 5"),
        Param("dt_out", bounds=(1e-4, 1e4), unit="s", label="Δt_out (snapshot interval)"),
        Param("level", default=0.95, bounds=(0.0, 1.0), open_lo=True, open_hi=True,
              label="Confidence level"),
    ]
}  # fmt: skip

#: The problem registry (filled by :func:`register_problem`).
PROBLEMS: dict[str, Problem] = {}


def register_problem(
    name: str,
    title: str,
    params: Iterable[Param | str],
    reference: str = "",
    doc: str = "",
) -> Problem:
    """Register a problem; a ``str`` in ``params`` names a catalogue entry as it is."""
    ps = tuple(PARAMETERS[p] if isinstance(p, str) else p for p in params)
    prob = Problem(name, title, ps, reference, doc)
    PROBLEMS[name] = prob
    return prob


register_problem(
    "homogeneous", "Homogeneous inflow", ["gamma", "phi0", "Sr", "family"], "part 2 §5"
)
register_problem("graded", "Normally graded inflow", ["gamma", "psiA", "Sr", "family"], "part 2 §6")
register_problem(
    "shearbox",
    "Shear box",
    [
        "kappa",
        "Phi",
        PARAMETERS["Sr"].replace(default=0.03, soft=(0.005, 0.2), step=0.001),
        PARAMETERS["Dr"].replace(default=None),
        "family",
        PARAMETERS["r"].replace(default=None),
    ],
    "part 3 §3.2",
    "Segregation time (3.7)–(3.10) and the steady segregation–remixing profile (3.12).",
)

_WAVE: list[Param | str] = [
    "gamma",
    "family",
    PARAMETERS["r"].replace(default=None),
    PARAMETERS["alpha"].replace(default=None),
    PARAMETERS["profile"].replace(default="linear"),
    "Hup",
    "Hdown",
    PARAMETERS["Sr"].replace(default=1.0),
]
register_problem("breaking-wave", "Breaking size-segregation wave", _WAVE, "part 4 §2")
register_problem(
    "paths",
    "Particle paths through a breaking wave",
    [
        *_WAVE,
        Param("species", kind="choice", default="small", choices=("large", "small"),
              label="Species", doc="Which particles' paths."),
        PARAMETERS["z"].replace(name="z_enter", default=0.8, label="z (entry height)"),
        PARAMETERS["x"].replace(name="x_start", label="x (start line)"),
        PARAMETERS["n"].replace(default=100, bounds=(4, 10**7)),
    ],
    "part 4 §3",
)  # fmt: skip

_FV: list[Param | str] = [
    PARAMETERS["n"].replace(default=200),
    "scheme",
    "cfl",
    PARAMETERS["Dr"],
    PARAMETERS["Sr"].replace(default=1.0),
    "gamma",
    "family",
    PARAMETERS["r"].replace(default=None),
    "max_work",
]
register_problem("fv-homogeneous", "Finite volumes: homogeneous inflow",
                 [*_FV, "phi0", "xi"], "part 2 (4.3), §5")  # fmt: skip
register_problem("fv-graded", "Finite volumes: normally graded inflow",
                 [*_FV, "psiA", "xi"], "part 2 (4.3), §6")  # fmt: skip
register_problem("fv-shearbox", "Finite volumes: shear box",
                 [*_FV, "Phi", "t", "theta_max"], "part 3 (3.2)–(3.3)")  # fmt: skip
register_problem(
    "fv-breaking-wave",
    "Finite volumes: breaking-wave formation",
    [*_FV, "t", "nx", PARAMETERS["alpha"].replace(default=None), "Hup", "Hdown",
     PARAMETERS["profile"].replace(default="linear")],
    "part 4 (1.1)",
)  # fmt: skip

_MATERIAL = ["zeta", "zeta1", "zeta2", "zeta3", "L", "d", "cone_beta", "nu"]
register_problem(
    "cone",
    "Steady spreading on a cone",
    [PARAMETERS["Q"].replace(default=50.0), "radius", "h_crit", *_MATERIAL],
    "part 5 §5.3",
)
register_problem(
    "cone-sim",
    "Time-dependent spreading on a cone",
    [
        PARAMETERS["Q"].replace(default=50.0),
        PARAMETERS["t_cone"].replace(default=5.0),
        PARAMETERS["n"].replace(default=200, bounds=(20, 200_000)),
        "r0",
        "V",
        PARAMETERS["dt_out"].replace(default=0.5),
        *_MATERIAL,
        "max_work",
    ],
    "part 5 §5.4",
)


# -- cone: the open questions of part 5 (bidisperse spreading, fingering onset) -----------------
#: Bidisperse spreading on a cone, (5.84)–(5.85), part 5 (CLI/URL units: cm³/s, s, degrees).
CONE_BIDISPERSE = register_problem(
    "cone-bidisperse",
    "Bidisperse spreading on a cone",
    [
        Param("Q", default=15.0, bounds=(0.0, 1e3), open_lo=True, soft=(5.0, 40.0), step=0.1,
              label="Q (cm³/s, gate flux)", symbol="Q", equation="(5.58), part 5", unit="cm³/s",
              doc="Volume flux of the mixture out of the gate."),
        Param("t_end", default=8.0, bounds=(0.0, 200.0), open_lo=True, soft=(1.0, 30.0),
              step=0.5, label="simulated time (s)", symbol="t", unit="s",
              doc="Simulated time."),
        Param("n", kind="integer", default=160, bounds=(20, 4000), soft=(50, 800), step=10,
              label="cells", doc="Number of radial cells."),
        PARAMETERS["phi0"].replace(default=0.7, label="φ₀ (small fraction of the gate flux)",
                                   equation="(5.84), part 5",
                                   doc="Volume fraction of small grains in the hopper mix "
                                       "(§5.5: 70% glass beads)."),
        PARAMETERS["alpha"].replace(default=0.0, equation="(5.81), part 5",
                                    label="α (linear profile: 0 simple shear, 1 plug)"),
        Param("dzeta", default=2.0, bounds=(0.0, 5.0), soft=(0.0, 5.0), step=0.05,
              label="ζ^l − ζ^s (deg, large-grain friction excess)", symbol="Δζ",
              equation="(5.85), part 5", unit="deg",
              doc="Added to ζ₁, ζ₂, ζ₃ of Table A for the large phase, so μ^l > μ^s."),
    ],
    "part 5 §5.5",
)  # fmt: skip

#: Seeded azimuthal modes on the (r, θ) solver, §5.3.3 hypothesis (after Malloggi et al.).
CONE_FINGERING = register_problem(
    "cone-fingering",
    "Fingering onset on a cone",
    [
        Param("Q", default=12.97, bounds=(0.0, 1e3), open_lo=True, soft=(5.0, 40.0), step=0.01,
              label="Q (cm³/s, gate flux)", symbol="Q", equation="(5.63), part 5",
              unit="cm³/s", doc="Volume flux out of the gate (run 26 of Table B: 12.97)."),
        Param("mode", kind="integer", default=44, bounds=(1, 400), soft=(4, 120), step=1,
              label="azimuthal mode number m (fingers round the cone)", symbol="m",
              doc="Seeded mode; Table B counts 40–69 fingers."),
        Param("amp", default=0.05, bounds=(0.0, 0.5), open_lo=True, soft=(0.005, 0.2),
              step=0.005, label="seed amplitude (relative)", symbol="ε",
              doc="Relative amplitude of the seeded thickness modulation."),
        Param("n", kind="integer", default=80, bounds=(20, 1000), soft=(40, 300), step=10,
              label="radial cells", doc="Radial cells of the (r, θ) solver."),
        Param("n_theta", kind="integer", default=8, bounds=(4, 128), soft=(4, 64), step=1,
              label="azimuthal cells per wavelength", doc="θ-cells across one wavelength."),
    ],
    "part 5 §5.3.3",
)  # fmt: skip

#: One seeding time of :func:`segcore.cone.fingering.seeded_growth` (the CLI takes 1 to 12).
FINGERING_T_SEED = Param(
    "t_seed", default=1.0, bounds=(0.0, 60.0), open_lo=True, soft=(0.25, 8.0), step=0.25,
    label="seeding time", symbol="t_s", unit="s",
    doc="Time of the axisymmetric run at which the azimuthal mode is seeded.",
)  # fmt: skip
#: The time a seeded mode is followed on the (r, θ) solver.
FINGERING_WINDOW = Param(
    "window", default=0.5, bounds=(0.05, 20.0), soft=(0.2, 2.0), step=0.05,
    label="time followed after a seed", unit="s",
    doc="Length of the (r, θ) run after each seed; its growth rate is fitted over it.",
)  # fmt: skip


# -- the explorer's scene parameters --------------------------------------------------------
# Each scene of the explorer (``app/scenes``) that has parameters of its own declares them
# here as the problem ``explorer/<scene slug>``; a parameter that shares a catalogue name
# (``Sr``, ``gamma``, ``alpha``) is a ``replace``d copy with the scene's own default and range.
# The explorer's URL keys of these parameters are ``<scene slug>.<name>`` (docs/url.md).

_P = PARAMETERS

register_problem("explorer/flux", "Flux functions (scene)", [
    Param("probe", default=0.85, bounds=(0.0, 1.0), step=0.005,
          label="probe concentration φ (chords)", symbol="φ", equation="fig. 7b, part 4",
          doc="Concentration whose chords to 0 and 1 are drawn."),
    Param("paper", kind="boolean", default=True,
          label="the paper's curves: γ = 0.35, 0.9 and the quadratic (figs 3a, 4)",
          equation="figs 3a, 4, part 2", doc="Draw the thesis's reference curves too."),
])  # fmt: skip

#: The station of the inflow scenes' profile plot: the diffusive (D_r > 0) and the exact
#: D_r = 0 profiles are compared there (shared by both inflow scenes, one declaration).
_STATION = Param(
    "station",
    default=2.0,
    bounds=(0.0, 1e3),
    soft=(0.0, 12.0),
    step=0.05,
    label="profile station x (D_r > 0)",
    symbol="x",
    equation="(4.2), part 2",
    doc="Downstream position of the profile plot of the diffusive overlay.",
)

register_problem("explorer/homogeneous", "Homogeneous inflow (scene)", [_STATION])

register_problem("explorer/graded", "Normally graded inflow (scene)", [
    Param("ratio", default=1.86, bounds=(0.0, 1e6), open_lo=True, soft=(1.0, 4.0), step=0.01,
          label="measured ratio ξ_C/ξ_B", symbol="ξ_C/ξ_B", equation="(6.31), part 2",
          doc="Measured ratio inverted for γ by the §6.3 estimator."),
    _STATION,
])  # fmt: skip

register_problem("explorer/cone", "Cone spreading (scene)", [
    # defaults: Table A of part 5 (segcore.cone.material.table_a_material; a test checks)
    Param("Q", default=20.0, bounds=(0.0, 1e3), open_lo=True, soft=(5.0, 40.0), step=0.1,
          label="Q (cm³/s, gate flux)", symbol="Q", equation="(5.58), part 5"),
    Param("zeta", default=28.6, bounds=(0.0, 90.0), open_lo=True, open_hi=True,
          soft=(25.5, 33.5), step=0.05, label="ζ (deg, cone slope)", symbol="ζ",
          equation="(5.57), part 5"),
    Param("zeta1", default=23.25, bounds=(0.0, 90.0), open_lo=True, open_hi=True,
          soft=(18.0, 28.0), step=0.05, label="ζ₁ (deg)", symbol="ζ₁", equation="Table A"),
    Param("zeta2", default=33.69, bounds=(0.0, 90.0), open_lo=True, open_hi=True,
          soft=(29.0, 40.0), step=0.05, label="ζ₂ (deg)", symbol="ζ₂", equation="Table A"),
    Param("zeta3", default=25.21, bounds=(0.0, 90.0), open_lo=True, open_hi=True,
          soft=(20.0, 28.0), step=0.05, label="ζ₃ (deg)", symbol="ζ₃", equation="Table A"),
    Param("L_mm", default=0.5, bounds=(0.0, 10.0), open_lo=True, soft=(0.1, 1.5), step=0.01,
          label="𝓛 (mm)", symbol="𝓛", equation="Table A", unit="mm"),
    Param("d_mm", default=0.225, bounds=(0.0, 10.0), open_lo=True, soft=(0.05, 1.0), step=0.005,
          label="d (mm, grain size)", symbol="d", equation="Table A", unit="mm"),
    Param("beta_f", default=0.136, bounds=(0.0, 10.0), open_lo=True, soft=(0.05, 0.5),
          step=0.001, label="β (flow rule)", symbol="β", equation="Table A"),
    Param("nu", default=0.55, bounds=(0.0, 1.0), open_lo=True, soft=(0.4, 0.65), step=0.005,
          label="ν (solids fraction)", symbol="ν", equation="Table A"),
    Param("r0_mm", default=39.5, bounds=(0.0, 1e3), open_lo=True, soft=(31.5, 45.0), step=0.5,
          label="gate radius r₀ (mm)", symbol="r₀", equation="§5.4", unit="mm"),
    Param("sim_T", default=20.0, bounds=(0.0, 1e3), open_lo=True, soft=(1.0, 40.0), step=0.5,
          label="simulated time (s)", symbol="t", equation="(5.73)–(5.74)", unit="s"),
    Param("sim_n", kind="integer", default=200, bounds=(2, 5000), soft=(50, 800), step=1,
          label="cells", doc="Cells of the axisymmetric simulation."),
])  # fmt: skip

register_problem("explorer/solver-lab", "Solver lab (scene)", [
    Param("problem", kind="choice", default="homogeneous", choices=("homogeneous", "graded"),
          label="problem", equation="part 2 §5–6"),
    _P["gamma"].replace(label="γ (flux asymmetry)"),
    Param("value", default=0.8, bounds=(0.0, 1.0), step=0.005,
          label="φ₀ (homogeneous) or ψ_A (graded)", symbol="φ₀ | ψ_A",
          equation="(5.1), (6.1), part 2"),
    _P["Sr"].replace(label="S_r", bounds=(0.0, 100.0)),
    Param("xi", default=4.0, bounds=(0.0, 1e3), soft=(0.0, 12.0), step=0.05,
          label="ξ (downstream distance)", symbol="ξ", equation="(4.3), part 2"),
    # the names of segcore.numerics.schemes.SCHEME_NAMES (a test checks they agree)
    Param("scheme", kind="choice", default="muscl-vanleer",
          choices=("godunov", "muscl-minmod", "muscl-minmod-rk3", "muscl-vanleer",
                   "muscl-vanleer-rk3", "muscl-mc", "muscl-mc-rk3", "muscl-superbee",
                   "muscl-superbee-rk3", "hancock-minmod"), label="scheme"),
    Param("n", kind="integer", default=400, bounds=(2, 100_000), soft=(25, 6400), step=1,
          label="cells N"),
])  # fmt: skip

register_problem("explorer/shearbox", "Shear-box evolution (scene)", [
    Param("kappa", default=0.89, bounds=(0.0, 1.0), step=0.01, label="κ (asymmetry)",
          symbol="κ", equation="(3.2), part 3"),
    Param("Phi", default=0.5, bounds=(0.0, 1.0), step=0.01, label="Φ (small-particle fraction)",
          symbol="Φ", equation="(3.6), part 3"),
    _P["Sr"].replace(default=0.03, bounds=(0.0, 1e3), soft=(0.005, 0.2), step=0.001,
                     label="S_r"),
    Param("Pe", default=29.6, bounds=(0.0, 1e6), open_lo=True, soft=(0.1, 1e4), step=0.1,
          label="S_r/D_r (Péclet)", symbol="S_r/D_r", equation="(3.14), part 3"),
    Param("t_end", default=150.0, bounds=(0.0, 1e4), open_lo=True, soft=(10.0, 600.0), step=5.0,
          label="t̂ end (cycles)", symbol="t̂", equation="(3.2), part 3"),
    Param("n", kind="integer", default=80, bounds=(2, 5000), soft=(20, 400), step=1,
          label="cells"),
])  # fmt: skip

register_problem("explorer/wave-formation", "Breaking-wave formation (scene)", [
    _P["gamma"].replace(default=0.0, step=0.01, label="γ (flux asymmetry)"),
    _P["alpha"].replace(soft=(0.0, 0.95), label="α (basal slip)"),
    _P["Sr"].replace(default=1.0, bounds=(0.0, 1e3), soft=(0.2, 3.0), step=0.05, label="S_r"),
    Param("t_end", default=20.0, bounds=(0.0, 1e3), open_lo=True, soft=(1.0, 60.0), step=0.5,
          label="t end", symbol="t", equation="(1.1), part 4"),
    Param("n", kind="integer", default=40, bounds=(2, 2000), soft=(16, 128), step=1,
          label="cells in z"),
])  # fmt: skip

register_problem("explorer/breaking", "Breaking waves (scene)", [
    Param("Hup", default=0.9, bounds=(0.0, 1.0), step=0.01, label="H_up", symbol="H_up",
          equation="(2.16), part 4"),
    Param("Hdown", default=0.1, bounds=(0.0, 1.0), step=0.01, label="H_down",
          symbol="H_down", equation="(2.16), part 4"),
    Param("species", kind="choice", default="large", choices=("large", "small"),
          label="particle to launch", equation="(3.3), part 4"),
    Param("station", default=0.0, bounds=(-1e3, 1e3), soft=(-2.0, 2.0), step=0.01,
          label="profile station x (D_r > 0)", symbol="x", equation="(2.1), part 4",
          doc="Position in the wave frame of the profile plot of the diffusive overlay."),
])  # fmt: skip

del _P, _STATION
