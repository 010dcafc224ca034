"""Shared machinery of the solver scenes and the cone scene: a background run with progress.

:class:`BackgroundRuns` is mixed into a :class:`~app.scenes.base.Scene`: the progress bar,
the status line, the Cancel button and a :class:`JobRunner` (which queues the runs on the
server-wide worker pool; the status line says how many runs are ahead).  A newer submission
cancels a stale run, and so does the end of the session; the callbacks of the worker thread
are moved onto the session's document.  Errors (``ValueError`` from segcore) become the
scene's alert, naming the parameter and its range.  The finite-volume scenes (parts 2–4)
and the fit use :class:`BackgroundSolve` (``update`` submits ``self.job()`` under
``self.job_key()``; ``show_result(result)`` pushes the finished result into the figures);
the cone (part 5 §5.4) uses :class:`BackgroundRuns` directly.

The page layout and the figure builders that these scenes share live here as well:
:meth:`BackgroundRuns.run_controls`, :meth:`BackgroundRuns.run_page`, :func:`image_figure`,
:func:`image_data`, :func:`add_glyphs`, :func:`exact_and_numeric` and :func:`quantity_table`.
"""

from __future__ import annotations

import abc
from collections.abc import Callable, Iterable
from functools import partial
from typing import Any, Protocol, runtime_checkable

import panel as pn
import param
from bokeh.models import ColorBar, ColumnDataSource

from ..figures import button_style, caption, figure_grid, make_figure
from .solver_runner import JobRunner

__all__ = [
    "BackgroundRuns",
    "BackgroundSolve",
    "FramePlayer",
    "SolverHooks",
    "add_glyphs",
    "button",
    "exact_and_numeric",
    "image_data",
    "image_figure",
    "quantity_table",
]


# -- figures and text --------------------------------------------------------------------
def button(label: str, on_click: Callable[[], Any], style: str = "default", **kw: Any) -> Any:
    """A button labelled ``label`` (coloured ``style``) that calls ``on_click()``."""
    B = pn.widgets.Button
    b = B(**caption(B, label), **button_style(B, style), **kw)
    b.on_click(lambda e: on_click())
    return b


def image_figure(title: str, x_label: str, y_label: str, mapper: Any, colorbar: bool = True,
                 **kw: Any) -> tuple[Any, ColumnDataSource]:  # fmt: skip
    """A figure showing one image through ``mapper`` (a φ colour bar on the right)."""
    src = ColumnDataSource({"image": [], "x": [], "y": [], "dw": [], "dh": []})
    f = make_figure(title, x_label, y_label, **kw)
    f.image("image", x="x", y="y", dw="dw", dh="dh", source=src, color_mapper=mapper)
    if colorbar:
        f.add_layout(ColorBar(color_mapper=mapper, title="φ"), "right")
    return f, src


def image_data(image: Any, x: float, dw: float, y: float = 0.0, dh: float = 1.0) -> dict:
    """Columns of an :func:`image_figure` source: ``image`` over [x, x+dw] × [y, y+dh]."""
    return {"image": [image], "x": [x], "y": [y], "dw": [dw], "dh": [dh]}


def add_glyphs(fig: Any, source: Any, *specs: tuple[str, str, str, dict[str, Any]]) -> None:
    """Draw ``(method, x, y, style)`` glyphs (``line``, ``scatter``, …) of ``source``."""
    for method, x, y, style in specs:
        getattr(fig, method)(x, y, source=source, **style)


def exact_and_numeric(fig: Any, source: Any, exact: tuple[str, str], numeric: tuple[str, str],
                      label: str) -> None:  # fmt: skip
    """The reference solution ``exact`` (thick, grey) under the finite-volume ``numeric``."""
    add_glyphs(fig, source,
               ("line", *exact, dict(line_width=3, color="#999999", legend_label=label)),
               ("line", *numeric, dict(line_width=1.8, color="#d35400",
                                       legend_label="finite volume")))  # fmt: skip


def quantity_table(rows: Iterable[tuple[str, str]]) -> str:
    """A two-column Markdown table ``quantity | value`` of ``rows``."""
    return "| quantity | value |\n|---|---|\n" + "\n".join(f"| {a} | {b} |" for a, b in rows)


class FramePlayer(param.Parameterized):
    """The ``frame`` parameter of an animated result and the player that steps it."""

    frame = param.Integer(0, bounds=(0, 100_000), label="frame")

    def _build_player(self, interval: int, **kw: Any) -> None:
        self.player = pn.widgets.Player.from_param(
            self.param.frame, start=0, end=1, interval=interval, loop_policy="once",
            sizing_mode="stretch_width", **kw,
        )  # fmt: skip


