"""Sessions of the explorer are built off the server's event loop.

The explorer (Gajjar & Gray 2014, *J. Fluid Mech.* 757; Gajjar *et al.* 2016,
*J. Fluid Mech.* 794) is served by ``panel serve app``, a Bokeh *directory* application.
Bokeh runs the document initialization of a directory or script application on the event
loop thread (its code runner patches ``sys.path`` and ``sys.argv`` while it runs), and a
new session of the explorer takes seconds of Python to build (figures, widgets, the page's
Bokeh models).  While one builds, the loop answers nothing: not ``/liveness``, not the
slider updates of the sessions already open.

Bokeh hands the initialization of any other kind of application to a worker thread
(``asyncio.to_thread``, the loop's bounded default executor, Panel's pool under
``--num-threads``).  :class:`OffLoopHandler` wraps the directory handler so that the
explorer's sessions qualify: it delegates everything to the wrapped handler and runs its
``modify_document`` under one process-wide lock, so that at most one session is built at a
time per process and the code runner's process-global patches never overlap.  The loop
then only switches between threads (at the GIL's switch interval, 1 ms here) while a session is
being built, and stays responsive.

The same worker threads apply the open sessions' patches (Bokeh 3.10 runs document-locked
work in the loop's executor, six threads on two cores).  A build waiting for the lock on a
worker thread would hold that thread, and a class arriving at once held all of them: a
slider move then waited up to 19 s for a free thread (``benchmarks/bench_load.py``).  So
queued builds wait on the loop instead, behind an asyncio lock (:func:`_build_gate`), and
at most one worker thread per process builds a session.  The GIL's switch interval is
lowered to 1 ms (:func:`switch_interval`), so that those steps wait less for the building
thread.

:func:`install` is called from the server setup script (``--setup app/security.py``).
"""

from __future__ import annotations

import asyncio
import logging
import os
import sys
import threading
import weakref
from collections.abc import Callable, Iterable
from typing import Any

from bokeh.application.handlers.code import CodeHandler
from bokeh.application.handlers.directory import DirectoryHandler
from bokeh.application.handlers.handler import Handler

__all__ = [
    "OffLoopHandler",
    "BUILD_LOCK",
    "wrap_application",
    "install",
    "uninstall",
    "release_js_callbacks",
    "release_on_destroy",
    "switch_interval",
]

log = logging.getLogger(__name__)

#: One session build at a time per server process (the code runner patches process globals).
BUILD_LOCK = threading.RLock()


class OffLoopHandler(Handler):
    """A directory or script handler whose documents Bokeh may build on a worker thread.

    Parameters
    ----------
    inner
        The handler made by ``panel serve`` (a ``DirectoryHandler`` or ``CodeHandler``).
    """

    def __init__(self, inner: Handler) -> None:
        super().__init__()
        self.inner = inner

    def modify_document(self, doc: Any) -> None:
        """Build the session's document with the wrapped handler (one build at a time)."""
        with BUILD_LOCK:
            self.inner.modify_document(doc)

    # everything else is the wrapped handler's ------------------------------------------
    @property
    def error(self) -> str | None:
        return self.inner.error

    @property
    def error_detail(self) -> str | None:
        return self.inner.error_detail

    @property
    def failed(self) -> bool:
        return self.inner.failed

    @property
    def safe_to_fork(self) -> bool:
        return self.inner.safe_to_fork

    def on_server_loaded(self, server_context: Any) -> None:
        return self.inner.on_server_loaded(server_context)

    def on_server_unloaded(self, server_context: Any) -> None:
        return self.inner.on_server_unloaded(server_context)

    async def on_session_created(self, session_context: Any) -> None:
        return await self.inner.on_session_created(session_context)

    async def on_session_destroyed(self, session_context: Any) -> None:
        return await self.inner.on_session_destroyed(session_context)

    def process_request(self, request: Any) -> dict[str, Any]:
        return self.inner.process_request(request)

    def static_path(self) -> str | None:
        return self.inner.static_path()

    def url_path(self) -> str | None:
        return self.inner.url_path()

    def __getattr__(self, name: str) -> Any:  # e.g. _runner, _package of the wrapped one
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)


def wrap_application(application: Any) -> int:
    """Wrap the code/directory handlers of a Bokeh ``Application``; returns how many."""
    handlers = getattr(application, "_handlers", None)
    if handlers is None:
        return 0
    n = 0
    for i, h in enumerate(handlers):
        if isinstance(h, (CodeHandler, DirectoryHandler)):
            handlers[i] = OffLoopHandler(h)
            n += 1
    return n


#: The GIL switch interval of a server process (ms): default, lowest, highest.
SWITCH_MS = (1.0, 0.1, 100.0)


