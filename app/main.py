"""Entry point of the explorer: ``panel serve app`` (one :class:`Explorer` per session).

Gajjar & Gray (2014), J. Fluid Mech. 757 and Gajjar et al. (2016), J. Fluid Mech. 794,
made interactive.  Run from the project root (the flags are those of the Docker image)::

    panel serve app --address 0.0.0.0 --port 5006 --liveness --allow-websocket-origin=HOST:5006 \\
        --setup app/security.py --num-procs 2 --warm --check-unused-sessions 2000 \\
        --unused-session-lifetime 10000

``app/`` has an ``__init__.py``, so the Bokeh server loads the directory as a package and
this script imports its siblings relatively (no ``sys.path`` edits); ``segcore`` is the
installed package.

Admission control: a process holds at most ``SEGCORE_EXPLORER_MAX_SESSIONS`` sessions (see
:mod:`app.pool`); the next visitor gets a short "busy, retry shortly" page instead of a
stalled server.  A bad serving setting in the environment gives a page naming it.

The session is built on a worker thread, not on the server's event loop (:mod:`app.serving`,
installed by the setup script), with the document's model graph recomputed once.  Bokeh
then runs this script a second time for the same document, on the loop: it returns at once
(:func:`app.serving.first_build`).
"""

from __future__ import annotations

import contextlib

import panel as pn

from .pool import SESSIONS, env_int, get_pool, session_owner
from .serving import first_build, switch_interval
from .shell import Explorer
from .tuning import install_paint_fix

#: The page shown when the process is full (fixed text: nothing from the request).
BUSY = """
## The explorer is busy

All {cap} places of this server are taken. Please retry shortly: [reload this page](.)
(your link keeps its parameters when you reload it in the browser).
"""


def _admit() -> str | None:
    """None if this session may open, else the Markdown of the page to show instead."""
    try:
        cap = env_int("SEGCORE_EXPLORER_MAX_SESSIONS")
        get_pool()  # validates SEGCORE_EXPLORER_WORKERS and SEGCORE_EXPLORER_JOB_SECONDS
        switch_interval()  # validates SEGCORE_EXPLORER_SWITCH_MS (set by the setup script)
    except ValueError as exc:
        return f"## The explorer is misconfigured\n\n{exc}."
    key = session_owner()
    if key is not None and SESSIONS.open(key) > cap:
        SESSIONS.close(key)
        return BUSY.format(cap=cap)
    return None


def _build() -> None:
    """The session's page: the explorer, or the page saying why it cannot open."""
    # "mathjax": the figures' TeX labels (Bokeh math text) in every scene, also those built later
    pn.extension("katex", "mathjax", sizing_mode="stretch_width", notifications=False)
    refused = _admit()
    if refused is not None:
        pn.pane.Markdown(refused, disable_math=True, sizing_mode="stretch_width").servable(
            title="segcore explorer · busy"
        )
        return
    doc = pn.state.curdoc
    install_paint_fix(doc)
    # One recomputation of the document's model graph instead of one per root and per
    # JS callback attached while the page is laid out (seconds each: docs/hosting.md)
    with doc.models.freeze() if doc is not None else contextlib.nullcontext():
        Explorer().template().servable(title="segcore explorer")


if first_build(pn.state.curdoc):
    _build()
