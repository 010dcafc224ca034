"""A "stale" badge on the figures of a scene whose result is computed in the background.

While a new run computes, and after a cancel, the figures keep showing the previous result
(of the parameters it names) with a badge saying so; a finished run removes the badge.
Used by the solver scenes (the finite-volume solves of parts 2–4) and the cone scene
(part 5 §5.4).  The badge reacts to the runner's callbacks ``_on_progress``, ``_on_done``
and ``_on_cancel`` (called from the worker thread; the figures change on the document's
tick, through the scene's ``_schedule``).
"""

from __future__ import annotations

from functools import partial
from typing import Any

from bokeh.models import Label

__all__ = ["StaleBadge", "StaleMarks"]


class StaleBadge:
    """A label in the bottom-left corner of each figure, shown while the plot is stale."""

    def __init__(self, figs: list[Any]) -> None:
        self.labels = []
        for fig in figs:
            lab = Label(
                x=6,
                y=6,
                x_units="screen",
                y_units="screen",
                text="",
                text_font_size="10pt",
                text_color="#6b4a00",
                background_fill_color="#fff3cd",
                background_fill_alpha=0.95,
                border_line_color="#c9a227",
                visible=False,
            )
            fig.add_layout(lab)
            self.labels.append(lab)
        self.state = "fresh"

    @property
    def visible(self) -> bool:
        return any(lab.visible for lab in self.labels)

    @property
    def text(self) -> str:
        return self.labels[0].text if self.labels else ""

    def show(self, state: str, shown: str = "") -> None:
        """``computing`` or ``cancelled`` (``shown``: what the plots show), else hide."""
        self.state = state
        if state == "computing":
            text = "stale: computing the new parameters …"
        elif state == "cancelled":
            text = "stale: run cancelled"
        else:
            for lab in self.labels:
                lab.visible = False
            return
        if shown:
            text += f" (shows {shown})"
        for lab in self.labels:
            lab.update(text=text, visible=True)


class StaleMarks:
    """Mixin (before the runner mixin): marks ``stale_figures()`` while a run is not done.

    The scene supplies ``stale_figures()`` (the figures that show a result) and
    ``result_label(result)`` (the parameters of a result, e.g. "Q = 20 cm³/s").
    """

    result: Any = None

    def stale_figures(self) -> list[Any]:
        return []

    def result_label(self, result: Any) -> str:
        """The numeric parameters of a result's ``params`` (the solver scenes' results)."""
        from ..theme import fmt

        params = result.get("params", {}) if isinstance(result, dict) else {}
        nums = [(k, v) for k, v in params.items() if isinstance(v, (int, float))]
        return ", ".join(f"{k} = {fmt(v, 3)}" for k, v in nums[:5])

    def _badge(self) -> StaleBadge:
        badge = getattr(self, "_stale_badge", None)
        if badge is None:
            badge = self._stale_badge = StaleBadge(self.stale_figures())
        return badge

    def _mark(self, gen: int, state: str) -> None:
        if gen != self.runner.generation:  # type: ignore[attr-defined]
            return  # a superseded run says nothing
        shown = self.result_label(self.result) if self.result is not None else ""
        if state == "computing" and self.result is None:
            shown = "nothing yet"
        self._badge().show(state, shown)

    def _on_progress(self, gen: int, frac: float) -> None:
        super()._on_progress(gen, frac)  # type: ignore[misc]
        # the worker thread: only read an existing badge; building it adds models to the
        # figures, which only the document's own tick may do (a served session refuses
        # changes from another thread, and the run would end as "cancelled")
        badge = getattr(self, "_stale_badge", None)
        if badge is None or badge.state != "computing" or not badge.visible:
            self._schedule(partial(self._mark, gen, "computing"))  # type: ignore[attr-defined]

    def _on_cancel(self, gen: int) -> None:
        super()._on_cancel(gen)  # type: ignore[misc]
        self._schedule(partial(self._mark, gen, "cancelled"))  # type: ignore[attr-defined]

    def _on_done(self, gen: int, res: Any, cached: bool) -> None:
        super()._on_done(gen, res, cached)  # type: ignore[misc]
        self._schedule(partial(self._mark, gen, "fresh"))  # type: ignore[attr-defined]
