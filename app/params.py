"""The explorer's widget parameters, built from the declarations of :mod:`segcore.params`.

Every parameter of :class:`~app.controls.Controls` and of a scene is made by
:func:`widget_param` from one :class:`segcore.params.Param` (Gajjar 2016 notation: γ (3.4),
φ₀ (5.1), S_r (2.18) of part 2, …), so its default, slider range, step and label are those
of the declaration.

Bounds, one rule for every widget: a number or an integer widget has **no hard bounds**.
The slider spans the declaration's soft range; a value typed into the text box (any finite
or non-finite number) reaches ``segcore``'s validation, which raises a ``ValueError`` naming
the parameter and its range, and the scene shows that message (the previous plots stay).
URL values are stricter: they are parsed and checked against the declaration's hard bounds
before they reach a widget (:mod:`app.urlstate`).

:data:`APP_PARAMETERS` declares the few parameters that belong to the explorer only (display
options, how many characteristics are drawn); they are declarations of the same kind.
"""

from __future__ import annotations

from typing import Any

import param

from segcore.params import PROBLEMS, Param, Problem

__all__ = ["APP_PARAMETERS", "widget_param", "scene_problem"]

#: Parameters of the explorer itself (not of a computation).
APP_PARAMETERS: dict[str, Param] = {
    p.name: p
    for p in [
        Param("projector", kind="boolean", default=False,
              label="Projector mode (large fonts, thick lines)"),
        Param("svg", kind="boolean", default=False, label="Save plots as SVG (vector)"),
        Param("n_characteristics", kind="integer", default=24, bounds=(0, 80), step=1,
              label="characteristics drawn"),
        Param("normalised", kind="boolean", default=True,
              label="ratio normalised by (1 − ψ_A)/ψ_A, as (6.31)"),
    ]
}  # fmt: skip


def _doc(decl: Param) -> str:
    parts = [decl.doc or decl.label]
    if decl.equation:
        parts.append(f"({decl.equation})")
    return " ".join(p for p in parts if p)


def widget_param(decl: Param, **overrides: Any) -> param.Parameter:
    """The ``param`` parameter of a widget for the declaration ``decl``.

    Parameters
    ----------
    decl : segcore.params.Param
        The declaration (kind number, integer, boolean or choice).
    **overrides
        Extra keyword arguments of the ``param`` constructor (``precedence``, ``label``, …).

    Returns
    -------
    param.Number, param.Integer, param.Boolean or param.Selector
        Numbers and integers without hard bounds (see the module docstring), spanning the
        declaration's soft bounds with its step.
    """
    kw: dict[str, Any] = {"label": decl.label or decl.name, "doc": _doc(decl)}
    if decl.kind in ("number", "integer"):
        lo, hi = decl.soft_bounds
        if lo is not None and hi is not None:
            kw["softbounds"] = (lo, hi)
        if decl.step is not None:
            kw["step"] = decl.step if decl.kind == "number" else max(1, int(decl.step))
        kw.update(overrides)
        if decl.kind == "number":
            return param.Number(float(decl.default), bounds=None, **kw)
        return param.Integer(int(decl.default), bounds=None, **kw)
    kw.update(overrides)
    if decl.kind == "boolean":
        return param.Boolean(bool(decl.default), **kw)
    if decl.kind == "choice":
        return param.Selector(default=decl.default, objects=list(decl.choices), **kw)
    raise ValueError(f"{decl.name}: no widget for parameters of kind {decl.kind!r}")


def scene_problem(slug: str) -> Problem:
    """The declarations of the scene ``slug``'s own parameters (``explorer/<slug>``)."""
    return PROBLEMS[f"explorer/{slug}"]
