"""Long runs (issue 10 I): the previous result stays up with a "stale" badge while a new
run computes and after a cancel; a finished run removes it and names its parameters.

The references are the runs' own results (the plotted arrays must stay those of the
previous run) and the parameters they were submitted with.
"""

from __future__ import annotations

import time

import numpy as np

from app.controls import Controls
from app.scenes.cone import ConeScene
from app.scenes.wave_formation import WaveFormationScene


def _until(cond, timeout=60.0):
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout:
            return False
        time.sleep(0.01)
    return True


def test_solver_scene_stale_while_computing_and_after_cancel():
    s = WaveFormationScene(Controls())
    s.param.update(gamma=0.0, alpha=0.5, Sr=1.0, t_end=1.0, n=16)
    s.activate()
    assert s.wait(120)
    old = np.array(s.src_img.data["image"][0])
    assert not s._badge().visible  # a finished run is fresh
    s.param.update(t_end=60.0, n=96)  # a long run: the old plot stays, marked stale
    assert _until(lambda: s._badge().visible)
    assert "computing" in s._badge().text and "t = 1" in s._badge().text
    np.testing.assert_array_equal(s.src_img.data["image"][0], old)
    s.cancel_run()
    assert s.wait(60)
    assert s._badge().visible and "cancelled" in s._badge().text
    assert "t = 1" in s._badge().text  # it still names what the plot shows
    np.testing.assert_array_equal(s.src_img.data["image"][0], old)
    assert len(s._badge().labels) == len(s.figures)


def test_cone_run_says_its_Q_and_buttons_wrap():
    import panel as pn

    s = ConeScene(Controls())
    s.activate()
    s.param.update(Q=17.5, sim_T=1.0, sim_n=60)
    s.run_simulation()
    assert s.wait(60)
    assert "Q = 17.5 cm³/s" in s.status.object
    assert "Q = 17.5 cm³/s" in s.fig_sim.title.text
    assert not s._badge().visible
    s.param.update(sim_T=30.0, sim_n=400)
    s.run_simulation()
    assert _until(lambda: s._badge().visible)
    assert "Q = 17.5 cm³/s" in s._badge().text
    s.cancel_simulation()
    assert s.wait(60)
    assert "cancelled" in s._badge().text

    # the run/sweep/cancel buttons sit in a wrapping box (never on top of each other)
    def parent_of(obj, root):
        for child in getattr(root, "objects", []):
            if child is obj:
                return root
            found = parent_of(obj, child)
            if found is not None:
                return found
        return None

    row = parent_of(s.cancel_button, s.main())
    assert isinstance(row, pn.FlexBox) and s.run_button in row.objects


def _doc_changes_by_thread(scene):
    """Put the scene's figures in a Document; return the list of threads that change it."""
    import threading

    from bokeh.document import Document

    doc = Document()
    for fig in scene.figures:
        doc.add_root(fig)
    threads: list[threading.Thread] = []
    doc.on_change(lambda event: threads.append(threading.current_thread()))
    return threads


def test_worker_callbacks_never_change_the_figures_themselves():
    """Run callbacks come from a worker thread: they schedule, the document's tick draws.

    A served session refuses a model change from another thread (Bokeh raises), which
    ended every browser run as "Simulation cancelled." when the first progress report
    built the stale badge (new labels on the figures) in the worker.  Here the scene's
    ``_schedule`` queues the work for this (the document's) thread, as the server's
    next-tick callbacks do.
    """
    import threading

    s = ConeScene(Controls())
    s.activate()
    s.param.update(Q=17.5, sim_T=1.0, sim_n=60)
    threads = _doc_changes_by_thread(s)
    queued: list = []
    s._schedule = queued.append  # the document's next ticks
    s.run_simulation()
    assert s.wait(60)
    assert not [t for t in threads if t is not threading.main_thread()]
    assert queued  # progress, badge and result were handed to the document's thread
    for fn in queued:
        fn()
    assert "mass error" in s.status.object and "Q = 17.5 cm³/s" in s.status.object
    assert len(s._badge().labels) == len(s.stale_figures()) and not s._badge().visible
