"""The explorer behind a real nginx (deploy/run.sh): websocket upgrade and sticky sessions.

``deploy/run.sh`` starts two explorer processes on free loopback ports and Debian's nginx
(run as the test user, prefix, pid and logs in ``tmp_path``, ``daemon off``) in front of
them.  Chromium loads the solver lab through the proxy; its run finishing on the page proves
that the websocket went through.  nginx's access log shows that the page and its websocket
reached the same process, and that new visitors are spread over both.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from .conftest import ROOT, free_port, wait_for_bokeh

pytestmark = pytest.mark.browser

NGINX = shutil.which("nginx") or "/usr/sbin/nginx"


def _two_free_ports() -> int:
    """A port p with p and p + 1 free on 127.0.0.1."""
    import socket

    for _ in range(50):
        p = free_port()
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", p + 1))
            except OSError:
                continue
        return p
    raise RuntimeError("no two consecutive free ports")


def _get(url: str, timeout: float = 10.0) -> tuple[int, dict[str, str]]:
    with urllib.request.urlopen(url, timeout=timeout) as r:
        return r.status, dict(r.headers)


@pytest.fixture
def proxy(tmp_path: Path):
    if not os.access(NGINX, os.X_OK):
        pytest.fail("nginx is missing: `make test` installs it (apt-get install nginx-light)")
    port, base = free_port(), _two_free_ports()
    env = dict(os.environ)
    env.pop("BOKEH_ALLOW_WS_ORIGIN", None)
    env.update(EXPLORERS="2", PORT=str(port), BASE_PORT=str(base), ORIGIN=f"127.0.0.1:{port}",
               PREFIX=str(tmp_path / "nginx"), NGINX=NGINX,
               PANEL=str(Path(sys.executable).parent / "panel"))  # fmt: skip
    proc = subprocess.Popen(["bash", str(ROOT / "deploy" / "run.sh")], env=env,
                            start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        ready = False
        while time.monotonic() < deadline and not ready:
            assert proc.poll() is None, f"deploy/run.sh exited with {proc.returncode}"
            try:
                ready = all(_get(f"http://127.0.0.1:{p}/liveness")[0] == 200
                            for p in (base, base + 1, port))  # fmt: skip
            except OSError:
                time.sleep(0.5)
        assert ready, "the explorers or nginx did not answer /liveness within 120 s"
        yield port, (base, base + 1), tmp_path / "nginx" / "access.log"
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _log(path: Path) -> list[dict[str, str]]:
    rows = []
    for line in path.read_text().splitlines():
        m = re.search(r'"(\S+) (\S+) [^"]*" (\d+) key=(\S+) upstream=(\S+)', line)
        if m:
            rows.append(dict(zip(("method", "path", "status", "key", "upstream"), m.groups(),
                                 strict=True)))  # fmt: skip
    return rows


def test_explorer_through_nginx(proxy, browser):
    port, backends, access_log = proxy
    # new visitors (no cookie) are spread over both processes
    for _ in range(16):
        status, headers = _get(f"http://127.0.0.1:{port}/liveness")
        assert status == 200 and "explorer_key=" in headers.get("Set-Cookie", "")
    ups = {r["upstream"] for r in _log(access_log) if r["path"] == "/liveness"}
    assert ups == {f"127.0.0.1:{p}" for p in backends}, ups

    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"pageerror: {e}"))
    page.on("requestfailed", lambda r: errors.append(f"failed: {r.url}"))
    q = "scene=solver-lab&problem=homogeneous&gamma=0.9&value=0.8&Sr=0.5&xi=4&n=120"
    page.goto(f"http://127.0.0.1:{port}/app?{q}", wait_until="domcontentloaded")
    wait_for_bokeh(page, timeout_ms=90_000)
    page.get_by_text("Done").first.wait_for(timeout=90_000)  # computed, sent over the websocket
    key = next(c["value"] for c in context.cookies() if c["name"] == "explorer_key")
    context.close()
    assert not errors, errors

    deadline = time.monotonic() + 20  # nginx logs a websocket once it has closed
    while True:
        mine = [r for r in _log(access_log) if r["key"] == key]
        page_req = [r for r in mine if r["path"].startswith("/app?")]
        ws_req = [r for r in mine if r["path"].startswith("/app/ws")]
        if ws_req or time.monotonic() > deadline:
            break
        time.sleep(0.5)
    assert page_req and ws_req, mine
    assert ws_req[0]["status"] == "101"  # the upgrade went through
    assert {r["upstream"] for r in page_req + ws_req} == {page_req[0]["upstream"]}  # sticky
