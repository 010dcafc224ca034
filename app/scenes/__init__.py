"""The explorer's scene registry.

A scene is a :class:`~app.scenes.base.Scene` (a ``pn.viewable.Viewer``) built from the
session's shared :class:`~app.controls.Controls`.  The shell shows one tab per entry of
:data:`SCENES`, in order, builds a scene only when its tab is first opened, and lets only
the visible scene compute.

Adding a scene is one line here, pointing at ``"module:Class"`` (imported lazily, so a
scene whose module fails to import shows an error in its own tab and does not take the
explorer down)::

    SceneSpec("waves", "Breaking waves", "app.scenes.waves:WavesScene"),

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

    ``factory`` is either a ``"package.module:ClassName"`` string (imported on first use)
    or a callable ``factory(controls) -> Scene``.
    """

    slug: str
    title: str
    factory: str | Callable[..., Any]

    def load(self) -> Callable[..., Any]:
        """The factory callable (importing its module if needed)."""
        if callable(self.factory):
            return self.factory
        module, _, name = self.factory.partition(":")
        return getattr(importlib.import_module(module), name)


#: The scenes of the explorer, in tab order.
SCENES: list[SceneSpec] = [
    SceneSpec("flux", "Flux functions", "app.scenes.flux:FluxScene"),
    SceneSpec("homogeneous", "Homogeneous inflow", "app.scenes.homogeneous:HomogeneousScene"),
    SceneSpec("graded", "Normally graded inflow", "app.scenes.graded:GradedScene"),
    SceneSpec("cone", "Cone spreading", "app.scenes.cone:ConeScene"),
    SceneSpec("solver-lab", "Solver lab", "app.scenes.solver_lab:SolverLabScene"),
    SceneSpec("shearbox", "Shear-box evolution", "app.scenes.shearbox_evolution:ShearBoxScene"),
    SceneSpec(
        "wave-formation", "Breaking-wave formation", "app.scenes.wave_formation:WaveFormationScene"
    ),
    SceneSpec("breaking", "Breaking waves", "app.scenes.breaking:BreakingScene"),
    SceneSpec("fit", "Fit your data", "app.scenes.fit:FitScene"),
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
