"""The server-wide worker pool: bounded size, queue positions, cancellation latency.

Headless: fake slow jobs (a loop of small numpy work that polls its progress callback, like
the segcore solvers) on private pools, and the real solver scenes on the shared pool.  The
latencies are measured from the cancelling call to the moment the run has finished.
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np
import pytest
from bokeh.document import Document

from app.pool import SETTINGS, WorkerPool, env_int, get_pool, session_owner
from app.scenes.solver_runner import JobRunner

CANCEL_LATENCY_S = 0.5


class _FakeServerDoc(Document):
    """A document that claims a server session and collects its next-tick callbacks."""

    def __init__(self) -> None:
        super().__init__()
        self.ticks: list[Any] = []

    @property
    def session_context(self) -> Any:
        return object()

    def add_next_tick_callback(self, cb: Any) -> Any:
        self.ticks.append(cb)

    def run_ticks(self) -> None:
        while self.ticks:
            self.ticks.pop(0)()

    def destroy_session(self) -> None:
        for cb in list(self.session_destroyed_callbacks):
            cb(None)


def slow_job(seconds: float = 30.0, started: threading.Event | None = None):
    """A job of ~2 ms numpy steps that polls ``progress`` every step, up to ``seconds``."""

    def job(progress):
        a = np.random.default_rng(0).random(20_000)
        t0 = time.monotonic()
        if started is not None:
            started.set()
        while time.monotonic() - t0 < seconds:
            a = np.sort(a)[::-1].copy()
            if progress((time.monotonic() - t0) / seconds) is False:
                return {"cancelled": True}
        return {"steps": 1, "runtime_s": seconds}

    return job


class _Calls:
    """Records the runner's callbacks."""

    def __init__(self) -> None:
        self.done: list[int] = []
        self.cancelled: list[int] = []
        self.errors: list[Exception] = []
        self.queue: list[int | None] = []
        self.event = threading.Event()

    def runner(self, pool: WorkerPool) -> JobRunner:
        def cancelled(gen: int) -> None:
            self.cancelled.append(gen)
            self.event.set()

        r = JobRunner(lambda g, f: None, lambda g, res, c: self.done.append(g), cancelled,
                      lambda g, e: self.errors.append(e), pool=pool)  # fmt: skip
        r.on_queue = lambda g, n: self.queue.append(n)
        return r


def _cancel_latency(runner: Any, cancel: Any, timeout: float = 5.0) -> float:
    t0 = time.perf_counter()
    cancel()
    assert runner.wait(timeout)
    return time.perf_counter() - t0


def test_cancel_latency_of_a_running_job():
    pool = WorkerPool(2)
    calls = _Calls()
    runner = calls.runner(pool)
    started = threading.Event()
    gen = runner.submit(("slow",), slow_job(started=started))
    assert started.wait(10)
    time.sleep(0.2)  # well into the run
    latency = _cancel_latency(runner, runner.cancel)
    assert latency < CANCEL_LATENCY_S, f"cancel took {latency:.3f} s"
    assert calls.cancelled == [gen] and not calls.done and not calls.errors


def test_a_newer_request_supersedes_the_running_one():
    pool = WorkerPool(1)
    calls = _Calls()
    runner = calls.runner(pool)
    started = threading.Event()
    runner.submit(("a",), slow_job(started=started))
    assert started.wait(10)
    old = runner.ticket
    t0 = time.perf_counter()
    gen_b = runner.submit(("b",), slow_job(0.05))
    assert old.wait(5)
    assert time.perf_counter() - t0 < CANCEL_LATENCY_S
    assert runner.wait(10) and calls.done == [gen_b]


def test_pool_size_is_bounded_whatever_the_number_of_sessions():
    workers, sessions = 2, 9
    pool = WorkerPool(workers)
    lock = threading.Lock()
    now = peak = 0
    release = threading.Event()

    def job(progress):
        nonlocal now, peak
        with lock:
            now += 1
            peak = max(peak, now)
        while not release.wait(0.01):
            if progress(0.5) is False:
                break
        with lock:
            now -= 1
        return {"steps": 1, "runtime_s": 0.0}

    runners = [_Calls().runner(pool) for _ in range(sessions)]
    for i, r in enumerate(runners):
        r.submit((i,), job)
    time.sleep(0.3)
    assert pool.stats() == {"threads": workers, "running": workers, "queued": sessions - workers}
    threads = [t for t in threading.enumerate() if t.name.startswith("segcore-worker")]
    assert len(threads) >= workers  # other pools of this test process may have some too
    release.set()
    assert all(r.wait(10) for r in runners)
    assert peak == workers
    assert pool.stats()["threads"] == workers


def test_queue_positions_are_reported_and_move_up():
    pool = WorkerPool(1)
    first, rest = _Calls(), [_Calls() for _ in range(3)]
    started = threading.Event()
    r0 = first.runner(pool)
    r0.submit(("first",), slow_job(started=started))
    assert started.wait(10)
    runners = [c.runner(pool) for c in rest]
    for i, r in enumerate(runners):
        r.submit((i,), slow_job(0.02))
    assert [c.queue for c in rest] == [[0], [1], [2]]
    assert [pool.position(r.ticket) for r in runners] == [0, 1, 2]
    runners[0].cancel()  # leaves the queue at once; the others move up
    assert rest[0].cancelled and runners[0].wait(0.1)
    assert [c.queue[-1] for c in rest[1:]] == [0, 1]
    r0.cancel()
    assert all(r.wait(10) for r in runners)
    assert rest[1].queue[-1] is None and rest[1].done  # it started, then finished


