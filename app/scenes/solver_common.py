"""Shared machinery of the solver scenes: a background run with progress and cancel.

:class:`BackgroundSolve` is mixed into a :class:`~app.scenes.base.Scene`.  ``update``
submits ``self.job()`` under ``self.job_key()`` to a :class:`JobRunner` (which queues it on
the server-wide worker pool; the status line says how many runs are ahead); a newer parameter
value cancels a stale run, and so does the end of the session; ``show_result(result)`` pushes the finished result into the
figures on the session's document.  Errors (``ValueError`` from segcore) become the scene's
alert, naming the parameter and its range.
"""

from __future__ import annotations

import abc
from functools import partial
from typing import Any, Protocol, runtime_checkable

import panel as pn

from ..figures import button_style, caption
from .solver_runner import JobRunner

__all__ = ["BackgroundSolve", "SolverHooks"]


@runtime_checkable
class SolverHooks(Protocol):
    """The three hooks a solver scene supplies to :class:`BackgroundSolve`.

    ``job_key()``
        A hashable key of the validated parameters (equal keys share a cached result).
    ``job()``
        A callable ``job(progress) -> result``; raises ``ValueError`` on bad input before
        anything is submitted.
    ``show_result(result)``
        Pushes a finished result into the scene's figures (runs on the document's tick).
    """

    def job_key(self) -> tuple: ...

    def job(self) -> Any: ...

    def show_result(self, result: Any) -> None: ...


class BackgroundSolve:
    """Progress bar, status line, run/cancel buttons and the runner of a solver scene.

    A mixin for :class:`~app.scenes.base.Scene` (a ``param.Parameterized``, whose metaclass
    cannot be combined with ``abc.ABCMeta``), so the hooks of :class:`SolverHooks` are
    declared with ``abc.abstractmethod`` for readers and type checkers, and raise
    ``NotImplementedError`` if a subclass forgets one.
    """

    result: Any = None

    def _build_runner(self) -> None:
        self._doc: Any = None
        self.runner = JobRunner(self._on_progress, self._on_done, self._on_cancel,
                                self._on_error, max_items=8)  # fmt: skip
        self.runner.on_queue = self._on_queue
        self.progress = pn.indicators.Progress(value=0, max=100, sizing_mode="stretch_width",
                                               bar_color="info")  # fmt: skip
        self.status = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))
        B = pn.widgets.Button
        self.cancel_button = B(**caption(B, "Cancel"), disabled=True,
                               **button_style(B, "warning"))  # fmt: skip
        self.cancel_button.on_click(lambda e: self.cancel_run())
        self.run_button = B(**caption(B, "Run again"), **button_style(B, "primary"))
        self.run_button.on_click(lambda e: self.start_run(use_cache=False))

    # -- to implement (the SolverHooks protocol) -----------------------------------------
    @abc.abstractmethod
    def job_key(self) -> tuple:
        """A hashable key of the validated parameters."""
        raise NotImplementedError  # pragma: no cover - abstract

    @abc.abstractmethod
    def job(self) -> Any:
        """A callable ``job(progress) -> result`` (validated parameters captured)."""
        raise NotImplementedError  # pragma: no cover - abstract

    @abc.abstractmethod
    def show_result(self, result: Any) -> None:
        """Push a finished result into the figures."""
        raise NotImplementedError  # pragma: no cover - abstract

    # -- runs --------------------------------------------------------------------------
    def start_run(self, use_cache: bool = True) -> int:
        """Submit a run with the current parameters (a stale run is cancelled)."""
        job = self.job()  # raises ValueError on bad input before anything starts
        key = self.job_key() if use_cache else (*self.job_key(), object())
        self._doc = pn.state.curdoc
        self.progress.value = 0
        self.status.object = "Computing …"
        self.cancel_button.disabled = False
        return self.runner.submit(key, job)

    def cancel_run(self) -> None:
        self.runner.cancel()

    def wait(self, timeout: float | None = 60.0) -> bool:
        return self.runner.wait(timeout)

    def _schedule(self, fn: Any) -> None:
        doc = self._doc
        if doc is not None and getattr(doc, "session_context", None) is not None:
            doc.add_next_tick_callback(fn)
        else:
            fn()

    def _current(self, gen: int) -> bool:
        return gen == self.runner.generation

    def _on_progress(self, gen: int, frac: float) -> None:
        self._schedule(partial(self._set_progress, gen, frac))

    def _set_progress(self, gen: int, frac: float) -> None:
        if self._current(gen):
            self.progress.value = int(round(100 * min(max(frac, 0.0), 1.0)))

    def _on_queue(self, gen: int, ahead: int | None) -> None:
        self._schedule(partial(self._queued, gen, ahead))

    def _queued(self, gen: int, ahead: int | None) -> None:
        if self._current(gen) and not self.runner.ticket_done():
            self.status.object = (
                "Computing …" if ahead is None
                else f"Queued, {ahead} ahead (the server runs a few computations at a time) …"
            )  # fmt: skip

    def _on_cancel(self, gen: int) -> None:
        self._schedule(partial(self._cancelled, gen))

    def _cancelled(self, gen: int) -> None:
        if self._current(gen):
            t = self.runner.ticket
            self.status.object = (
                f"Stopped: the run exceeded the server's time limit of {t.time_limit:g} s. "
                "Choose fewer cells or a shorter time."
                if t is not None and t.expired
                else "Run cancelled."
            )
            self.cancel_button.disabled = True

    def _on_error(self, gen: int, exc: Exception) -> None:
        self._schedule(partial(self._errored, gen, exc))

    def _errored(self, gen: int, exc: Exception) -> None:
        if self._current(gen):
            self.cancel_button.disabled = True
            self.status.object = ""
            self.show_error(str(exc))  # type: ignore[attr-defined]

    def _on_done(self, gen: int, res: Any, cached: bool) -> None:
        self._schedule(partial(self._finished, gen, res, cached))

    def _finished(self, gen: int, res: Any, cached: bool) -> None:
        if not self._current(gen):
            return
        self.result = res
        self.progress.value = 100
        self.cancel_button.disabled = True
        self.show_result(res)
        self.status.object = (
            f"Done{' (cached)' if cached else ''}: {res['steps']} steps in "
            f"{res['runtime_s']:.3g} s."
        )
