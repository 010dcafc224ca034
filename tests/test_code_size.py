"""Every function of segcore (the numerics kernels included) is shorter than 100 lines."""

from __future__ import annotations

import ast
from pathlib import Path

import segcore

ROOT = Path(segcore.__file__).parent


def test_no_function_over_100_lines():
    long = []
    for f in sorted(ROOT.rglob("*.py")):
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = node.end_lineno - node.lineno + 1
                if n >= 100:
                    long.append(f"{f.relative_to(ROOT)}:{node.lineno} {node.name} ({n} lines)")
    assert not long, "\n".join(long)
