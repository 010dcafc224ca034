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
  ended (:func:`session_ended`, on the server's loop).  If sessions stay open all along, it
  is due once :data:`COLLECT_AFTER_ENDED` sessions have ended since the last one, and runs
  when the next page is built (:func:`before_build`, on the building thread, before the
  build): that visitor is waiting for a page anyway, and the open sessions' steps pause as
  they would at any moment.  A full collection with that many ended sessions took 850–890
  ms (the same ``gc.callbacks`` timing).  Run as soon as the eighth session ended, it fell
  into whichever step was under way.  (Run at the first second in which no document
  changed, it fell into the step that ended the pause: in the browser benchmark, the first
  step after a scroll, 391–1179 ms.)  With no page built it runs :data:`MAX_WAIT_S` after
  it fell due, or as soon as :data:`MAX_ENDED` sessions have ended: that bounds the memory
  held by ended sessions (a few MB each) and the pause, which grows with them.  (A larger
  bound holds more memory: with 24, ``benchmarks/bench_load.py`` ended its 100 open/close
  cycles at 1.14× the RSS, as the freed memory of many sessions stays with the process;
  with 8, at 1.01×.)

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
    "active",
    "after_build",
    "before_build",
    "collect_now",
    "install",
    "session_ended",
    "stats",
    "uninstall",
]

log = logging.getLogger(__name__)

#: Seconds after the last open session has ended at which the full collection runs.
COLLECT_DELAY_S = 0.5
#: Ended sessions at which the full collection falls due with sessions open (next build).
COLLECT_AFTER_ENDED = 8
#: Seconds after it fell due at which it runs if no page has been built.
MAX_WAIT_S = 60.0
#: Ended sessions at which it runs at once.
MAX_ENDED = 12

_LOCK = threading.Lock()
_STATE: dict[str, Any] = {
    "on": False,
    "pending": None,  # the scheduled check (an asyncio TimerHandle)
    "due_since": None,  # time.monotonic() when COLLECT_AFTER_ENDED was reached, or None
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


def before_build() -> bool:
    """A session's page is about to be built (on the building thread): run the full
    collection if it is due; whether it ran."""
    with _LOCK:
        due = _STATE["on"] and _STATE["due_since"] is not None
    if due:
        collect_now()
    return bool(due)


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
        _STATE.update(ended=0, due_since=None, pause_ms=ms)
        _STATE["collections"] += 1
    log.info("full collection after sessions ended: %.0f ms", ms)
    return ms


def _wait(now: float) -> float | None:
    """Under the lock: the seconds until the collection runs (0: now; None: not scheduled).

    Nobody open: now.  Due: at :data:`MAX_WAIT_S` after it fell due (a build may run it
    first), now at :data:`MAX_ENDED` ended sessions.
    """
    if _STATE["ended"] == 0:
        return None  # nothing to collect (a collection ran since)
    if _STATE["open"] == 0 or _STATE["ended"] >= MAX_ENDED:
        return 0.0
    if _STATE["due_since"] is None:
        return None
    return max(0.0, MAX_WAIT_S - (now - _STATE["due_since"]))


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
    """A check in ``delay`` s on the running loop (one pending: the earlier); False: no loop."""
    try:
        loop = asyncio.get_running_loop()
    except RuntimeError:
        return False
    with _LOCK:
        pending = _STATE["pending"]
        if pending is not None and pending.when() <= loop.time() + delay:
            return True
        _STATE["pending"] = loop.call_later(delay, _check)
    if pending is not None:
        pending.cancel()
    return True


def session_ended() -> str:
    """A session ended (on the server's loop): "scheduled", "due", "now" or "later".

    "scheduled": it was the last open session, the collection runs :data:`COLLECT_DELAY_S`
    later unless a session opens in between; "due": :data:`COLLECT_AFTER_ENDED` sessions
    have ended since the last full collection, which runs at the next page build or
    :data:`MAX_WAIT_S` after it fell due; "now": it ran at once (:data:`MAX_ENDED` ended
    sessions, or no loop to wait on); "later": none of these (or the policy is off).
    """
    if not _STATE["on"]:
        return "later"
    with _LOCK:
        _STATE["open"] = max(0, _STATE["open"] - 1)
        _STATE["ended"] += 1
        idle = _STATE["open"] == 0
        if _STATE["ended"] >= COLLECT_AFTER_ENDED and _STATE["due_since"] is None:
            _STATE["due_since"] = time.monotonic()
        wait = None if idle else _wait(time.monotonic())
    if idle:
        return "scheduled" if _schedule(COLLECT_DELAY_S) else "later"
    if wait is None:
        return "later"
    if wait == 0.0 or not _schedule(wait):
        collect_now()
        return "now"
    return "due"


def stats() -> dict[str, float]:
    """Objects frozen, sessions open and ended since the last full collection, full
    collections run by the policy and the last one's pause (ms), and whether one is due."""
    return {
        "frozen": float(gc.get_freeze_count()),
        "open": float(_STATE["open"]),
        "ended": float(_STATE["ended"]),
        "collections": float(_STATE["collections"]),
        "last_pause_ms": float(_STATE["pause_ms"]),
        "due": float(_STATE["due_since"] is not None),
    }
