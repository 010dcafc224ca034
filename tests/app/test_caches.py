"""The explorer's shared caches: every one is bounded, registered and observable.

Sessions share module-level memo caches of immutable results (``app/scenes/cache.py``); a
cache made with ``functools.lru_cache`` directly would be invisible to
:func:`~app.scenes.cache.cache_sizes`, so none may be.
"""

from __future__ import annotations

import importlib
import pkgutil
import re
from pathlib import Path

import app.scenes
from app.controls import Controls
from app.scenes.cache import CACHES, cache_sizes
from app.scenes.homogeneous import HomogeneousScene

APP = Path(app.scenes.__file__).resolve().parents[1]


def test_no_cache_of_the_explorer_bypasses_the_registry():
    users = [
        str(f.relative_to(APP))
        for f in APP.rglob("*.py")
        if f.name != "cache.py" and re.search(r"\blru_cache\b|\bfunctools\.cache\b", f.read_text())
    ]
    assert users == []


def test_every_shared_cache_is_registered_and_bounded():
    for mod in pkgutil.iter_modules(app.scenes.__path__):
        importlib.import_module(f"app.scenes.{mod.name}")
    sizes = cache_sizes()
    assert set(sizes) == set(CACHES)
    # the solution caches of each scene family are among them
    for name in ("inflow_cache.cached_solution", "breaking_data.cached_lines", "cache.cached_flux"):
        assert name in sizes
    for name, (n, bound) in sizes.items():
        assert 1 <= bound <= 4096, name
        assert 0 <= n <= bound, name


def test_cache_sizes_follow_the_sessions_work():
    before = cache_sizes()["inflow_cache.cached_solution"][0]
    scene = HomogeneousScene(Controls())
    scene.activate()
    scene.controls.phi0 = 0.4321  # a value no other test uses: one new solution
    after = cache_sizes()["inflow_cache.cached_solution"][0]
    bound = cache_sizes()["inflow_cache.cached_solution"][1]
    assert after >= min(before + 1, bound)
