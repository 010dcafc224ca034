"""The solver scenes implement every hook of the BackgroundSolve contract (SolverHooks)."""

from __future__ import annotations

import pytest

from app.scenes.shearbox_evolution import ShearBoxScene
from app.scenes.solver_common import BackgroundSolve, SolverHooks
from app.scenes.solver_lab import SolverLabScene
from app.scenes.wave_formation import WaveFormationScene

HOOKS = ("job_key", "job", "show_result")


def test_hooks_are_declared_abstract():
    assert all(getattr(BackgroundSolve, h).__isabstractmethod__ for h in HOOKS)


@pytest.mark.parametrize("cls", [ShearBoxScene, SolverLabScene, WaveFormationScene])
def test_every_solver_scene_overrides_each_hook(cls):
    for h in HOOKS:
        impl = getattr(cls, h)
        assert impl is not getattr(BackgroundSolve, h), f"{cls.__name__}.{h} not implemented"
        assert not getattr(impl, "__isabstractmethod__", False)
    assert issubclass(cls, SolverHooks)  # structural check of the protocol
