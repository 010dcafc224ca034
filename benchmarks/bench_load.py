"""The classroom scenario: many explorer sessions at once against the Docker image's CMD.

The server is the Dockerfile's CMD, run outside Docker from the project root with the image's
ENV (only ``--port`` and the websocket origin changed to a free loopback port).  The clients
are **Bokeh-protocol clients** (``bokeh.client.pull_session``: the websocket a browser opens,
the session created by the server running the app, the whole document pulled), not
browsers: 30 Chromium pages do not fit next to the server on this 2-core machine.

1. Quiet baseline: one session alone moves the γ slider of the flux scene ``--moves`` times;
   the update latency is the time from sending the new value to the first document patch
   the server sends back.
2. Classroom: ``--sessions`` sessions open within ``--open-window`` seconds (time to first
   render = ``pull_session`` time); each moves its slider ``--moves`` times spread over
   ``--duration`` seconds.  ``/liveness`` is polled every 0.25 s the whole time.
3. RSS (all server processes): idle, with the sessions open, and after ``--cycles``
   open/close cycles (measured once the closed sessions have expired).

Usage::

    python benchmarks/bench_load.py [--sessions 30] [--cycles 100] [--json out.json]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import re
import shlex
import socket
import statistics
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
CLIENTS = {
    "light": "Bokeh-protocol clients (raw websockets, one asyncio loop; the document's JSON "
    "parsed, not turned into models), not browsers",
    "full": "Bokeh-protocol clients (bokeh.client.pull_session, 30 threads of one process), "
    "not browsers",
}


def docker_cmd_and_env() -> tuple[list[str], dict[str, str]]:
    """The Dockerfile's CMD argv and ENV (continuation lines joined)."""
    text = re.sub(r"\\\n", " ", (ROOT / "Dockerfile").read_text())
    cmd, env = None, {}
    for line in text.splitlines():
        word, _, rest = line.strip().partition(" ")
        if word == "CMD":
            cmd = json.loads(rest)
        elif word == "ENV":
            env.update(item.split("=", 1) for item in shlex.split(rest))
    assert cmd is not None, "no CMD in the Dockerfile"
    return cmd, env


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def start_server(port: int, log: Path) -> subprocess.Popen[bytes]:
    """The Docker CMD on 127.0.0.1:``port``; its output goes to ``log``."""
    argv, image_env = docker_cmd_and_env()
    argv = list(argv)
    argv[argv.index("--port") + 1] = str(port)
    argv[argv.index("--allow-websocket-origin") + 1] = f"127.0.0.1:{port}"
    argv[argv.index("--address") + 1] = "127.0.0.1"
    env = {**os.environ, **image_env}
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    # its own process group: --num-procs forks children that outlive a terminated parent
    with open(log, "wb") as out:
        proc = subprocess.Popen(argv, cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)  # fmt: skip
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=5):
                return proc
        except OSError:
            time.sleep(0.5)
    stop_server(proc)
    raise RuntimeError("the server did not answer /liveness within 180 s")


def stop_server(proc: subprocess.Popen[bytes]) -> None:
    """Stop the server and its forked processes (the whole process group)."""
    import signal

    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=30)
    except (ProcessLookupError, subprocess.TimeoutExpired):
        pass
    try:  # whatever of the group is left (forked processes)
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


def server_errors(log: Path) -> list[str]:
    """The server's logged errors and tracebacks (one line each)."""
    lines = log.read_text(errors="replace").splitlines()
    return [ln.strip()[:300] for ln in lines if "Traceback" in ln or " ERROR" in ln]


