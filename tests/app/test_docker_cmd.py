"""The Dockerfile's CMD, run exactly as written, outside Docker, on loopback.

No Docker engine runs here, so this test parses the Dockerfile, checks the image contract
(python:3.12-slim, a non-root USER, pinned requirements, a HEALTHCHECK on /liveness, the
serving flags and settings of docs/hosting.md), then starts the CMD's argv unchanged from the
project root (the image's WORKDIR layout) with the image's ENV and checks that ``/liveness``
and the app page answer 200 on 127.0.0.1 (on a free loopback port instead of 0.0.0.0:5006, the one change),
that every server process sends the security headers, and that a full server answers with
the "busy" page (the session cap lowered to 1 as ``docker run -e`` would).
"""

from __future__ import annotations

import json
import os
import re
import shlex
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCKERFILE = ROOT / "Dockerfile"


def instructions() -> list[tuple[str, str]]:
    """(INSTRUCTION, arguments) pairs of the Dockerfile, continuation lines joined."""
    text = DOCKERFILE.read_text()
    text = re.sub(r"\\\n", " ", text)
    out = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        word, _, rest = line.partition(" ")
        out.append((word.upper(), rest.strip()))
    return out


def cmd_argv() -> list[str]:
    cmds = [rest for word, rest in instructions() if word == "CMD"]
    assert len(cmds) == 1, "the Dockerfile must have exactly one CMD"
    rest = cmds[0]
    return json.loads(rest) if rest.startswith("[") else shlex.split(rest)


def image_env() -> dict[str, str]:
    """The ENV of the Dockerfile (``ENV A=1 B=2`` form)."""
    out: dict[str, str] = {}
    for word, rest in instructions():
        if word == "ENV":
            for item in shlex.split(rest):
                k, _, v = item.partition("=")
                out[k] = v
    return out


def test_dockerfile_contract():
    ins = instructions()
    words = [w for w, _ in ins]
    assert ins[0] == ("FROM", "python:3.12-slim")
    user = [rest for w, rest in ins if w == "USER"]
    assert user and user[-1] not in ("root", "0")
    assert words.index("USER") < words.index("CMD")
    health = " ".join(rest for w, rest in ins if w == "HEALTHCHECK")
    assert "/liveness" in health
    runs = " ".join(rest for w, rest in ins if w == "RUN")
    assert "requirements-app.lock" in runs
    lock = (ROOT / "requirements-app.lock").read_text().splitlines()
    pins = [ln for ln in lock if ln and not ln.startswith("#")]
    assert pins and all(re.fullmatch(r"[A-Za-z0-9_.\-]+==[A-Za-z0-9_.+\-]+", ln) for ln in pins)
    names = {ln.split("==")[0] for ln in pins}
    assert {"panel", "bokeh", "param", "numpy", "scipy", "contourpy"} <= names
    argv = cmd_argv()
    assert argv[:3] == ["panel", "serve", "app"]
    for flag in ("--address", "--port", "--liveness", "--allow-websocket-origin"):
        assert flag in argv, flag
    assert argv[argv.index("--port") + 1] == "5006"
    # serving many sessions: processes, warm start, prompt end of abandoned sessions
    for flag in ("--num-procs", "--warm", "--check-unused-sessions", "--unused-session-lifetime"):
        assert flag in argv, flag
    assert int(argv[argv.index("--num-procs") + 1]) >= 1
    assert int(argv[argv.index("--check-unused-sessions") + 1]) <= 5000
    env = image_env()
    from app.pool import SETTINGS, env_int

    for name in SETTINGS:
        assert name in env, name
        env_int(name, env)  # a valid value


def _get(url: str) -> int:
    with urllib.request.urlopen(url, timeout=10) as r:
        return r.status


def _page(url: str) -> tuple[int, str]:
    with urllib.request.urlopen(url, timeout=60) as r:
        return r.status, r.read().decode(errors="replace")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_cmd_serves_liveness_and_app():
    argv = cmd_argv()
    assert argv[argv.index("--port") + 1] == "5006"
    # the CMD unchanged but for the port (a free one) and the websocket origin that names it
    port = _free_port()
    argv[argv.index("--port") + 1] = str(port)
    argv[argv.index("--allow-websocket-origin") + 1] = f"localhost:{port}"
    argv[argv.index("--address") + 1] = "127.0.0.1"  # loopback only
    procs = int(argv[argv.index("--num-procs") + 1]) if "--num-procs" in argv else 1
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.pop("BOKEH_ALLOW_WS_ORIGIN", None)
    env.update(image_env())
    env["SEGCORE_EXPLORER_MAX_SESSIONS"] = "1"  # as `docker run -e`: a full server, quickly
    # its own process group: --num-procs forks children that outlive a terminated parent
    proc = subprocess.Popen(
        argv,
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 90
        status = None
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                out = proc.stdout.read().decode(errors="replace") if proc.stdout else ""
                pytest.fail(f"the CMD exited with {proc.returncode}:\n{out[-3000:]}")
            try:
                status = _get(f"http://127.0.0.1:{port}/liveness")
                break
            except OSError:
                time.sleep(0.5)
        assert status == 200
        # the setup script's headers on every process of --num-procs (requests spread)
        from app.security import HEADERS

        for _ in range(4 * procs):
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=10) as r:
                assert r.headers.get("X-Content-Type-Options") == HEADERS["X-Content-Type-Options"]
        # more page requests at once than the processes have places (1 each): some are
        # refused with the busy page (a session that never connects ends after 10 s, so
        # the requests go out together)
        with ThreadPoolExecutor(2 * procs + 2) as ex:
            pages = list(ex.map(_page, [f"http://127.0.0.1:{port}/app"] * (2 * procs + 2)))
        assert all(status == 200 for status, _ in pages)
        busy = ["<title>segcore explorer · busy</title>" in text for _, text in pages]
        assert 1 <= sum(busy) < len(busy), busy  # refused beyond the cap, not all
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            pass
        try:  # whatever of the group is left (the forked processes)
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
        time.sleep(1)
        with socket.socket() as s:  # the forked processes are gone too: the port is free
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            s.bind(("127.0.0.1", port))
