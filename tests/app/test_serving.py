"""Sessions are built on a worker thread, one at a time per process (``app/serving.py``).

A small directory application (written into ``tmp_path``) records the thread that builds
each session's document and when; the Bokeh ``ApplicationContext`` that ``panel serve``
uses creates the sessions.  Without :func:`app.serving.install`, Bokeh builds directory
applications on the event loop's thread (checked too, so the test sees the difference).
Like ``app/main.py``, the script builds its page only once per document
(:func:`app.serving.first_build`): with the install, Bokeh runs it a second time on the loop.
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
from app.serving import first_build
if first_build(curdoc()):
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


async def _sessions(ctx, n: int) -> tuple[list[tuple[int, float, float]], float]:
    """Create ``n`` sessions at once; their (thread, start, end) and the loop's longest stall."""
    loop = asyncio.get_running_loop()
    ctx._loop = loop  # as the server's ApplicationContext has
    stall = [0.0]

    async def ticks(done: asyncio.Event) -> None:
        last = time.monotonic()
        while not done.is_set():
            await asyncio.sleep(0.005)
            now = time.monotonic()
            stall[0] = max(stall[0], now - last)
            last = now

    done = asyncio.Event()
    ticker = asyncio.ensure_future(ticks(done))
    sessions = await asyncio.gather(*(ctx.create_session_if_needed(f"s{i}") for i in range(n)))
    done.set()
    await ticker
    out = []
    for s in sessions:
        assert len(s.document.roots) == 1  # built once, not again by the second run
        ident, t0, t1 = s.document.title.split()
        out.append((int(ident), float(t0), float(t1)))
    return out, stall[0]


def _run(ctx, n: int) -> tuple[int, list[tuple[int, float, float]], float]:
    async def main():
        return threading.get_ident(), *await _sessions(ctx, n)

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
    loop_thread, built, stall = _run(_context(tmp_path), 1)
    assert built[0][0] == loop_thread
    assert stall >= 0.2  # the loop stood still for the whole build (0.2 s)


def test_install_builds_off_loop_one_at_a_time(tmp_path, uninstalled):
    serving.install()
    serving.install()  # idempotent: one builder
    ctx = _context(tmp_path)
    loop_thread, built, stall = _run(ctx, 3)
    assert all(ident != loop_thread for ident, _, _ in built)
    spans = sorted((t0, t1) for _, t0, t1 in built)
    assert all(a[1] <= b[0] for a, b in zip(spans[:-1], spans[1:], strict=True)), (
        spans
    )  # never overlapping
    # the loop never waited for a build (0.2 s each), not even in the script's second run
    assert stall < 0.2, stall
    handlers = ctx.application.handlers
    assert sum(isinstance(h, serving.OffLoopBuilder) for h in handlers) == 1


def test_validated_on_the_builder_thread(tmp_path, uninstalled, monkeypatch):
    """Bokeh's document validation (0.2 s for the explorer) runs on the worker, not the loop."""
    from bokeh.document import Document
    from bokeh.settings import settings

    threads: list[int] = []
    validate = Document.validate

    def recorded(self):
        threads.append(threading.get_ident())
        return validate(self)

    monkeypatch.setattr(Document, "validate", recorded)
    assert settings.perform_document_validation()  # Bokeh's default
    serving.install()
    loop_thread, built, _ = _run(_context(tmp_path), 2)
    assert len(threads) == 2 and loop_thread not in threads
    assert set(threads) == {ident for ident, _, _ in built}  # the thread that built it
    serving.uninstall()
    assert settings.perform_document_validation()  # restored


def test_a_due_full_collection_runs_when_the_next_page_is_built(tmp_path, uninstalled, monkeypatch):
    """With sessions open, the garbage-collection policy's due collection (``app.heap``)
    runs on the building thread as the next session's page is built."""
    import gc
    import weakref

    heap = serving.heap
    serving.install()
    monkeypatch.setattr(heap, "COLLECT_AFTER_ENDED", 1)
    ctx = _context(tmp_path)

    class Node:
        def __init__(self) -> None:
            self.me = self

    async def main() -> tuple[str, bool]:
        ctx._loop = asyncio.get_running_loop()
        await ctx.create_session_if_needed("a")  # open, frozen
        node = Node()
        ref = weakref.ref(node)
        heap.after_build()  # a second "session", holding the cycle when frozen
        del node
        gc.collect()
        said = heap.session_ended()  # one has ended: due
        alive = ref() is not None
        await ctx.create_session_if_needed("b")  # the next build runs it
        return said, alive and ref() is None

    out: list = []
    t = threading.Thread(target=lambda: out.append(asyncio.run(main())))
    t.start()
    t.join()
    assert out[0] == ("due", True)


def test_builder_only_for_script_applications(tmp_path):
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler

    (tmp_path / "main.py").write_text(MAIN)
    from panel.io.application import build_single_handler_application

    app = build_single_handler_application(str(tmp_path))
    assert serving.add_builder(app) is True
    assert serving.add_builder(app) is False  # once
    assert sum(isinstance(h, serving.OffLoopBuilder) for h in app.handlers) == 1
    assert serving.add_builder(Application(FunctionHandler(lambda doc: None))) is False


def test_first_build_once_per_document():
    from bokeh.document import Document

    a, b = Document(), Document()
    assert serving.first_build(a) and serving.first_build(b)
    assert not serving.first_build(a) and not serving.first_build(b)
    assert serving.first_build(None)  # no document (a script run outside a server)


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


def test_install_loads_the_compiled_kernels_off_the_loop(uninstalled):
    """The first D_r step of a fresh server no longer loads numba's machine code."""
    from segcore.numerics import kernels as K

    serving.install()
    thread = serving.warm_kernels()
    assert thread is serving.warm_kernels()  # one per process
    assert thread.daemon and thread is not threading.current_thread()
    thread.join(timeout=120)
    assert not thread.is_alive()
    if K.backend() == "numba":  # the warm-up ran both kernels: each has a compiled signature
        assert set(serving._WARM_TIMES) == {"column_s", "plane_s"}
        assert K.column_advance.signatures and K.plane_advance.signatures
    else:
        assert serving._WARM_TIMES == {}
