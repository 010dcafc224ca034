"""Sessions of the explorer are built off the server's event loop, with Bokeh's public hooks.

The explorer (Gajjar & Gray 2014, *J. Fluid Mech.* 757; Gajjar *et al.* 2016,
*J. Fluid Mech.* 794) is served by ``panel serve app``, a Bokeh *directory* application.
Bokeh runs the document initialization of a directory or script application on the event
loop thread (its code runner patches ``sys.path`` and ``sys.argv`` while it runs), and a
new session of the explorer takes seconds of Python to build (figures, widgets, the page's
Bokeh models).  While one builds, the loop answers nothing: not ``/liveness``, not the
slider updates of the sessions already open.

Bokeh 3.10 creates a session in this order (``ApplicationContext.create_session_if_needed``):
it makes an empty ``Document``, then awaits ``Application.on_session_created`` on the loop
(Panel's ``pn.state.on_session_created`` callbacks first, then each handler's
``on_session_created``, in order), and only then initializes the document (each handler's
``modify_document``).  :class:`OffLoopBuilder` uses that order:

- :func:`install` (called from the server setup script, ``--setup app/security.py``)
  registers a ``pn.state.on_session_created`` callback that adds one
  :class:`OffLoopBuilder` to the session's ``Application`` (``Application.add``; Bokeh's
  ``Application.handlers`` is a copy, so no handler is replaced);
- its ``on_session_created`` waits for the process's build gate (an asyncio lock,
  :func:`_build_gate`) on the loop, then runs the application's own script handlers'
  ``modify_document`` on a worker thread (``asyncio.to_thread``, the loop's default
  executor): the page is built there, at most one at a time per process;
- Bokeh then initializes the document on the loop as usual: ``app/main.py`` runs a second
  time for that document, finds it built (:func:`first_build`) and returns at once.  Bokeh's
  document validation after it (0.2 s for the explorer's page) is turned off with Bokeh's
  public setting (``settings.perform_document_validation.set_value(False)``) and done by
  the builder on its worker thread instead, so nothing of the build is left on the loop.
  (Documents of other applications of the process, e.g. Panel's admin page, are then not
  validated; the explorer serves none.)

The same worker threads apply the open sessions' patches (Bokeh 3.10 runs document-locked
work in the loop's executor, six threads on two cores).  A build waiting on a worker thread
would hold that thread, and a class arriving at once held all of them: a slider move then
waited up to 19 s for a free thread (``benchmarks/bench_load.py``).  So queued builds wait
on the loop, behind the gate, and at most one worker thread per process builds a session.
The gate is released as ``on_session_created`` returns, and Bokeh initializes that session's
document before the loop runs anything else (no ``await`` in between), so the code runner's
process-wide lock, which the loop takes for that second, short run, is never held by a
worker then.  The GIL's switch interval is lowered to 1 ms (:func:`switch_interval`), so
that the open sessions' steps wait less for the building thread.  Each built page is taken
out of the garbage collector's traversals, and an ended session's objects are released by
one deferred full collection (:mod:`app.heap`): no full collection of every session's
objects falls in the middle of a slider step (with sessions open it waits for the next
page build).

Everything here is public Panel and Bokeh API (``pn.state.on_session_created``,
``SessionContext.server_context``, ``ServerContext.application_context``,
``Application.handlers``/``add``, ``Handler``, ``SessionContext.document``,
``bokeh.settings``); nothing is version-gated.  Without :func:`install` (``bokeh serve``, tests, ``--warm``) the script
builds the page on the loop, as Bokeh does by default.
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
from bokeh.settings import settings

if __package__:
    from . import heap
else:  # loaded by its path from the setup script (app/security.py): no package
    import importlib.util

    _spec = importlib.util.spec_from_file_location(
        "segcore_explorer_heap", os.path.join(os.path.dirname(os.path.abspath(__file__)), "heap.py")
    )
    assert _spec is not None and _spec.loader is not None
    heap = importlib.util.module_from_spec(_spec)
    sys.modules[_spec.name] = heap
    _spec.loader.exec_module(heap)

__all__ = [
    "OffLoopBuilder",
    "BUILD_LOCK",
    "add_builder",
    "first_build",
    "install",
    "uninstall",
    "release_js_callbacks",
    "release_on_destroy",
    "switch_interval",
]

log = logging.getLogger(__name__)

#: One session build at a time per server process (the code runner patches process globals).
BUILD_LOCK = threading.RLock()


class OffLoopBuilder(Handler):
    """A handler that builds its application's document on a worker thread, one at a time.

    Added last to an ``Application`` by :func:`add_builder`.  While Bokeh creates a session
    it awaits :meth:`on_session_created`, which runs the application's script handlers
    (``DirectoryHandler``, ``CodeHandler``) on a worker thread; Bokeh's own, later call of
    their ``modify_document`` on the loop then finds the page built (:func:`first_build`).
    """

    def modify_document(self, doc: Any) -> None:
        """Nothing: the document was built in :meth:`on_session_created`."""

    async def on_session_created(self, session_context: Any) -> None:
        """Wait for the build gate on the loop, then build the document on a worker thread."""
        app_context = _application_context(session_context) if _INSTALLED else None
        handlers = _script_handlers(app_context.application) if app_context is not None else []
        if not handlers:
            return  # e.g. after uninstall(): Bokeh builds on the loop
        doc = session_context.document
        async with _build_gate():  # queued builds wait here, holding no worker thread
            worker = asyncio.ensure_future(asyncio.to_thread(_build, handlers, doc))
            try:
                await asyncio.shield(worker)
            except asyncio.CancelledError:
                # a running thread cannot be stopped: keep the gate until it has finished
                await asyncio.gather(worker, return_exceptions=True)
                raise

    async def on_session_destroyed(self, session_context: Any) -> None:
        """The session's objects are released by one deferred full collection (:mod:`.heap`)."""
        heap.session_ended()


