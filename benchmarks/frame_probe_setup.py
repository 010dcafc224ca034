"""``panel serve --setup`` script of ``benchmarks/frame_probe.py``: check websocket frame order.

Runs the explorer's own setup (``app/security.py``), then wraps Tornado's
``WebSocketHandler.write_message`` to follow, per connection, the frames of each Bokeh
protocol message (header, metadata, content, then a header and the bytes of each buffer) and
to report, as lines starting ``PROBE`` on stderr, a frame that is not the one due (two
messages interleaved) and a frame written off the event-loop thread.  Bokeh's
``Message.send`` is replaced by one that holds the socket's write lock 10 ms between frames,
so that a writer that ignores the lock would land in between.
"""

from __future__ import annotations

import asyncio
import json
import runpy
import sys
import threading
from typing import Any

from bokeh.protocol import message as _message
from tornado.websocket import WebSocketHandler

runpy.run_path("app/security.py")

_state: dict[int, dict[str, Any]] = {}
_loop_thread: list[int] = []
_write = WebSocketHandler.write_message


def report(text: str) -> None:
    sys.stderr.write(f"PROBE {text}\n")
    sys.stderr.flush()


def _header(message: Any, binary: bool) -> dict[str, Any] | None:
    if binary:
        return None
    try:
        obj = json.loads(message)
    except (TypeError, ValueError):
        return None
    return obj if isinstance(obj, dict) and {"msgid", "msgtype"} <= set(obj) else None


def _check(st: dict[str, Any], message: Any, binary: bool) -> None:
    due, head = st["due"], _header(message, binary)
    if due == "header":
        if head is None:
            report(f"a header was due, got {'bytes' if binary else str(message)[:60]}")
            return
        st.update(due="metadata", type=head["msgtype"], left=head.get("num_buffers", 0))
    elif due in ("metadata", "content"):
        if head is not None:
            report(
                f"INTERLEAVED: a {head['msgtype']} header while the {due} of {st['type']} was due"
            )
        st["due"] = (
            "content" if due == "metadata" else ("buffer header" if st["left"] else "header")
        )
    elif due == "buffer header":
        if binary or head is not None:
            report(f"INTERLEAVED: a buffer header of {st['type']} was due")
        st["due"] = "buffer"
    else:
        if not binary:
            report(f"INTERLEAVED: the bytes of a buffer of {st['type']} were due")
        st["left"] -= 1
        st["due"] = "buffer header" if st["left"] else "header"


def write_message(self: WebSocketHandler, message: Any, binary: bool = False) -> Any:
    if not _loop_thread:
        _loop_thread.append(threading.get_ident())
    if threading.get_ident() != _loop_thread[0]:
        report(f"a frame written off the event loop, thread {threading.current_thread().name}")
    _check(_state.setdefault(id(self), {"due": "header"}), message, binary)
    return _write(self, message, binary=binary)


async def send(self: Any, conn: Any) -> int:
    """Bokeh's ``Message.send`` with 10 ms pauses between the frames, under the lock."""
    if conn is None:
        raise ValueError("Cannot send to connection None")
    with await conn.write_lock.acquire():
        for frame in (self.header_json, self.metadata_json, self.content_json):
            await conn.write_message(frame, locked=False)
            await asyncio.sleep(0.01)
        return await self.write_buffers(conn, locked=False)


WebSocketHandler.write_message = write_message  # type: ignore[method-assign]
_message.Message.send = send  # type: ignore[method-assign]
report("installed")
