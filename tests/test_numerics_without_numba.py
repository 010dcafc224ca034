"""segcore without the compiled path: numba made unimportable in a fresh interpreter.

The numba kernels are optional (``pip install 'segcore[fast]'``).  Here a subprocess starts with
``sys.modules["numba"] = None`` (every ``import numba`` then raises ``ImportError``), so
:mod:`segcore.numerics.kernels` takes its fallback branch.  The CLI must run on the numpy
path, say so, and give the same profile as the compiled path in this process (identical at
D_r = 0, within 1e-14 with diffusion: the kernels are the same algorithm, the tridiagonal solve
rounds differently).
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from segcore.numerics import kernels

PRELUDE = "import sys; sys.modules['numba'] = None; from segcore.cli import main; "

CASES = [
    ["solve", "homogeneous", "--gamma", "0.9", "--phi0", "0.5", "--xi", "0.3", "--n", "64"],
    ["solve", "graded", "--gamma", "0.9", "--psiA", "0.4", "--xi", "0.3", "--n", "64",
     "--Dr", "0.01"],
    ["solve", "shearbox", "--kappa", "0.9", "--Phi", "0.5", "--Dr", "0.05", "--t", "0.2",
     "--n", "32"],
]  # fmt: skip


def run_without_numba(argv: list[str]) -> dict:
    code = PRELUDE + f"sys.exit(main({argv + ['--json']!r}))"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-800:]
    return json.loads(r.stdout)


def test_kernels_module_falls_back_without_numba():
    code = (
        "import sys; sys.modules['numba'] = None; from segcore.numerics import kernels; "
        "print(kernels.HAVE_NUMBA, kernels.backend())"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False", "numpy"]


@pytest.mark.parametrize("argv", CASES, ids=lambda a: a[1])
def test_cli_runs_on_numpy_and_matches_the_compiled_path(argv, capsys, monkeypatch):
    d = run_without_numba(argv)
    assert d["backend"] == "numpy"
    if not kernels.HAVE_NUMBA:
        pytest.skip("numba is not installed here: no compiled path to compare with")
    from segcore.cli import main

    monkeypatch.setenv("SEGCORE_KERNELS", "numba")
    assert main([*argv, "--json"]) == 0
    ref = json.loads(capsys.readouterr().out)
    assert ref["backend"] == "numba"
    got, want = np.array(d["profile"]["phi"]), np.array(ref["profile"]["phi"])
    assert got.shape == want.shape and got.size >= 32
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-14)
