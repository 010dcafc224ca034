"""Every function of segcore (the numerics kernels included) and of the explorer (app/) is
shorter than 100 lines (issue 11 for app/)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import segcore

#: segcore as imported, and the explorer's sources next to the tests (app/ imports Panel)
ROOTS = {
    "segcore": Path(segcore.__file__).parent,
    "app": Path(__file__).resolve().parents[1] / "app",
}


@pytest.mark.parametrize("name", list(ROOTS))
def test_no_function_over_100_lines(name):
    root = ROOTS[name]
    long = []
    for f in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = node.end_lineno - node.lineno + 1
                if n >= 100:
                    long.append(f"{f.relative_to(root)}:{node.lineno} {node.name} ({n} lines)")
    assert long == [] and any(root.rglob("*.py")), "\n".join(long)
