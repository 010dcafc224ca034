"""The executable examples run, and the API reference lists every module of segcore."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def test_there_is_an_example_per_part_of_the_thesis():
    names = " ".join(p.stem for p in EXAMPLES)
    for part in ("flux", "homogeneous", "graded", "shear_box", "breaking_waves", "finite", "cone"):
        assert part in names


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs(script: Path, tmp_path: Path) -> None:
    """Each example runs to completion (its own asserts check the thesis's values)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, env=env, capture_output=True, text=True,
        timeout=300,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip()
    assert not list(tmp_path.iterdir()), "examples write nothing"


def _modules() -> set[str]:
    out = set()
    for f in (ROOT / "segcore").rglob("*.py"):
        parts = f.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__main__":
            continue
        out.add(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return out


def test_api_reference_lists_every_module():
    text = "\n".join(p.read_text() for p in (ROOT / "docs" / "api").glob("*.md"))
    listed = set(re.findall(r"automodule:: (\S+)", text))
    missing = sorted(_modules() - listed)
    assert not missing, f"run python docs/gen_api.py to list {missing}"


def test_examples_page_includes_every_example():
    text = (ROOT / "docs" / "examples.md").read_text()
    for p in EXAMPLES:
        assert f"../examples/{p.name}" in text