def test_session_destroy_cancels_its_running_and_queued_runs():
    from panel.io.state import set_curdoc

    pool = WorkerPool(1)
    doc = _FakeServerDoc()
    started = threading.Event()
    with set_curdoc(doc):
        owner = session_owner()
        a, b = _Calls(), _Calls()
        ra, rb = a.runner(pool), b.runner(pool)
        assert ra.owner == rb.owner == owner is not None
        ra.submit(("a",), slow_job(started=started))
        rb.submit(("b",), slow_job())
    other = _Calls()
    ro = other.runner(pool)  # another session's run, queued behind them
    ro.submit(("o",), slow_job(0.05))
    assert started.wait(10) and pool.position(rb.ticket) == 0
    latency = _cancel_latency(ra, doc.destroy_session)
    assert latency < CANCEL_LATENCY_S, f"session end cancelled its run in {latency:.3f} s"
    assert rb.wait(1) and a.cancelled and b.cancelled
    assert ro.wait(10) and other.done and not other.cancelled


def test_time_limit_stops_a_run():
    pool = WorkerPool(1, time_limit=0.3)
    calls = _Calls()
    runner = calls.runner(pool)
    t0 = time.perf_counter()
    runner.submit(("slow",), slow_job())
    assert runner.wait(5)
    assert 0.3 <= time.perf_counter() - t0 < 0.3 + CANCEL_LATENCY_S
    assert runner.ticket.expired and calls.cancelled


@pytest.mark.parametrize("name", list(SETTINGS))
@pytest.mark.parametrize("raw", ["0", "-3", "many", "1e9", "10000000"])
def test_bad_settings_name_the_variable_and_range(name, raw):
    _, lo, hi = SETTINGS[name]
    with pytest.raises(ValueError, match=rf"{name} must be an integer in \[{lo}, {hi}\]"):
        env_int(name, {name: raw})


def test_settings_defaults_and_values():
    import os

    assert env_int("SEGCORE_EXPLORER_WORKERS", {}) == max(1, os.cpu_count() or 1)
    assert env_int("SEGCORE_EXPLORER_WORKERS", {"SEGCORE_EXPLORER_WORKERS": " 3 "}) == 3
    pool = WorkerPool.from_env({"SEGCORE_EXPLORER_WORKERS": "5",
                                "SEGCORE_EXPLORER_JOB_SECONDS": "7"})  # fmt: skip
    assert (pool.workers, pool.time_limit) == (5, 7.0)
    assert get_pool() is get_pool()


# -- the real solver scenes on the shared pool ---------------------------------------------
def _solver_scenes():
    from app.scenes.shearbox_evolution import ShearBoxScene
    from app.scenes.solver_lab import SolverLabScene
    from app.scenes.wave_formation import WaveFormationScene

    # the largest runs the sliders reach (their soft maxima)
    return {
        "wave-formation": (WaveFormationScene, {"n": 128, "t_end": 60.0}),
        "shearbox": (ShearBoxScene, {"n": 400, "t_end": 2000.0}),
        "solver-lab": (SolverLabScene, {"n": 6400, "xi": 12.0}),
    }


@pytest.mark.parametrize("slug", list(_solver_scenes()))
def test_cancel_latency_of_each_solver_scene(slug):
    from app.controls import Controls

    cls, params = _solver_scenes()[slug]
    s = cls(Controls())
    s.param.update(**params)
    s.activate()  # starts the run on the shared pool
    t0 = time.monotonic()
    while s.progress.value == 0 and time.monotonic() - t0 < 30:
        time.sleep(0.02)  # until it computes (the first progress report)
    assert s.progress.value > 0 and not s.runner.ticket_done()
    time.sleep(0.3)
    latency = _cancel_latency(s.runner, s.cancel_run)
    assert latency < CANCEL_LATENCY_S, f"{slug}: cancel took {latency:.3f} s"
    assert "cancelled" in s.status.object.lower()


def test_solver_scene_status_says_queued_and_how_many_ahead(monkeypatch):
    from panel.io.state import set_curdoc

    from app.controls import Controls
    from app.scenes import runner as runner_mod
    from app.scenes.solver_lab import SolverLabScene

    pool = WorkerPool(1)
    monkeypatch.setattr(runner_mod, "get_pool", lambda: pool)
    blocker = _Calls().runner(pool)
    started = threading.Event()
    blocker.submit(("block",), slow_job(started=started))
    assert started.wait(10)
    doc = _FakeServerDoc()
    with set_curdoc(doc):
        scenes = [SolverLabScene(Controls(), n=100) for _ in range(2)]
        for s in scenes:
            s.activate()
    doc.run_ticks()
    assert [s.status.object.split(" (")[0] for s in scenes] == ["Queued, 0 ahead",
                                                                "Queued, 1 ahead"]  # fmt: skip
    blocker.cancel()
    assert all(s.wait(30) for s in scenes)
    doc.run_ticks()
    assert all(s.status.object.startswith("Done") for s in scenes)


@pytest.mark.parametrize(("n", "t_end"), [(2000, 1000.0), (400, 60.0), (129, 60.0)])
def test_wave_formation_refuses_runs_beyond_the_slider_corner(n, t_end):
    from app.controls import Controls
    from app.scenes.wave_formation import WaveFormationScene

    s = WaveFormationScene(Controls())
    s.activate()
    gen = s.runner.generation
    s.param.update(n=n, t_end=t_end)
    assert s.alert.visible and "n and t_end" in s.alert.object and "n ≤" in s.alert.object
    assert s.runner.generation == gen  # nothing was submitted
    s.cancel_run()
    assert s.wait(30)