def server_rss_mb(proc: subprocess.Popen[bytes]) -> float:
    """Resident memory of the server and its child processes (MB)."""
    pids = [proc.pid]
    try:
        pids += [int(p) for p in Path(f"/proc/{proc.pid}/task/{proc.pid}/children")
                 .read_text().split()]  # fmt: skip
    except OSError:
        pass
    total = 0
    for pid in pids:
        try:
            for line in Path(f"/proc/{pid}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    total += int(line.split()[1])
        except OSError:
            pass
    return total / 1024


class Liveness(threading.Thread):
    """Polls ``/liveness`` every 0.25 s, recording each answer time under the current phase.

    Also samples the machine's 1-minute load average once a second (the machine is shared).
    A request without an answer within 30 s counts as an error and as 30 s.
    """

    def __init__(self, port: int) -> None:
        super().__init__(daemon=True)
        self.url = f"http://127.0.0.1:{port}/liveness"
        self.phase = "idle"
        self.times: dict[str, list[float]] = {}
        self.errors: dict[str, int] = {}
        self.load: list[float] = []
        self.stop = threading.Event()

    def run(self) -> None:
        last_load = 0.0
        while not self.stop.wait(0.25):
            phase = self.phase
            t0 = time.perf_counter()
            try:
                with urllib.request.urlopen(self.url, timeout=30) as r:
                    r.read()
            except OSError:
                self.errors[phase] = self.errors.get(phase, 0) + 1
            self.times.setdefault(phase, []).append(time.perf_counter() - t0)
            if t0 - last_load >= 1.0:
                self.load.append(os.getloadavg()[0])
                last_load = t0

    def summary(self, phase: str) -> dict[str, Any]:
        xs = self.times.get(phase, [])
        return {"p95": _pct(xs, 95), "max": max(xs, default=None), "n": len(xs),
                "errors": self.errors.get(phase, 0)}  # fmt: skip


def _register_models() -> None:
    """Import the custom Bokeh models of Panel and of the app (the client must know them)."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    import importlib
    import pkgutil

    import panel.models

    for m in pkgutil.walk_packages(panel.models.__path__, "panel.models."):
        try:
            importlib.import_module(m.name)
        except Exception:  # optional models with missing extras
            pass
    from bokeh.core.has_props import _default_resolver

    import app.figures  # noqa: F401
    import app.shell  # noqa: F401

    # The server's --warm run imports the app's modules once more, so Panel names the
    # server's copy of a custom component ``PageBridge2`` (Panel counts per class name);
    # the client resolves such names to its own (identical) class.
    known = _default_resolver._known_models  # the registry itself (the property copies it)
    for name, cls in list(known.items()):
        if re.fullmatch(r"[A-Za-z_]\w*[^\d]1", name):  # Panel's first of that name
            for k in range(2, 6):
                known.setdefault(f"{name[:-1]}{k}", cls)


class Client:
    """One Bokeh-protocol session of the app; moves the γ slider of the flux scene."""

    def __init__(self, url: str) -> None:
        from bokeh.client import pull_session

        _register_models()
        t0 = time.perf_counter()
        self.session = pull_session(url=url)
        self.first_render = time.perf_counter() - t0
        doc = self.session.document
        # the γ slider: the flux scene's slider at γ's default 0.9 with γ's step 0.005
        sliders = [m for m in doc.models if type(m).__name__ == "Slider"
                   and m.value == 0.9 and m.step == 0.005]  # fmt: skip
        if not sliders:
            raise RuntimeError("no γ slider in the pulled document")
        self.slider = sliders[0]
        self._patched = False
        doc.on_change(self._on_change)

    def _on_change(self, event: Any) -> None:
        if getattr(event, "setter", None) is self.session:  # a patch from the server
            self._patched = True

    def move(self, value: float, timeout: float = 60.0) -> float:
        """Send a slider value; seconds until the server's first patch (inf on timeout).

        Raises ``ConnectionError`` at once if the websocket was closed (no 60 s wait).
        """
        if not self.session.connected:
            raise ConnectionError("the websocket was closed")
        conn = self.session._connection
        loop = conn._loop
        self._patched = False
        timed_out = []
        handle = loop.call_later(timeout, lambda: (timed_out.append(1), loop.stop()))
        t0 = time.perf_counter()
        self.slider.value = value
        conn._loop_until(lambda: self._patched)
        dt = time.perf_counter() - t0
        loop.remove_timeout(handle)
        return float("inf") if timed_out else dt

    def close(self) -> None:
        self.session.close()


class LightClient:
    """A Bokeh-protocol session that does what a browser's websocket does, and no more.

    It opens the session's websocket (the server creates the session, runs the app and sends
    the whole document, as for a browser), parses the document's JSON to find the γ slider,
    and then sends slider values as ``PATCH-DOC`` messages.  Unlike ``pull_session`` it does
    not turn the document into Bokeh models: in a real class every browser decodes its page
    on its own machine, while here 30 clients share the server's two cores and one Python
    process, where ``pull_session`` costs 0.8–1 s of CPU per session and up to 0.1 s per
    patch (measured), time that would be counted as the server's.

    All clients run as coroutines of one asyncio loop; a message's arrival time is taken when
    its last frame has been read.
    """

    def __init__(self, url: str) -> None:
        self.url = url.replace("http://", "ws://", 1) + "/ws"
        self.socket: Any = None
        self.slider_id: str | None = None
        self.first_render = float("nan")
        self._patch: asyncio.Event | None = None
        self._reader: asyncio.Task[None] | None = None
        self._msgid = 0
        self.closed = False

    async def open(self, timeout: float = 120.0) -> LightClient:
        from bokeh.util.token import generate_jwt_token, generate_session_id
        from tornado.websocket import websocket_connect

        t0 = time.perf_counter()
        token = generate_jwt_token(generate_session_id())
        self.socket = await asyncio.wait_for(
            websocket_connect(self.url, subprotocols=["bokeh", token], max_message_size=2**30),
            timeout,
        )
        msgtype, _ = await asyncio.wait_for(self._message(), timeout)
        if msgtype != "ACK":
            raise RuntimeError(f"expected ACK, got {msgtype}")
        await self._send("PULL-DOC-REQ", {})
        while True:
            msgtype, content = await asyncio.wait_for(self._message(parse=True), timeout)
            if msgtype == "PULL-DOC-REPLY":
                break
        self.first_render = time.perf_counter() - t0
        self.slider_id = _find_slider(content["doc"])
        if self.slider_id is None:
            raise RuntimeError("no γ slider in the pulled document")
        self._patch = asyncio.Event()
        self._reader = asyncio.ensure_future(self._read_forever())
        return self

    async def _frame(self) -> str | bytes:
        frame = await self.socket.read_message()
        if frame is None:
            self.closed = True
            raise ConnectionError("the websocket was closed")
        return frame

    async def _message(self, parse: bool = False) -> tuple[str, Any]:
        """One whole message: header, metadata, content, then each buffer's two frames."""
        header = json.loads(await self._frame())
        await self._frame()  # metadata
        content = await self._frame()
        for _ in range(2 * header.get("num_buffers", 0)):
            await self._frame()
        return header["msgtype"], (json.loads(content) if parse else None)

    async def _read_forever(self) -> None:
        try:
            while True:
                msgtype, _ = await self._message()
                if msgtype == "PATCH-DOC" and self._patch is not None:
                    self._patch.set()
        except ConnectionError:
            if self._patch is not None:
                self._patch.set()  # wake a waiting move, which then sees `closed`

    async def _send(self, msgtype: str, content: dict[str, Any]) -> None:
        self._msgid += 1
        header = {"msgid": str(self._msgid), "msgtype": msgtype}
        for part in (header, {}, content):
            await self.socket.write_message(json.dumps(part))

    async def move(self, value: float, timeout: float = 60.0) -> float:
        """Send a slider value; seconds until the server's next patch (inf on timeout)."""
        if self.closed or self._patch is None:
            raise ConnectionError("the websocket was closed")
        self._patch.clear()
        event = {"kind": "ModelChanged", "model": {"id": self.slider_id}, "attr": "value",
                 "new": value}  # fmt: skip
        t0 = time.perf_counter()
        await self._send("PATCH-DOC", {"events": [event]})
        try:
            await asyncio.wait_for(self._patch.wait(), timeout)
        except TimeoutError:
            return float("inf")
        if self.closed:
            raise ConnectionError("the websocket was closed")
        return time.perf_counter() - t0

    async def close(self) -> None:
        if self._reader is not None:
            self._reader.cancel()
        if self.socket is not None:
            self.socket.close()


