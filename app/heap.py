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
  once :data:`COLLECT_AFTER_ENDED` sessions have ended since the last one *and* no document
  of the process has changed for :data:`QUIET_S` (:func:`activity`, called on every change
  of every session's document: a slider step begins with one).  A full collection with
  that many ended sessions takes up to 0.9 s (the same ``gc.callbacks`` timing); run at
  once, it fell into whichever step was under way.  A class that never pauses for
  :data:`QUIET_S` gets it after :data:`MAX_WAIT_S`, or once :data:`MAX_ENDED` sessions
  have ended, whichever is first: that bounds the memory held by ended sessions (a few MB
  each).  (A larger bound holds more memory: with 24, ``benchmarks/bench_load.py`` ended
  its 100 open/close cycles at 1.14× the RSS, as the freed memory of many sessions stays
  with the process; with 8, at 1.01×.)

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
    "MAX_ENDED",
    "MAX_WAIT_S",
    "QUIET_S",
    "active",
    "activity",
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
#: Ended sessions after which the full collection runs with sessions open, at a quiet moment.
COLLECT_AFTER_ENDED = 8
#: Seconds without a change to any document that make a quiet moment.
QUIET_S = 1.0
#: Seconds after :data:`COLLECT_AFTER_ENDED` was reached at which it runs, quiet or not.
MAX_WAIT_S = 120.0
#: Ended sessions at which it runs at once, quiet or not.
MAX_ENDED = 24

_LOCK = threading.Lock()
_STATE: dict[str, Any] = {
    "on": False,
    "pending": None,  # the scheduled check (an asyncio TimerHandle)
    "last_change": 0.0,  # time.monotonic() of the last document change (activity())
    "due_since": None,  # when COLLECT_AFTER_ENDED was reached (monotonic), or None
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
        _STATE.update(on=False, open=0, ended=0, due_since=None)
        pending = _STATE["pending"]
        _STATE["pending"] = None
    if pending is not None:
        pending.cancel()
    gc.unfreeze()


def active() -> bool:
    """Whether the policy is on."""
    return bool(_STATE["on"])


def activity(event: Any) -> None:
    """A document changed (a Bokeh ``Document.on_change`` callback): no quiet moment now."""
    _STATE["last_change"] = time.monotonic()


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
        _STATE["due_since"] = None
        _STATE["collections"] += 1
        _STATE["pause_ms"] = ms
    log.info("full collection after sessions ended: %.0f ms", ms)
    return ms


def _wait(now: float) -> float | None:
    """Under the lock: 0 if the collection is to run now, else the seconds until it may
    (None: not due).  The idle case (nobody open) runs; a due one waits for a quiet moment."""
    if _STATE["open"] == 0:
        return 0.0
    due_since = _STATE["due_since"]
    if due_since is None:
        return None
    if _STATE["ended"] >= MAX_ENDED:
        return 0.0
    quiet_in = QUIET_S - (now - _STATE["last_change"])
    return max(0.0, min(quiet_in, MAX_WAIT_S - (now - due_since)))


def _check() -> None:
    """The scheduled check (on the loop): collect now, wait on, or stop."""
    with _LOCK:
        _STATE["pending"] = None
        wait = _wait(time.monotonic()) if _STATE["on"] else None
    if wait == 0.0:
        collect_now()
    elif wait is not None:
        _schedule(wait)


def _schedule(delay: float) -> bool:
    """Check again in ``delay`` s on the running loop (one pending check); False: no loop."""
    try:
        loop = asyncio.get_running_loop()
    except RuntimeError:
        return False
    with _LOCK:
        if _STATE["pending"] is None:
            _STATE["pending"] = loop.call_later(delay, _check)
    return True


def session_ended() -> str:
    """A session ended (on the server's loop): "scheduled", "quiet", "now" or "later".

    "scheduled": it was the last open session, the collection runs :data:`COLLECT_DELAY_S`
    later unless a session opens in between; "quiet": :data:`COLLECT_AFTER_ENDED` sessions
    have ended since the last full collection, which runs at the next quiet moment (at once
    if the process is quiet now, and at the latest after :data:`MAX_WAIT_S`); "now": that
    many have ended and no loop runs to wait on (or :data:`MAX_ENDED` have), so it ran at
    once; "later": neither (or the policy is off).
    """
    if not _STATE["on"]:
        return "later"
    now = time.monotonic()
    with _LOCK:
        _STATE["open"] = max(0, _STATE["open"] - 1)
        _STATE["ended"] += 1
        idle = _STATE["open"] == 0
        if _STATE["ended"] >= COLLECT_AFTER_ENDED and _STATE["due_since"] is None:
            _STATE["due_since"] = now
        wait = None if idle else _wait(now)
        force = _STATE["ended"] >= MAX_ENDED
    if idle:
        return "scheduled" if _schedule(COLLECT_DELAY_S) else "later"
    if wait is None:
        return "later"
    if force or not _schedule(wait):
        collect_now()
        return "now"
    return "quiet"


def stats() -> dict[str, float]:
    """Objects frozen, sessions open and ended since the last full collection, full
    collections run by the policy and the last one's pause (ms), whether one is due and the
    seconds since the last document change."""
    return {
        "frozen": float(gc.get_freeze_count()),
        "open": float(_STATE["open"]),
        "ended": float(_STATE["ended"]),
        "collections": float(_STATE["collections"]),
        "last_pause_ms": float(_STATE["pause_ms"]),
        "due": float(_STATE["due_since"] is not None),
        "since_change_s": time.monotonic() - float(_STATE["last_change"]),
    }