def _application_context(session_context: Any) -> Any:
    """The session's Bokeh ``ApplicationContext`` (None outside a server, e.g. ``--warm``)."""
    server_context = session_context.server_context
    return server_context.application_context if server_context is not None else None


def _script_handlers(application: Any) -> list[Handler]:
    return [h for h in application.handlers if isinstance(h, (CodeHandler, DirectoryHandler))]


def _build(handlers: list[Handler], doc: Any) -> None:
    """Run the script handlers on ``doc``, then validate it, as Bokeh's ``initialize_document`` does.

    On a worker thread, one build at a time per process.  The validation (0.2 s of Python
    for the explorer's page) is done here, not on the loop (:func:`install`).
    """
    with BUILD_LOCK:
        heap.before_build()  # a due full collection: this visitor waits for a page anyway
        for h in handlers:
            h.modify_document(doc)
            if h.failed:  # as Bokeh's Application.initialize_document reports it
                log.error("Error running application handler %r: %s %s", h, h.error, h.error_detail)
        if _VALIDATE.get("on", False):
            doc.validate()
        heap.after_build()  # the page's objects leave the collector's traversals


def add_builder(application: Any) -> bool:
    """Add one :class:`OffLoopBuilder` to a Bokeh ``Application`` with script handlers.

    Returns whether one was added (not twice, not to an application without a directory or
    script handler, e.g. Panel's admin page).
    """
    handlers = application.handlers
    if any(isinstance(h, OffLoopBuilder) for h in handlers) or not _script_handlers(application):
        return False
    application.add(OffLoopBuilder())
    return True


#: Documents whose page the application script has built (:func:`first_build`).
_BUILT: weakref.WeakSet[Any] = weakref.WeakSet()
_BUILT_LOCK = threading.Lock()