def _find_slider(node: Any) -> str | None:
    """The id of the flux scene's γ slider (value 0.9, step 0.005) in a document's JSON."""
    stack = [node]
    while stack:
        x = stack.pop()
        if isinstance(x, dict):
            attrs = x.get("attributes")
            if (x.get("name") == "Slider" and isinstance(attrs, dict)
                    and attrs.get("value") == 0.9 and attrs.get("step") == 0.005):  # fmt: skip
                return str(x["id"])
            stack.extend(x.values())
        elif isinstance(x, list):
            stack.extend(x)
    return None


async def _quiet_light(url: str, moves: int) -> list[float]:
    c = await LightClient(url).open()
    await c.move(0.5)  # warm
    lat = []
    for i in range(moves):
        lat.append(await c.move(0.3 + 0.6 * ((i * 0.37) % 1.0)))
        await asyncio.sleep(0.3)
    await c.close()
    return lat


async def _classroom_light(url: str, sessions: int, window: float, moves: int,
                           duration: float) -> dict[str, Any]:  # fmt: skip
    out: dict[str, Any] = {"first_render": [], "latency": [], "errors": [], "clients": [],
                           "timeline": []}  # fmt: skip
    start = time.perf_counter()

    async def student(i: int) -> None:
        await asyncio.sleep(window * i / max(sessions - 1, 1))
        try:
            c = await LightClient(url).open()
        except Exception as exc:
            out["errors"].append(f"open: {type(exc).__name__}: {exc}")
            return
        out["first_render"].append(c.first_render)
        out["clients"].append(c)
        for k in range(moves):
            await asyncio.sleep(duration / moves)
            try:
                dt = await c.move(0.3 + 0.6 * (((i + 1) * 0.61 + k * 0.37) % 1.0))
            except ConnectionError as exc:
                out["errors"].append(f"move: {exc} ({moves - k} moves not made)")
                return
            if dt == float("inf"):
                out["errors"].append("move: no answer within 60 s")
            else:
                out["latency"].append(dt)
                out["timeline"].append((round(time.perf_counter() - start - dt, 3), round(dt, 4)))

    await asyncio.gather(*(student(i) for i in range(sessions)))
    return out


