"""Screenshots of the explorer at three sizes, for docs/explorer.md (``static/screenshot-*.png``).

The explorer shows the exact solutions of Gajjar & Gray (2014), *J. Fluid Mech.* 757 and
Gajjar *et al.* (2016), *J. Fluid Mech.* 794.  This script serves it with
``panel serve app`` on a free loopback port and takes, with Playwright on Debian's
chromium (``/usr/bin/chromium``):

- ``screenshot-1366.png``: a laptop, 1366 × 768, homogeneous inflow (fig. 7b);
- ``screenshot-1920-projector.png``: a projector, 1920 × 1080, projector mode, lecture
  step 2;
- ``screenshot-390-phone.png``: a phone, 390 × 844 CSS px at 2 device px per px.

Run from the project root: ``python benchmarks/screenshots.py [--out static]``.
"""

from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"

#: name → (query, browser-context options)
SHOTS: dict[str, tuple[str, dict[str, object]]] = {
    "screenshot-1366.png": (
        "scene=homogeneous&gamma=0.9&phi0=0.5&Sr=0.5",
        {"viewport": {"width": 1366, "height": 768}},
    ),
    "screenshot-1920-projector.png": (
        "lecture=2&projector=true",
        {"viewport": {"width": 1920, "height": 1080}},
    ),
    "screenshot-390-phone.png": (
        "scene=homogeneous&gamma=0.9&phi0=0.5&Sr=0.5",
        {
            "viewport": {"width": 390, "height": 844},
            "device_scale_factor": 2,
            "is_mobile": True,
            "has_touch": True,
            "user_agent": "Mozilla/5.0 (iPhone; CPU iPhone OS 17_0 like Mac OS X) "
            "AppleWebKit/605.1.15 (KHTML, like Gecko) Version/17.0 Mobile/15E148 Safari/604.1",
        },
    ),
}


def free_port() -> int:
    """A free TCP port on 127.0.0.1."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def serve(port: int, timeout_s: float = 120.0) -> subprocess.Popen[bytes]:
    """``panel serve app`` on 127.0.0.1:``port``, once ``/liveness`` answers."""
    env = dict(os.environ, PATH=str(Path(sys.executable).parent) + os.pathsep + os.environ["PATH"])
    argv = ["panel", "serve", "app", "--address", "127.0.0.1", "--port", str(port), "--liveness"]
    argv += ["--allow-websocket-origin", f"127.0.0.1:{port}"]
    proc = subprocess.Popen(
        argv, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"panel serve exited with {proc.returncode}")
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=5):
                return proc
        except OSError:
            time.sleep(0.3)
    proc.terminate()
    raise RuntimeError(f"panel serve did not answer within {timeout_s:.0f} s")


def take(url: str, out: Path) -> list[Path]:
    """Take every screenshot of :data:`SHOTS` from the explorer at ``url``."""
    from playwright.sync_api import sync_playwright

    written = []
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"]
        )
        try:
            for name, (query, options) in SHOTS.items():
                ctx = browser.new_context(**options)
                page = ctx.new_page()
                page.goto(f"{url}?{query}", wait_until="load", timeout=120000)
                page.locator(".bk-Figure").first.wait_for(state="visible", timeout=120000)
                page.wait_for_timeout(2500)  # the plots' data and the typeset equations
                page.screenshot(path=str(out / name))
                written.append(out / name)
                ctx.close()
        finally:
            browser.close()
    return written


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "static", help="output folder")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    port = free_port()
    proc = serve(port)
    try:
        for path in take(f"http://127.0.0.1:{port}/app", args.out):
            print(path)
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