# -- the background run ------------------------------------------------------------------
class BackgroundRuns:
    """Progress bar, status line, Cancel button and the runner of a scene's background runs.

    A mixin for :class:`~app.scenes.base.Scene`.  A submission goes through :meth:`_begin`;
    a finished run of the current generation reaches :meth:`_show_done` on the document.
    """

    result: Any = None
    #: The status line after a cancel (or a run dropped by the pool).
    cancelled_text = "Run cancelled."

    def _build_runner(self, max_items: int = 8, bar_color: str = "info", status: str = "") -> None:
        self._doc: Any = None
        self._run_text = "Computing …"
        self.runner = JobRunner(self._on_progress, self._on_done, self._on_cancel,
                                self._on_error, max_items=max_items)  # fmt: skip
        self.runner.on_queue = self._on_queue
        self.progress = pn.indicators.Progress(value=0, max=100, sizing_mode="stretch_width",
                                               bar_color=bar_color)  # fmt: skip
        self.status = pn.pane.Markdown(status, sizing_mode="stretch_width", margin=(0, 10))
        self.cancel_button = button("Cancel", self.cancel_run, "warning", disabled=True)

    def _begin(self, text: str) -> None:
        """A run starts: bar at 0, ``text`` in the status line, Cancel enabled."""
        self._doc = pn.state.curdoc
        self._run_text = text
        self.progress.value = 0
        self.status.object = text
        self.cancel_button.disabled = False

    def _end(self) -> None:
        """A run (or a sweep) finished: full bar, Cancel disabled."""
        self.progress.value = 100
        self.cancel_button.disabled = True

    def _show_done(self, res: Any, cached: bool) -> None:
        """Show the finished result of the current run (on the document's tick)."""
        raise NotImplementedError  # pragma: no cover - supplied by the scene

    def cancel_run(self) -> None:
        self.runner.cancel()

    def wait(self, timeout: float | None = 60.0) -> bool:
        """Block until the background run has finished (for tests and scripts)."""
        return self.runner.wait(timeout)

    # -- layout --------------------------------------------------------------------------
    def run_controls(self, *buttons: Any, extra: Iterable[Any] = (), wrap: bool = False) -> Any:
        """The buttons (a wrapping row if ``wrap``), progress bar, status line, ``extra``."""
        row = pn.FlexBox(*buttons) if wrap else pn.Row(*buttons)
        return pn.Column(row, self.progress, self.status, *extra, sizing_mode="stretch_width")

    def run_page(self, side: Iterable[Any], *below: Any, min_px: int = 440) -> Any:
        """Alert; the explanation beside ``side``; the figures' grid; then ``below``."""
        return pn.Column(
            self.alert,  # type: ignore[attr-defined]
            pn.Row(
                pn.pane.Markdown(self.explanation, sizing_mode="stretch_width"),  # type: ignore[attr-defined]
                pn.Column(*side, sizing_mode="stretch_width"),
                sizing_mode="stretch_width",
            ),  # fmt: skip
            figure_grid(self.figures, min_px=min_px),  # type: ignore[attr-defined]
            *below,
            sizing_mode="stretch_width",
        )

    # -- callbacks of the worker thread, moved onto the document -------------------------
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
        t = self.runner.ticket
        if not self._current(gen) or t is None or t.done:
            return
        if ahead is None:
            self.status.object = self._run_text
        elif t.state == "queued":  # a position reported late, once the run started, is old
            self.status.object = (
                f"Queued, {ahead} ahead (the server runs a few computations at a time) …"
            )

    def _on_cancel(self, gen: int) -> None:
        self._schedule(partial(self._cancelled, gen))

    def _cancelled(self, gen: int) -> None:
        if self._current(gen):
            t = self.runner.ticket
            self.status.object = (
                f"Stopped: the run exceeded the server's time limit of {t.time_limit:g} s. "
                "Choose fewer cells or a shorter time."
                if t is not None and t.expired
                else self.cancelled_text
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
        if self._current(gen):
            self._show_done(res, cached)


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


class BackgroundSolve(BackgroundRuns):
    """:class:`BackgroundRuns` of one job at a time, with a *Run again* button.

    A mixin for :class:`~app.scenes.base.Scene` (a ``param.Parameterized``, whose metaclass
    cannot be combined with ``abc.ABCMeta``), so the hooks of :class:`SolverHooks` are
    declared with ``abc.abstractmethod`` for readers and type checkers, and raise
    ``NotImplementedError`` if a subclass forgets one.
    """

    def _build_runner(self, max_items: int = 8, bar_color: str = "info", status: str = "") -> None:
        super()._build_runner(max_items, bar_color, status)
        self.run_button = button("Run again", lambda: self.start_run(use_cache=False), "primary")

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

    # -- runs ----------------------------------------------------------------------------
    def start_run(self, use_cache: bool = True) -> int:
        """Submit a run with the current parameters (a stale run is cancelled)."""
        job = self.job()  # raises ValueError on bad input before anything starts
        key = self.job_key() if use_cache else (*self.job_key(), object())
        self._begin("Computing …")
        return self.runner.submit(key, job)

    def _show_done(self, res: Any, cached: bool) -> None:
        self.result = res
        self._end()
        self.show_result(res)
        self.status.object = (
            f"Done{' (cached)' if cached else ''}: {res['steps']} steps in "
            f"{res['runtime_s']:.3g} s."
        )
