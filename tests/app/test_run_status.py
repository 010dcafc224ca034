"""The status line of a background run (app.scenes.solver_common) against the pool's reports.

The worker pool reports a run's queue position from the submitting thread and ``None`` from
the worker that starts it; the two can arrive in either order.  A position that arrives once
the run computes must not turn the status back to "Queued".  The cone scene's runs go
through the same runner (the sweep included), on a private one-worker pool here.
"""

from __future__ import annotations

import threading

from app.pool import WorkerPool
from app.scenes import runner as runner_mod
from tests.app.test_pool import slow_job


def _scene(cls, monkeypatch):
    from app.controls import Controls

    pool = WorkerPool(1)
    monkeypatch.setattr(runner_mod, "get_pool", lambda: pool)
    return cls(Controls())


def test_a_late_queue_position_keeps_the_running_status(monkeypatch):
    from app.scenes.shearbox_evolution import ShearBoxScene

    s = _scene(ShearBoxScene, monkeypatch)
    started = threading.Event()
    monkeypatch.setattr(s, "job", lambda: slow_job(started=started))
    gen = s.start_run()
    assert started.wait(10)
    assert s.runner.ticket.state == "running"
    assert s.status.object == "Computing …"
    s._on_queue(gen, 0)  # the submitter's report of position 0, after the worker's None
    assert s.status.object == "Computing …"
    s.cancel_run()
    assert s.wait(10)
    assert s.status.object == "Run cancelled."


def test_cone_run_keeps_its_status_and_cancels_through_the_shared_runner(monkeypatch):
    from app.scenes.cone import ConeScene
    from app.scenes.solver_runner import JobRunner

    s = _scene(ConeScene, monkeypatch)
    assert type(s.runner) is JobRunner
    s.sim_T, s.sim_n = 40.0, 400
    gen = s.run_simulation()
    text = s.status.object
    assert text.startswith("Running Q = ")
    s._on_queue(gen, None)  # the run starts computing: its own status stays
    assert s.status.object == text
    s.cancel_simulation()
    assert s.wait(30)
    assert s.status.object == "Simulation cancelled." and s.cancel_button.disabled
