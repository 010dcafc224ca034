"""Fuzzing of every ``segcore`` subcommand with hostile option values.

The subcommands and their options are enumerated from :func:`segcore.cli.build_parser`, so a
new subcommand or option is fuzzed without a change here.  Each case starts from a cheap valid
command line of the subcommand and replaces one or two option values by hostile ones (NaN, ±inf,
±1e308, 1e-320, 0, negatives, booleans, huge integers, empty strings, paths that are directories
or missing).  The contract checked for every case:

- it ends within :data:`TIMEOUT` seconds of CPU time (the cost of a call; the wall-clock
  time also depends on how loaded the machine is, so it is only bounded loosely, by
  :data:`WALL`);
- exit 0 with finite JSON on stdout (``--json``), or exit 2 with exactly ONE line on stderr
  that names the fuzzed option (or the parameter it feeds);
- never a traceback, never the internal-error exit 70.

Most cases run in-process (``segcore.cli.main(argv)``, a ``signal.alarm`` per call); a
smaller sample runs in a subprocess under ``RLIMIT_AS`` = 1 GiB, for the memory bound.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import resource
import signal
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from segcore.cli import build_parser, main

#: CPU seconds one call may take.
TIMEOUT = 30
#: Wall-clock seconds after which a call counts as hung (generous: shared, loaded machines).
WALL = 600
#: The memory bound of the subprocess sample.
MEMORY = 1 << 30

#: A cheap valid command line per subcommand (``{tmp}`` is a temporary directory).  A new
#: subcommand without an entry here is fuzzed from its required options alone.
BASE = {
    "flux": ["--gamma", "0.5", "--json"],
    "homogeneous": ["--gamma", "0.9", "--phi0", "0.5", "--at-xi", "0.5", "--n", "11", "--json"],
    "graded": ["--gamma", "0.9", "--psiA", "0.5", "--at-xi", "0.5", "--n", "11", "--json"],
    "shearbox": ["--kappa", "0.9", "--Phi", "0.5", "--Dr", "0.1", "--n", "11", "--json"],
    "map": ["--profile", "bagnold", "--z", "0.5", "--json"],
    "breaking-wave": ["--gamma", "0.9", "--alpha", "0.5", "--at-x", "0", "--n", "11", "--json"],
    "paths": ["--gamma", "0.9", "--alpha", "0.5", "--species", "small", "--z-enter", "0.8",
              "--n", "8", "--json"],
    "solve": ["homogeneous", "--gamma", "0.9", "--phi0", "0.5", "--xi", "0.05", "--n", "16",
              "--json"],
    "sweep": ["homogeneous", "--gamma", "0.9", "--phi0", "0.5", "--xi", "0.05", "--n", "8",
              "--out", "{tmp}/sweep.csv", "--dry-run", "--json"],
    "cone-fit": ["--json"],
    "cone": ["--Q", "50", "--json"],
    "cone-sim": ["--Q", "50", "--t", "0.2", "--n", "40", "--json"],
    "cone-bidisperse": ["--Q", "15", "--t-end", "0.4", "--n", "40", "--json"],
    "cone-fingering": ["--n", "40", "--t-seed", "0.3", "--window", "0.1", "--json"],
    "fit homogeneous": ["--data", "{data}/fit_example_homogeneous.csv", "--boot", "0",
                        "--grid", "3", "--json"],
    "fit graded": ["--data", "{data}/fit_example_graded.csv", "--boot", "0", "--grid", "3",
                   "--json"],
}  # fmt: skip
#: Where ``{data}`` points: the example data sets shipped with segcore.
DATA = str(Path(__file__).resolve().parents[1] / "segcore" / "data")

HOSTILE = [
    "nan", "-nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "-1e-320", "0", "-0", "-1",
    "-1e-2", "1e400", "true", "False", "1" + "0" * 40, "-" + "9" * 40, "", " ", "0x10",
    "1_0", "abc", "1e8", "100000", "{tmp}", "{tmp}/missing/out.csv", "/dev/full",
    "linear:nan", "exponential:1e-320", "a" * 300,
]  # fmt: skip

#: The values every option of every subcommand is tried with (the full list is sampled in
#: pairs by hypothesis): NaN, ±inf, ±1e308, a subnormal, zero, a negative, a boolean, an
#: empty string, a huge integer and a directory where a file is expected.
CORE = ["nan", "-inf", "1e308", "-1e308", "1e-320", "0", "-1", "true", "", "9" * 40, "{tmp}"]

COUNTS: Counter[str] = Counter()
FAILURES: list[str] = []


def _leaves(
    parser: argparse.ArgumentParser, prefix: str = ""
) -> dict[str, argparse.ArgumentParser]:
    """Every runnable subcommand, nested ones as ``"fit homogeneous"`` (argparse keeps them in
    the parser's ``_SubParsersAction``)."""
    out: dict[str, argparse.ArgumentParser] = {}
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            for name, sub in a.choices.items():
                out |= _leaves(sub, f"{prefix}{name} ") or {f"{prefix}{name}": sub}
    return out


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    subs = _leaves(build_parser())
    if not subs:
        raise AssertionError("segcore has no subcommands")
    return subs


SUBCOMMANDS = _subcommands()


def _options(sub: argparse.ArgumentParser) -> list[argparse.Action]:
    """The value-taking options of a subcommand (flags and --help/--version excluded)."""
    return [
        a
        for a in sub._actions
        if a.option_strings and a.nargs != 0 and not isinstance(a, argparse._HelpAction)
    ]


def _base(name: str, tmp: str) -> list[str]:
    if name in BASE:
        return name.split() + [v.replace("{tmp}", tmp).replace("{data}", DATA) for v in BASE[name]]
    argv = name.split()  # a new subcommand: its required options at their declared defaults
    for a in SUBCOMMANDS[name]._actions:
        if a.required and a.option_strings:
            param = getattr(a.type, "param", None)
            value = param.default if param is not None and param.default is not None else 0.5
            argv += [a.option_strings[0], str(value)]
    return argv


def _set(argv: list[str], flag: str, value: str, action: argparse.Action) -> list[str]:
    """``argv`` with the value of ``flag`` replaced by ``value`` (added if absent)."""
    out = list(argv)
    if flag in out:
        i = out.index(flag)
        j = i + 1
        while j < len(out) and not out[j].startswith("--"):
            j += 1
        out[i + 1 : j] = [value]
    else:
        out += [flag, value]
    return out


def _names(action: argparse.Action) -> set[str]:
    """Spellings that identify the option in an error message."""
    names = {action.dest, action.dest.replace("_", "-")}
    names |= {s.lstrip("-") for s in action.option_strings}
    param = getattr(action.type, "param", None)
    if param is not None:
        names.add(param.name)
    return {n for n in names if n}


class _Timeout(Exception):
    pass


def _alarm(*_):
    raise _Timeout


def run_in_process(argv: list[str]) -> tuple[object, str, str]:
    """``main(argv)`` with a CPU-time limit: (exit code or ``"timeout"``/``"raised …"``, out, err)."""
    out, err = io.StringIO(), io.StringIO()
    old = signal.signal(signal.SIGPROF, _alarm)
    old_wall = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_PROF, TIMEOUT)  # CPU time of this process
    signal.alarm(WALL)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code: object = main(argv)
    except _Timeout:
        code = "timeout"
    except BaseException as exc:  # noqa: BLE001 - any escape is a failure of the contract
        code = f"raised {type(exc).__name__}: {exc}"
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.alarm(0)
        signal.signal(signal.SIGPROF, old)
        signal.signal(signal.SIGALRM, old_wall)
    return code, out.getvalue(), err.getvalue()