def switch_interval(env: dict[str, str] | None = None) -> float:
    """``SEGCORE_EXPLORER_SWITCH_MS``: how long (ms) a thread may hold the GIL when another waits.

    CPython's default is 5 ms.  While a session is built on a worker thread, every step of
    an open session's update (the loop reading the message, the executor applying the patch
    and serialising the reply) waits up to that long for the GIL, several times per update.
    With 1 ms the classroom benchmark's p95 update fell from 0.21 to 0.13 s and the first
    render's median from 11 to 3.6 s (docs/hosting.md).

    Raises
    ------
    ValueError
        When the variable is set to anything but a number in [0.1, 100].
    """
    default, lo, hi = SWITCH_MS
    raw = (os.environ if env is None else env).get("SEGCORE_EXPLORER_SWITCH_MS", "").strip()
    if not raw:
        return default
    try:
        value = float(raw)
    except ValueError:
        value = float("nan")
    if not lo <= value <= hi:  # also NaN
        raise ValueError(
            f"SEGCORE_EXPLORER_SWITCH_MS must be a number of milliseconds in [{lo:g}, {hi:g}],"
            f" got {raw!r}"
        )
    return value


#: Per event loop: the asyncio lock that admits one session build at a time to a worker thread.
_GATES: weakref.WeakKeyDictionary[asyncio.AbstractEventLoop, asyncio.Lock] = (
    weakref.WeakKeyDictionary()
)


def _build_gate() -> asyncio.Lock:
    """The running loop's build gate (made on first use)."""
    loop = asyncio.get_running_loop()
    gate = _GATES.get(loop)
    if gate is None:
        gate = _GATES[loop] = asyncio.Lock()
    return gate


#: The switch interval before :func:`install` (restored by :func:`uninstall`).
_PREVIOUS_SWITCH: dict[str, float] = {}


def install() -> None:
    """Wrap the application of every session that a Bokeh server of this process creates.

    Idempotent.  The wrapping happens when a session's document is about to be initialized
    (``ApplicationContext._initialize_document_async``), so it reaches applications created
    before this ran too: with ``--num-procs`` > 1, Panel runs the setup script in each forked
    process after its server exists.
    """
    from bokeh.server.contexts import ApplicationContext

    try:
        ms = switch_interval()
    except ValueError as exc:  # every page of this process names the setting (app/main.py)
        log.error("%s; keeping the switch interval %g ms", exc, 1000 * sys.getswitchinterval())
    else:
        _PREVIOUS_SWITCH.setdefault("s", sys.getswitchinterval())
        sys.setswitchinterval(ms / 1000)
    if getattr(ApplicationContext, "_off_loop_sessions", False):
        return
    original = ApplicationContext._initialize_document_async

    async def _initialize_document_async(self: ApplicationContext, doc: Any) -> None:
        wrap_application(self.application)
        async with _build_gate():  # queued builds wait here, holding no worker thread
            await original(self, doc)

    ApplicationContext._initialize_document_async = _initialize_document_async  # type: ignore[method-assign]
    ApplicationContext._off_loop_sessions = original  # type: ignore[attr-defined]


def uninstall() -> None:
    """Undo :func:`install` for sessions created from now on (tests)."""
    from bokeh.server.contexts import ApplicationContext

    if "s" in _PREVIOUS_SWITCH:
        sys.setswitchinterval(_PREVIOUS_SWITCH.pop("s"))
    original = getattr(ApplicationContext, "_off_loop_sessions", None)
    if original:
        ApplicationContext._initialize_document_async = original  # type: ignore[method-assign]
        del ApplicationContext._off_loop_sessions


def release_js_callbacks(roots: Iterable[Any]) -> int:
    """Drop Panel's registered JS callbacks of every component under ``roots``; how many.

    ``panel.links.Callback.registry`` maps each source component, weakly, to its JS
    callbacks.  Panel's ``EditableFloatSlider`` registers one on its own text box with the
    slider as an argument (``_value_edit.jscallback(args={"slider": ...})``), and the slider
    leads back to the text box, so that entry never dies, and with it every object of the
    session it can reach (the explorer's controls, scenes and figures): about 1.7 MB per
    closed session.  Called when the session ends (:func:`release_on_destroy`).
    """
    from panel.links import Callback

    registry = getattr(Callback, "registry", None)
    if registry is None:  # another Panel: nothing of this kind to release
        return 0
    n = 0
    for root in roots:
        for component in root.select():
            if registry.pop(component, None) is not None:
                n += 1
    return n


def release_on_destroy(roots: Callable[[], Iterable[Any]]) -> None:
    """At the end of this server session, :func:`release_js_callbacks` of ``roots()``."""
    import panel as pn

    if pn.state.curdoc is None or pn.state.curdoc.session_context is None:
        return  # no server session (tests, scripts): nothing outlives the caller

    def destroyed(_ctx: Any) -> None:
        release_js_callbacks(roots())

    pn.state.on_session_destroyed(destroyed)