def first_build(doc: Any) -> bool:
    """True the first time it is asked for ``doc`` (or without a document), False after.

    The application script asks before building its page: with :func:`install`, Bokeh runs
    the script twice for each session (on a worker thread by :class:`OffLoopBuilder`, then
    on the loop), and the second run must leave the built document alone.
    """
    if doc is None:
        return True
    with _BUILT_LOCK:
        if doc in _BUILT:
            return False
        _BUILT.add(doc)
        return True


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
#: Whether :func:`install` is in force (:func:`uninstall` turns it off) / has registered.
_INSTALLED = False
_REGISTERED = False
#: Bokeh's document validation setting before :func:`install` ("on"), done by :func:`_build`.
_VALIDATE: dict[str, bool] = {}


def _on_session_created(session_context: Any) -> None:
    """``pn.state.on_session_created`` callback: give the session's application a builder."""
    app_context = _application_context(session_context) if _INSTALLED else None
    if app_context is not None:
        add_builder(app_context.application)


def install() -> None:
    """Build the sessions of every application that a Panel server of this process serves off its loop.

    Idempotent.  Registers a ``pn.state.on_session_created`` callback, which Panel runs on
    the loop before the session's handlers (:class:`OffLoopBuilder`), so it reaches
    applications created before this ran too: with ``--num-procs`` > 1, Panel runs the setup
    script in each forked process after its server exists.  Also sets the GIL's switch
    interval (:func:`switch_interval`) and loads the compiled kernels (:func:`warm_kernels`).
    """
    global _INSTALLED, _REGISTERED
    import panel as pn

    try:
        ms = switch_interval()
    except ValueError as exc:  # every page of this process names the setting (app/main.py)
        log.error("%s; keeping the switch interval %g ms", exc, 1000 * sys.getswitchinterval())
    else:
        _PREVIOUS_SWITCH.setdefault("s", sys.getswitchinterval())
        sys.setswitchinterval(ms / 1000)
    _INSTALLED = True
    heap.install()
    warm_kernels()
    if "on" not in _VALIDATE:  # validated off the loop by the builder (_build)
        _VALIDATE["on"] = bool(settings.perform_document_validation())
        settings.perform_document_validation.set_value(False)
    if not _REGISTERED:
        pn.state.on_session_created(_on_session_created)
        _REGISTERED = True


#: The process's kernel warm-up thread, once started (:func:`warm_kernels`).
_WARM: dict[str, threading.Thread] = {}
#: Seconds of the warm-up's first call of each kernel (empty on the numpy kernels).
_WARM_TIMES: dict[str, float] = {}


def warm_kernels() -> threading.Thread:
    """Load the compiled finite-volume kernels into this server process, off its loop.

    The first diffusive overlay of a process (D_r > 0: the ξ-march of the inflow scenes,
    the relaxation of the breaking wave) otherwise pays for loading numba's machine code
    from its cache: 0.3 s on the first step of D_r of the first visitor.  One daemon thread
    per process runs :func:`segcore.numerics.warm.warm` (two tiny solves; a compilation if
    the cache is cold, as the Docker image's build fills it) as the server starts.
    Idempotent: returns the thread started first.
    """
    if "thread" not in _WARM:
        _WARM["thread"] = threading.Thread(target=_warm, name="segcore-kernel-warm", daemon=True)
        _WARM["thread"].start()
    return _WARM["thread"]


def _warm() -> None:
    try:
        from segcore.numerics.warm import warm

        times = warm()
    except Exception:  # the explorer runs without it: the first overlay loads the kernels
        log.exception("the kernel warm-up failed")
        return
    _WARM_TIMES.update(times)
    if times:
        log.info(
            "segcore kernels loaded: 1D %.2f s, 2D %.2f s", times["column_s"], times["plane_s"]
        )


def uninstall() -> None:
    """Undo :func:`install` for sessions created from now on (tests)."""
    global _INSTALLED
    if "s" in _PREVIOUS_SWITCH:
        sys.setswitchinterval(_PREVIOUS_SWITCH.pop("s"))
    if _VALIDATE.pop("on", None) is not None:
        settings.perform_document_validation.unset_value()
    heap.uninstall()
    _INSTALLED = False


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
