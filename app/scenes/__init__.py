"""The explorer's scene registry.

A scene is a :class:`~app.scenes.base.Scene` (a ``pn.viewable.Viewer``) built from the
session's shared :class:`~app.controls.Controls`.  The shell shows one tab per entry of
:data:`SCENES`, in order, builds a scene only when its tab is first opened, and lets only
the visible scene compute.

Adding a scene is one line here, pointing at ``"module:Class"`` (imported lazily, so a
scene whose module fails to import shows an error in its own tab and does not take the
explorer down)::

    SceneSpec("waves", "Breaking waves", ".waves:WavesScene"),

See :mod:`app.scenes.base` for the contract (``watch``, ``_build``, ``update``, ``presets``,
``sidebar``).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["SceneSpec", "SCENES", "scene_spec", "register_scene"]


@dataclass(frozen=True)
class SceneSpec:
    """One entry of the registry: URL slug, tab title, and the scene factory.

    ``factory`` is either a ``"module:ClassName"`` string (imported on first use) or a
    callable ``factory(controls) -> Scene``.  A module name starting with ``.`` is relative
    to this package (``".flux:FluxScene"``), which works however the explorer was loaded
    (as the ``app`` package in tests and scripts, or as the package the Bokeh server makes of
    the ``app/`` directory); ``".x"`` is read as ``".x"`` for the same reason.
    """

    slug: str
    title: str
    factory: str | Callable[..., Any]

    def load(self) -> Callable[..., Any]:
        """The factory callable (importing its module if needed)."""
        if callable(self.factory):
            return self.factory
        module, _, name = self.factory.partition(":")
        if module.startswith("app.scenes."):
            module = module[len("app.scenes") :]
        return getattr(importlib.import_module(module, package=__name__), name)


#: The scenes of the explorer, in tab order.
SCENES: list[SceneSpec] = [
    SceneSpec("flux", "Flux functions", ".flux:FluxScene"),
    SceneSpec("homogeneous", "Homogeneous inflow", ".homogeneous:HomogeneousScene"),
    SceneSpec("graded", "Normally graded inflow", ".graded:GradedScene"),
    SceneSpec("cone", "Cone spreading", ".cone:ConeScene"),
    SceneSpec("solver-lab", "Solver lab", ".solver_lab:SolverLabScene"),
    SceneSpec("shearbox", "Shear-box evolution", ".shearbox_evolution:ShearBoxScene"),
    SceneSpec("wave-formation", "Breaking-wave formation", ".wave_formation:WaveFormationScene"),
    SceneSpec("breaking", "Breaking waves", ".breaking:BreakingScene"),
    SceneSpec("fit", "Fit your data", ".fit:FitScene"),
]


def register_scene(slug: str, title: str, factory: str | Callable[..., Any]) -> SceneSpec:
    """Append a scene at run time (e.g. from a plug-in); returns its spec."""
    if any(s.slug == slug for s in SCENES):
        raise ValueError(f"scene slug {slug!r} is already registered")
    spec = SceneSpec(slug, title, factory)
    SCENES.append(spec)
    return spec


def scene_spec(slug: str) -> SceneSpec:
    """The registered spec called ``slug``."""
    for s in SCENES:
        if s.slug == slug:
            return s
    raise ValueError(f"scene must be one of {[s.slug for s in SCENES]}, got {slug!r}")
