"""Garbage collection of a server process: no full collection in the middle of a slider step.

The explorer (Gajjar & Gray 2014, *J. Fluid Mech.* 757; Gajjar *et al.* 2016, *J. Fluid
Mech.* 794) keeps every open session's page in one process: figures, widgets and their Bokeh
models, hundreds of thousands of Python objects each.  CPython collects its oldest
generation whenever the objects that survived the younger collections have grown by a
quarter since the last full collection, and a full collection traverses every object of
every session: 100–380 ms with eight sessions open (measured with ``gc.callbacks`` while
``benchmarks/bench_browser.py`` ran, 16 full collections in three minutes).  It falls
wherever it falls, so now and then one session's slider step waits for it: that was the
tail of the steps' latency.

The policy, installed by :func:`app.serving.install` (the server's setup script):

- when a session's page is built (:func:`after_build`, on the building thread), the young
  garbage of the build is collected (``gc.collect(1)``, a few ms) and every object then
  alive is moved to the permanent generation (``gc.freeze()``), which collections never
  traverse.  The collections that follow traverse only what was made since: a few ms;
- the frozen objects of an ended session are then out of the collector's reach: its
  reference cycles stay in memory until a full collection.  One runs (the frozen objects
  given back, everything collected, the survivors frozen again) when nobody is there to
  feel its pause: :data:`COLLECT_DELAY_S` after the last open session of the process has
  ended (:func:`session_ended`, on the server's loop), or, if sessions stay open all along,
  as soon as :data:`COLLECT_AFTER_ENDED` sessions have ended since the last one.  That
  bounds the memory held by ended sessions (a few MB each) and keeps the pause (the
  100–380 ms above) out of the steps of a class at work, but for one in
  :data:`COLLECT_AFTER_ENDED` session ends.  (A larger bound holds more memory: with 24,
  ``benchmarks/bench_load.py`` ended its 100 open/close cycles at 1.14× the RSS, as the
  freed memory of many sessions stays with the process; with 8, at 1.01×.)

:func:`uninstall` gives the frozen objects back and stops the policy (tests).
"""

from __future__ import annotations

import asyncio
import gc
import logging
import threading
import time
from typing import Any

__all__ = [
    "COLLECT_AFTER_ENDED",
    "COLLECT_DELAY_S",
    "active",
    "after_build",
    "collect_now",
    "install",
    "session_ended",
    "stats",
    "uninstall",
]

log = logging.getLogger(__name__)

#: Seconds after the last open session has ended at which the full collection runs.
COLLECT_DELAY_S = 0.5
#: Ended sessions after which the full collection runs even with sessions open.
COLLECT_AFTER_ENDED = 8

_LOCK = threading.Lock()
_STATE: dict[str, Any] = {
    "on": False,
    "pending": None,  # the scheduled collection (an asyncio TimerHandle)
    "open": 0,  # sessions built and not ended
    "ended": 0,  # sessions ended since the last full collection
    "collections": 0,
    "pause_ms": 0.0,
}


def install() -> None:
    """Turn the policy on for this process (idempotent)."""
    _STATE["on"] = True


def uninstall() -> None:
    """Turn it off and give every frozen object back to the collector."""
    with _LOCK:
        _STATE.update(on=False, open=0, ended=0)
        pending = _STATE["pending"]
        _STATE["pending"] = None
    if pending is not None:
        pending.cancel()
    gc.unfreeze()


def active() -> bool:
    """Whether the policy is on."""
    return bool(_STATE["on"])


def after_build() -> None:
    """A session's page is built: collect its young garbage, freeze what is alive."""
    if not _STATE["on"]:
        return
    with _LOCK:
        _STATE["open"] += 1
        gc.collect(1)
        gc.freeze()


def collect_now() -> float:
    """One full collection of everything, frozen objects included; refreeze; its pause (ms)."""
    with _LOCK:
        t0 = time.perf_counter()
        gc.unfreeze()
        gc.collect()
        if _STATE["on"]:
            gc.freeze()
        ms = 1e3 * (time.perf_counter() - t0)
        _STATE["ended"] = 0
        _STATE["collections"] += 1
        _STATE["pause_ms"] = ms
    log.info("full collection after sessions ended: %.0f ms", ms)
    return ms


def _deferred() -> None:
    with _LOCK:
        _STATE["pending"] = None
        idle = _STATE["open"] == 0
    if idle:  # still nobody there
        collect_now()


def session_ended() -> str:
    """A session ended (on the server's loop): "now", "scheduled" or "later" for its collection.

    "now": :data:`COLLECT_AFTER_ENDED` sessions have ended since the last full collection,
    which ran at once; "scheduled": it was the last open session, the collection runs
    :data:`COLLECT_DELAY_S` later unless a session opens in between; "later": neither (or
    the policy is off, or no loop runs).
    """
    if not _STATE["on"]:
        return "later"
    with _LOCK:
        _STATE["open"] = max(0, _STATE["open"] - 1)
        _STATE["ended"] += 1
        bound, idle = _STATE["ended"] >= COLLECT_AFTER_ENDED, _STATE["open"] == 0
    if bound:
        collect_now()
        return "now"
    if not idle:
        return "later"
    try:
        loop = asyncio.get_running_loop()
    except RuntimeError:
        return "later"
    with _LOCK:
        if _STATE["pending"] is None:
            _STATE["pending"] = loop.call_later(COLLECT_DELAY_S, _deferred)
    return "scheduled"


def stats() -> dict[str, float]:
    """Objects frozen, sessions open and ended since the last full collection, full
    collections run by the policy and the last one's pause (ms)."""
    return {
        "frozen": float(gc.get_freeze_count()),
        "open": float(_STATE["open"]),
        "ended": float(_STATE["ended"]),
        "collections": float(_STATE["collections"]),
        "last_pause_ms": float(_STATE["pause_ms"]),
    }