async def _cycles_light(url: str, n: int) -> list[str]:
    errors = []
    for _ in range(n):
        try:
            await (await LightClient(url).open()).close()
        except Exception as exc:
            errors.append(f"cycle: {type(exc).__name__}: {exc}")
    return errors


def _pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, max(0, round(q / 100 * (len(xs) - 1))))] if xs else float("nan")


def quiet_baseline(url: str, moves: int) -> list[float]:
    c = Client(url)
    c.move(0.5)  # warm
    lat = []
    for i in range(moves):
        lat.append(c.move(0.3 + 0.6 * ((i * 0.37) % 1.0)))
        time.sleep(0.3)
    c.close()
    return lat


def classroom(url: str, sessions: int, window: float, moves: int, duration: float) -> dict:
    out: dict[str, Any] = {"first_render": [], "latency": [], "errors": []}
    lock = threading.Lock()
    clients: list[Client] = []

    def student(i: int) -> None:
        time.sleep(window * i / max(sessions - 1, 1))
        try:
            c = Client(url)
        except Exception as exc:
            with lock:
                out["errors"].append(f"open: {type(exc).__name__}: {exc}")
            return
        with lock:
            out["first_render"].append(c.first_render)
            clients.append(c)
        for k in range(moves):
            time.sleep(duration / moves)
            try:
                dt = c.move(0.3 + 0.6 * (((i + 1) * 0.61 + k * 0.37) % 1.0))
            except ConnectionError as exc:
                with lock:
                    out["errors"].append(f"move: {exc} ({moves - k} moves not made)")
                return
            except Exception as exc:
                dt = float("inf")
                with lock:
                    out["errors"].append(f"move: {type(exc).__name__}: {exc}")
            with lock:
                if dt == float("inf"):
                    out["errors"].append("move: no answer within 60 s")
                else:
                    out["latency"].append(dt)

    threads = [threading.Thread(target=student, args=(i,)) for i in range(sessions)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    out["clients"] = clients
    return out


def cycles(url: str, n: int) -> list[str]:
    errors = []
    for _ in range(n):
        try:
            Client(url).close()
        except Exception as exc:
            errors.append(f"cycle: {type(exc).__name__}: {exc}")
    return errors


def _phases(a: argparse.Namespace) -> Any:
    """The three phases' functions for ``--client`` (light: coroutines run to completion)."""
    if a.client == "full":
        close_all = lambda clients: [c.close() for c in clients]  # noqa: E731
        return quiet_baseline, classroom, cycles, close_all
    run = asyncio.get_event_loop().run_until_complete

    async def close_all(clients: list[LightClient]) -> None:
        await asyncio.gather(*(c.close() for c in clients))

    return (lambda *p: run(_quiet_light(*p)), lambda *p: run(_classroom_light(*p)),
            lambda *p: run(_cycles_light(*p)), lambda cs: run(close_all(cs)))  # fmt: skip


def _measure(a: argparse.Namespace, log: Path) -> dict[str, Any]:
    """Run the three phases against a fresh server; the raw measurements."""
    asyncio.set_event_loop(asyncio.new_event_loop())
    quiet, room, cyc, close_all = _phases(a)
    port = free_port()
    url = f"http://127.0.0.1:{port}/app"
    proc = start_server(port, log)
    live = Liveness(port)
    out: dict[str, Any] = {"load_start": os.getloadavg()}
    try:
        time.sleep(2)
        out["rss_idle"] = server_rss_mb(proc)
        live.start()
        live.phase = "quiet"
        out["quiet"] = quiet(url, a.moves)
        live.phase = "classroom"
        out["room"] = room(url, a.sessions, a.open_window, a.moves, a.duration)
        out["rss_open"] = server_rss_mb(proc)
        live.phase = "closing"
        close_all(out["room"].pop("clients"))
        live.phase = "cycles"
        errs = cyc(url, 1)
        time.sleep(14)  # closed sessions expire (check 2 s + lifetime 10 s)
        out["rss_first"] = server_rss_mb(proc)
        errs += cyc(url, max(a.cycles - 1, 0))
        time.sleep(14)
        out["rss_cycles"] = server_rss_mb(proc)
        out["cycle_errors"] = errs
    finally:
        live.stop.set()
        stop_server(proc)
    out["live"] = live
    out["load_end"] = os.getloadavg()
    return out


def _report(a: argparse.Namespace, m: dict[str, Any], server_errs: list[str]) -> dict[str, Any]:
    room, quiet, live = m["room"], m["quiet"], m["live"]
    lat, fr = room["latency"], room["first_render"]
    load = live.load or [float("nan")]
    res = {
        "clients": CLIENTS[a.client],
        "load_average": {
            "start": m["load_start"],
            "end": m["load_end"],
            "during_1min": {"min": min(load), "median": statistics.median(load), "max": max(load)},
        },  # fmt: skip
        "cpus": os.cpu_count(),
        "settings": vars(a) | {"json": str(a.json)},
        "first_render_s": {
            "median": statistics.median(fr) if fr else None,
            "p95": _pct(fr, 95),
            "n": len(fr),
        },  # fmt: skip
        "quiet_update_s": {"p50": _pct(quiet, 50), "p95": _pct(quiet, 95), "n": len(quiet)},
        "update_s": {"p50": _pct(lat, 50), "p95": _pct(lat, 95), "n": len(lat)},
        "liveness_s": live.summary("classroom"),
        "liveness_s_by_phase": {p: live.summary(p) for p in live.times},
        "rss_mb": {
            "idle": m["rss_idle"],
            "open": m["rss_open"],
            "per_session": (m["rss_open"] - m["rss_idle"]) / max(len(fr), 1),
            "after_first_cycle": m["rss_first"],
            "after_cycles": m["rss_cycles"],
            "cycles": a.cycles,
        },  # fmt: skip
        "errors": room["errors"] + m["cycle_errors"],
        "moves_timeline": sorted(room.get("timeline", [])),
        "server_log_errors": server_errs,
    }
    res["update_p95_vs_quiet_p95"] = res["update_s"]["p95"] / res["quiet_update_s"]["p95"]
    res["rss_cycles_vs_first"] = m["rss_cycles"] / m["rss_first"]
    res["goals"] = {
        "no errors": not res["errors"] and not server_errs,
        "p95 update <= 3x quiet p95": res["update_p95_vs_quiet_p95"] <= 3,
        "liveness max <= 1 s": (res["liveness_s"]["max"] or 0) <= 1.0,
        "RSS after cycles <= 1.2x first": res["rss_cycles_vs_first"] <= 1.2,
    }
    return res


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sessions", type=int, default=30)
    ap.add_argument("--open-window", type=float, default=10.0)
    ap.add_argument("--moves", type=int, default=20)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--cycles", type=int, default=100)
    ap.add_argument("--json", type=Path, default=RESULTS / "bench_load.json")
    ap.add_argument(
        "--client",
        choices=sorted(CLIENTS),
        default="light",
        help="light: raw Bokeh-protocol websockets (default); full: pull_session",
    )
    a = ap.parse_args(argv)
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "server.log"
        m = _measure(a, log)
        res = _report(a, m, server_errors(log))
    a.json.parent.mkdir(parents=True, exist_ok=True)
    a.json.write_text(json.dumps(res, indent=2, default=str))
    print(json.dumps(res, indent=2, default=str))


if __name__ == "__main__":
    main()
