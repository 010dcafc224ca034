"""Do a server's websocket messages ever interleave?  A probe under a classroom's load.

Serves the explorer (one process) with ``benchmarks/frame_probe_setup.py`` as its setup
script, which checks the order of every frame the server writes (docs/hosting.md, "Open
problem"), and runs ``--sessions`` Bokeh-protocol clients of ``benchmarks/bench_load.py``
that each move the γ slider ``--moves`` times, 0.3 s apart.  Prints the clients' errors
and every ``PROBE`` line of the server (``PROBE installed`` alone means no fault was seen).

Usage::

    python benchmarks/frame_probe.py [--sessions 30] [--moves 15]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load as B  # noqa: E402


def serve(port: int, log: Path) -> subprocess.Popen[bytes]:
    panel = str(Path(sys.executable).parent / "panel")
    argv = [panel, "serve", "app", "--address", "127.0.0.1", "--port", str(port), "--liveness",
            "--setup", "benchmarks/frame_probe_setup.py",
            "--allow-websocket-origin", f"127.0.0.1:{port}"]  # fmt: skip
    with open(log, "wb") as out:
        proc = subprocess.Popen(argv, cwd=ROOT, env=dict(os.environ), stdout=out,
                                stderr=subprocess.STDOUT, start_new_session=True)  # fmt: skip
    for _ in range(360):
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=5):
                return proc
        except OSError:
            time.sleep(0.5)
    B.stop_server(proc)
    raise RuntimeError("the server did not answer /liveness within 180 s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sessions", type=int, default=30)
    ap.add_argument("--moves", type=int, default=15)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "server.log"
        port = B.free_port()
        proc = serve(port, log)
        try:
            out = B.classroom(f"http://127.0.0.1:{port}/app", a.sessions, 5.0, a.moves,
                              0.3 * a.moves)  # fmt: skip
            for c in out["clients"]:
                c.close()
        finally:
            B.stop_server(proc)
        probes = [ln for ln in log.read_text(errors="replace").splitlines() if "PROBE" in ln]
    print(f"load average {os.getloadavg()[0]:.1f}; {len(out['latency'])} moves answered, "
          f"{len(out['errors'])} client errors")  # fmt: skip
    for line in out["errors"][:20] + probes:
        print(" ", line)


if __name__ == "__main__":
    main()
