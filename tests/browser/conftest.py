"""Browser-test fixtures: the explorer served by ``panel serve app`` and Debian's chromium.

``playwright install`` cannot download browsers here, so pytest-playwright's launch arguments
are overridden to use ``/usr/bin/chromium``.  :func:`explorer_url` starts the real command
line, ``panel serve app`` (with the security headers of ``--setup app/security.py``), as a
subprocess on a free loopback port (once per session) and waits for ``/liveness``.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]

#: Seconds ``panel serve --warm`` may take to answer /liveness: the imports and one full
#: build of the page happen first (a minute or more on a busy 2-core machine).
STARTUP_S = 240
#: Milliseconds a page may take to arrive: the server builds the whole session document
#: before it sends the page (seconds on a quiet machine, over a minute on a busy one).
PAGE_LOAD_MS = 180_000


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args: dict[str, Any]) -> dict[str, Any]:
    """Launch Debian's chromium instead of a downloaded browser."""
    return {**browser_type_launch_args, "executable_path": CHROMIUM, "args": CHROMIUM_ARGS}


def free_port() -> int:
    """A free TCP port on 127.0.0.1."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def serve_app(
    port: int, *extra: str, env_extra: dict[str, str] | None = None
) -> subprocess.Popen[bytes]:
    """Start ``panel serve app`` on 127.0.0.1:``port`` and wait until /liveness answers."""
    env = dict(os.environ)
    env.update(env_extra or {})
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.pop("BOKEH_ALLOW_WS_ORIGIN", None)
    argv = [
        "panel",
        "serve",
        "app",
        "--address",
        "127.0.0.1",
        "--port",
        str(port),
        "--liveness",
        "--setup",
        "app/security.py",
        "--warm",  # as deployed: the imports and a first build happen before /liveness
        "--allow-websocket-origin",
        f"127.0.0.1:{port}",
        *extra,
    ]
    proc = subprocess.Popen(
        argv, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline = time.monotonic() + STARTUP_S
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"panel serve exited with {proc.returncode}")
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=5) as r:
                if r.status == 200:
                    return proc
        except OSError:
            time.sleep(0.3)
    proc.terminate()
    raise RuntimeError(f"panel serve did not answer /liveness within {STARTUP_S} s")


def stop(proc: subprocess.Popen[bytes]) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


@pytest.fixture(scope="session")
def explorer_url() -> Iterator[str]:
    """Base URL of the explorer page (``…/app``) served by ``panel serve app``."""
    port = free_port()
    proc = serve_app(port)
    try:
        yield f"http://127.0.0.1:{port}/app"
    finally:
        stop(proc)


#: JavaScript: the data of every ColumnDataSource that has all the given columns.
FIND_SOURCES_JS = """(cols) => {
  const out = [];
  for (const doc of window.Bokeh.documents) {
    for (const m of doc._all_models.values()) {
      if (m.data === undefined || m.data === null || typeof m.data !== 'object') continue;
      if (!cols.every((c) => c in m.data)) continue;
      const d = {};
      for (const c of Object.keys(m.data)) {
        const v = m.data[c];
        if (Array.isArray(v) || ArrayBuffer.isView(v)) {
          d[c] = Array.from(v, (x) => (ArrayBuffer.isView(x) ? Array.from(x) : x));
        }
      }
      d.__id = m.id;
      out.push(d);
    }
  }
  return out;
}"""

#: JavaScript: a checksum of every image column (sum of the first image of each source).
IMAGE_SUMS_JS = """() => {
  const out = [];
  for (const doc of window.Bokeh.documents) {
    for (const m of doc._all_models.values()) {
      if (m.data && typeof m.data === 'object' && 'image' in m.data) {
        const im = m.data.image[0];
        let s = 0; for (let i = 0; i < im.length; i++) s += im[i];
        out.push([m.id, im.length, s]);
      }
    }
  }
  return out;
}"""


def wait_for_bokeh(page: Any, timeout_ms: int = 30000) -> None:
    """Wait until the Bokeh documents exist and have models."""
    page.wait_for_function(
        "() => window.Bokeh && window.Bokeh.documents && window.Bokeh.documents.length > 0 "
        "&& window.Bokeh.documents[0]._all_models.size > 10",
        timeout=timeout_ms,
    )
