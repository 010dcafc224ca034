"""The Breaking-wave formation scene animates while its 2D solve (part 4 (1.1)) runs.

The frames drawn during the run are checked against the run's own stored snapshots (the
history of the finished result): each is the state at the time its title names, and they
reach the plot before the result does.
"""

from __future__ import annotations

import re
import threading

import numpy as np

from app.controls import Controls
from app.scenes import wave_formation as wf
from app.scenes.wave_formation import WaveFormationScene


def test_intermediate_frames_reach_the_plot_before_the_run_ends(monkeypatch):
    monkeypatch.setattr(wf, "LIVE_INTERVAL_S", 0.0)  # every snapshot (a short run)
    s = WaveFormationScene(Controls())
    s.param.update(gamma=0.65, alpha=0.5, Sr=1.0, t_end=8.0, n=16)
    seen: list[tuple[float, np.ndarray, bool]] = []
    lock = threading.Lock()

    def record(attr, old, new):
        m = re.search(r"t = ([0-9.]+)\s+\(computing", s.fig.title.text)
        with lock:  # the worker thread draws the frames outside a server
            seen.append((float(m.group(1)) if m else np.nan, np.array(new["image"][0]),
                         s.result is None))  # fmt: skip

    s.src_img.on_change("data", record)
    s.fig.title.text = ""
    s.activate()
    assert s.wait(120)
    r = s.result
    assert r is not None and not s.alert.visible
    t_hist = np.asarray(r["history"]["t"])
    phi_hist = np.asarray(r["history"]["phi"])
    # frames drawn while the run had no result yet (the title names their time)
    live = [(t, img) for t, img, running in seen if running and np.isfinite(t)]
    assert len(live) >= 20  # the run animates: most of its 80 frames were drawn live
    assert min(t for t, _ in live) < 0.25 * t_hist[-1]  # … from the start of the run
    for t, img in live:
        k = int(np.argmin(np.abs(t_hist - t)))
        assert abs(t_hist[k] - t) < 0.006  # the title's time (two decimals) is a snapshot's
        np.testing.assert_array_equal(img, phi_hist[k])
    # the finished result replaces the live frames with the last one
    np.testing.assert_array_equal(s.src_img.data["image"][0], phi_hist[-1])
    assert "computing" not in s.fig.title.text


def test_a_newer_run_ignores_the_frames_of_an_older_one():
    s = WaveFormationScene(Controls())
    s.param.update(n=16, t_end=2.0)
    s.activate()
    assert s.wait(120)
    before = s.src_img.data
    old_token = object()
    s._show_live(old_token, 0.5, np.zeros((16, 32)), 0.0, 1.0)  # a stale run's late frame
    assert s.src_img.data is before
