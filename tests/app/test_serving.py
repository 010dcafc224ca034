"""Sessions are built on a worker thread, one at a time per process (``app/serving.py``).

A small directory application (written into ``tmp_path``) records the thread that builds
each session's document and when; the Bokeh ``ApplicationContext`` that ``panel serve``
uses creates the sessions.  Without :func:`app.serving.install`, Bokeh builds directory
applications on the event loop's thread (checked too, so the test sees the difference).
"""

from __future__ import annotations

import asyncio
import sys
import threading
import time
from pathlib import Path

import pytest

from app import serving

MAIN = """
import threading, time
from bokeh.io import curdoc
from bokeh.models import Div
t0 = time.monotonic()
time.sleep(0.2)
curdoc().add_root(Div(text="x"))
curdoc().title = "%d %r %r" % (threading.get_ident(), t0, time.monotonic())
"""


def _context(tmp_path: Path):
    from bokeh.server.contexts import ApplicationContext
    from panel.io.application import build_single_handler_application

    (tmp_path / "main.py").write_text(MAIN)
    application = build_single_handler_application(str(tmp_path))
    return ApplicationContext(application, url="/t")


async def _sessions(ctx, n: int) -> list[tuple[int, float, float]]:
    loop = asyncio.get_running_loop()
    ctx._loop = loop  # as the server's ApplicationContext has
    sessions = await asyncio.gather(*(ctx.create_session_if_needed(f"s{i}") for i in range(n)))
    out = []
    for s in sessions:
        ident, t0, t1 = s.document.title.split()
        out.append((int(ident), float(t0), float(t1)))
    return out


def _run(ctx, n: int) -> tuple[int, list[tuple[int, float, float]]]:
    async def main():
        return threading.get_ident(), await _sessions(ctx, n)

    # on a thread of its own: a playwright test in the same worker leaves a loop running here
    out: list = []
    t = threading.Thread(target=lambda: out.append(asyncio.run(main())))
    t.start()
    t.join()
    assert out, "the session builds raised (see the thread's traceback above)"
    return out[0]


@pytest.fixture
def uninstalled():
    """No off-loop wrapping before and after the test (the setup script may have run)."""
    serving.uninstall()
    yield
    serving.uninstall()


def test_without_install_the_loop_builds(tmp_path, uninstalled):
    loop_thread, built = _run(_context(tmp_path), 1)
    assert built[0][0] == loop_thread


def test_install_builds_off_loop_one_at_a_time(tmp_path, uninstalled):
    serving.install()
    serving.install()  # idempotent: wrapped once
    ctx = _context(tmp_path)
    loop_thread, built = _run(ctx, 3)
    assert all(ident != loop_thread for ident, _, _ in built)
    spans = sorted((t0, t1) for _, t0, t1 in built)
    assert all(a[1] <= b[0] for a, b in zip(spans[:-1], spans[1:], strict=True)), (
        spans
    )  # never overlapping
    handlers = ctx.application.handlers
    assert sum(isinstance(h, serving.OffLoopHandler) for h in handlers) == 1
    assert not any(
        isinstance(h.inner, serving.OffLoopHandler) for h in handlers if hasattr(h, "inner")
    )
    assert ctx._can_initialize_document_in_worker()


def test_wrapper_delegates(tmp_path):
    from bokeh.application.handlers.directory import DirectoryHandler

    (tmp_path / "main.py").write_text(MAIN)
    (tmp_path / "static").mkdir()
    inner = DirectoryHandler(filename=str(tmp_path))
    h = serving.OffLoopHandler(inner)
    assert h.static_path() == inner.static_path() == str(tmp_path / "static")
    assert h.url_path() == inner.url_path()
    assert (h.failed, h.error, h.safe_to_fork) == (inner.failed, inner.error, inner.safe_to_fork)


def test_queued_builds_hold_no_worker_thread(tmp_path, uninstalled):
    """Five sessions at once on a two-thread executor: other work still gets a thread.

    Bokeh runs the open sessions' patches on the loop's executor.  Builds that waited for
    the build lock on executor threads held them all, so a patch waited for every queued
    build (``app.serving``, :func:`_build_gate`).
    """
    from concurrent.futures import ThreadPoolExecutor

    serving.install()
    ctx = _context(tmp_path)

    async def main():
        loop = asyncio.get_running_loop()
        loop.set_default_executor(ThreadPoolExecutor(2))
        ctx._loop = loop

        async def probe() -> float:
            await asyncio.sleep(0.05)  # the builds are queued by now
            return await loop.run_in_executor(None, time.monotonic)

        sessions, answered = await asyncio.gather(
            asyncio.gather(*(ctx.create_session_if_needed(f"s{i}") for i in range(5))), probe()
        )
        starts = sorted(float(s.document.title.split()[1]) for s in sessions)
        return starts, answered

    out: list = []
    t = threading.Thread(target=lambda: out.append(asyncio.run(main())))
    t.start()
    t.join()
    starts, answered = out[0]
    # one build at a time (0.2 s each): the probe ran while the second build at the latest ran
    assert answered < starts[2], (answered, starts)


def test_switch_interval_setting(uninstalled):
    assert serving.switch_interval({}) == 1.0
    assert serving.switch_interval({"SEGCORE_EXPLORER_SWITCH_MS": " 2.5 "}) == 2.5
    for bad in ("0", "nan", "inf", "-1", "1e3", "fast", "True"):
        with pytest.raises(ValueError, match=r"SEGCORE_EXPLORER_SWITCH_MS must be .*\[0\.1, 100\]"):
            serving.switch_interval({"SEGCORE_EXPLORER_SWITCH_MS": bad})
    before = sys.getswitchinterval()
    serving.install()
    assert sys.getswitchinterval() == pytest.approx(0.001)
    serving.uninstall()
    assert sys.getswitchinterval() == before


def test_a_bad_switch_interval_is_logged_and_left(uninstalled, monkeypatch, caplog):
    monkeypatch.setenv("SEGCORE_EXPLORER_SWITCH_MS", "nan")
    before = sys.getswitchinterval()
    serving.install()
    assert sys.getswitchinterval() == before
    assert "SEGCORE_EXPLORER_SWITCH_MS must be" in caplog.text