def run_subprocess(args: list[str], **kw) -> tuple[subprocess.CompletedProcess, float]:
    """``python …`` under ``RLIMIT_AS`` = 1 GiB: (result, CPU seconds of the child)."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run([sys.executable, *args], text=True, timeout=WALL, preexec_fn=_limit,
                       env=env, **kw)  # fmt: skip
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return r, cpu


def _no_nan(text: str) -> None:
    def refuse(c: str) -> float:
        raise ValueError(f"non-finite JSON constant {c}")

    json.loads(text, parse_constant=refuse)


def verdict(argv: list[str], names: set[str], code: object, out: str, err: str) -> str | None:
    """``None`` if the call kept the contract, else the reason."""
    if code == 0:
        if "--json" in argv:
            try:
                _no_nan(out)
            except ValueError as exc:
                return f"exit 0 without finite JSON: {exc}"
        return None
    if code != 2:
        return f"exit {code}: {err.strip()[-300:]}"
    lines = err.strip().splitlines()
    if len(lines) != 1:
        return f"{len(lines)} lines on stderr: {err[-300:]}"
    if "Traceback" in err:
        return "traceback"
    low = lines[0].lower()
    if not any(n.lower() in low for n in names):
        return f"the error does not name {sorted(names)}: {lines[0]}"
    return None


def check_case(name: str, changes: list[tuple[argparse.Action, str]], tmp: str) -> None:
    argv = _base(name, tmp)
    names: set[str] = set()
    for action, value in changes:
        flag = action.option_strings[0]
        argv = _set(argv, flag, value.replace("{tmp}", tmp), action)
        names |= _names(action)
    code, out, err = run_in_process(argv)
    COUNTS["cases"] += 1
    COUNTS[f"exit {code}" if code in (0, 2) else "other"] += 1
    why = verdict(argv, names, code, out, err)
    if why is not None:
        FAILURES.append(f"{' '.join(argv)}\n    -> {why}")
        raise AssertionError(f"segcore {' '.join(argv)}: {why}")


@st.composite
def _case(draw, name: str):
    opts = _options(SUBCOMMANDS[name])
    k = draw(st.integers(1, min(2, len(opts))))
    chosen = draw(st.lists(st.sampled_from(opts), min_size=k, max_size=k, unique_by=id))
    return [(a, draw(st.sampled_from(HOSTILE))) for a in chosen]


@pytest.fixture(scope="module")
def tmpdir_str(tmp_path_factory) -> str:
    return str(tmp_path_factory.mktemp("fuzz"))


@pytest.mark.parametrize("name", sorted(SUBCOMMANDS))
def test_base_command_line_is_valid(name, tmpdir_str):
    """Each fuzzed command line starts from one that works (the sweep as a --dry-run)."""
    argv = _base(name, tmpdir_str)
    code, out, err = run_in_process(argv)
    assert code == 0, err
    _no_nan(out)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SUBCOMMANDS))
def test_every_option_refuses_or_survives_hostile_values(name, tmpdir_str):
    """Every option of every subcommand with each of the CORE hostile values, one at a time."""
    bad = []
    for action in _options(SUBCOMMANDS[name]):
        for value in CORE:
            try:
                check_case(name, [(action, value)], tmpdir_str)
            except AssertionError as exc:
                bad.append(str(exc))
    assert not bad, "\n".join(bad[:20]) + f"\n({len(bad)} failures)"


@pytest.mark.parametrize("name", sorted(SUBCOMMANDS))
def test_pairs_of_hostile_values(name, tmpdir_str):
    """Random pairs of options with hostile values (hypothesis, derandomised for CI)."""

    @settings(max_examples=8, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))  # fmt: skip
    @given(_case(name))
    def inner(changes):
        check_case(name, changes, tmpdir_str)

    inner()


def _limit() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


#: Command lines that once allocated gigabytes or ran for ever (issue 9), run under 1 GiB.
HEAVY = [
    ["homogeneous", "--gamma", "0.9", "--phi0", "0.5", "--at-xi", "1", "--n", "10000000"],
    ["graded", "--gamma", "0.9", "--psiA", "0.5", "--at-xi", "1", "--n", "10000000"],
    ["breaking-wave", "--gamma", "0.9", "--alpha", "0.5", "--at-x", "0", "--n", "9999999"],
    ["solve", "breaking-wave", "--gamma", "0.9", "--t", "1", "--n", "10000"],
    ["solve", "homogeneous", "--gamma", "0.9", "--phi0", "0.5", "--xi", "1e6", "--n", "2"],
    ["sweep", "graded", "--gamma", "0.9", "--xi", "1", "--grid", "psiA=0.2:0.8:1000000000",
     "--out", "{tmp}/x.csv"],
    ["cone-sim", "--Q", "50", "--t", "10000", "--n", "200000"],
    ["paths", "--gamma", "0.9", "--alpha", "0.5", "--species", "small", "--z-enter", "0.8",
     "--n", "10000000"],
]  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("argv", HEAVY, ids=lambda a: " ".join(a[:2]))
def test_heavy_inputs_are_refused_within_memory(argv, tmpdir_str):
    argv = [a.replace("{tmp}", tmpdir_str) for a in argv]
    r, cpu = run_subprocess(["-m", "segcore", *argv], capture_output=True)
    COUNTS["subprocess cases"] += 1
    assert cpu <= TIMEOUT, f"{cpu:.1f} s of CPU"
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr[-500:]
    assert "max_work" in lines[0] or "runs" in lines[0] or "must be" in lines[0], lines[0]


def test_closed_pipe_is_one_line():
    """``segcore … | head -c 0``: a closed stdout gives one line and exit 2."""
    code = (
        "import os, sys; r, w = os.pipe(); os.close(r); os.dup2(w, 1); "
        "from segcore.cli import main; sys.exit(main(['map', '--z', *['0.5'] * 5000]))"
    )
    r, _ = run_subprocess(["-c", code], capture_output=True)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "pipe" in lines[0], r.stderr


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_full_disk_is_one_line():
    """``segcore … > /dev/full``: ENOSPC gives one line and exit 2."""
    with open("/dev/full", "w") as full:
        r, _ = run_subprocess(["-m", "segcore", "flux", "--gamma", "0.5"], stdout=full,
                              stderr=subprocess.PIPE)  # fmt: skip
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "space" in lines[0], r.stderr


def test_report_counts():
    """The counts of the cases run (printed with ``-s``); every case above kept the contract."""
    print(f"\nsegcore CLI fuzz: {dict(COUNTS)}; {len(FAILURES)} failures")
    for f in FAILURES[:50]:
        print("  " + f)
    assert COUNTS["cases"] > 0
