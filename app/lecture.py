"""Lecture mode of the explorer: the thesis's story as a sequence of scene presets.

Gajjar (2016), *Modelling size-segregation in dense granular flows* (PhD thesis), told in
seven steps: the flux functions and the homogeneous and normally graded inflow problems of
part 2 (Gajjar & Gray 2014, *J. Fluid Mech.* 757), the breaking size-segregation waves and
particle paths of part 4 (Gajjar *et al.* 2016, *J. Fluid Mech.* 794), the shear box of
part 3 and the cone of part 5.  Equation numbers are those of the part named in each step
(the thesis numbers each part on its own).

Each :class:`LectureStep` is a scene slug of :data:`app.scenes.SCENES`, the label of one of
that scene's ``presets`` and a short static narrative; no visitor input is ever put into
it.  :class:`Lecture` shows the step's scene, applies its preset, and keeps the step in
the URL (``?lecture=N``, N = 1 … 7: one link per step).  A ``lecture`` value that is not an
integer in that range is ignored.
"""

from __future__ import annotations

import logging
import re
import urllib.parse
from dataclasses import dataclass
from typing import Any

import panel as pn
import param

from .figures import button_style, caption

__all__ = ["LectureStep", "STEPS", "Lecture", "parse_step", "URL_KEY"]

log = logging.getLogger(__name__)

#: The URL query key holding the lecture step.
URL_KEY = "lecture"


@dataclass(frozen=True)
class LectureStep:
    """One step: scene slug, preset label of that scene, title, narrative (Markdown)."""

    slug: str
    preset: str
    title: str
    text: str


#: The lecture path, in order (the URL's ``lecture=N`` is ``STEPS[N - 1]``).
STEPS: tuple[LectureStep, ...] = (
    LectureStep(
        "flux",
        "Part 2, fig. 3a/b: γ = 0.9 (non-convex), chords 1–φ_C, φ_D–1",
        "The segregation flux",
        "Everything starts from the flux F(φ) of small particles through the large ones. "
        "The cubic family F = A_γ φ(1 − φ)(1 − γφ) of part 2, (3.4), is skewed towards "
        "small φ; for γ > 1/2 it has an inflection point φ_inf, (3.5), and becomes "
        "non-convex. The chords from φ = 1 to φ_C and from φ_D, (3.9), to 1 are the "
        "tangents that will build the semi-shocks of the next steps.",
    ),
    LectureStep(
        "homogeneous",
        "Fig. 7b: γ = 0.9, φ₀ = 0.50, S_r = 0.5 (semi-shock + fan)",
        "Homogeneous inflow",
        "A mixture of concentration φ₀ enters the chute, part 2, (5.1). Small particles "
        "sink below shock AF, (5.2), large ones rise above BF, (5.3). Because γ = 0.9 "
        "makes the flux non-convex and φ_D < φ₀ < φ_inf, the lower shock turns into a "
        "semi-shock with an adjacent fan (fig. 7b), and segregation is complete at ξ_F, "
        "(5.13)–(5.14).",
    ),
    LectureStep(
        "graded",
        "Fig. 10c: γ = 0.9, ψ_A = 0.5, S_r = 0.5",
        "Normally graded inflow",
        "Now the small particles enter on top of the large ones, part 2, (6.1). The layers "
        "must swap: a rarefaction fan opens at the inflow and is closed by shocks and, for "
        "a non-convex flux, by semi-shocks. At γ = 0.9 and ψ_A = 1/2 the fan meets the "
        "lower layer at a semi-shock with a second fan (fig. 10c); the (γ, ψ_A) diagram "
        "of fig. 11 shows where each structure occurs.",
    ),
    LectureStep(
        "breaking",
        "Fig. 12b / 13b: non-convex lens, γ = 0.65",
        "Breaking size-segregation waves",
        "At an avalanche front the large particles rise, are overrun, and are segregated "
        "upwards again: a breaking size-segregation wave, part 4, seen in a frame moving "
        "with the wave, (1.13). Its 'lens' has length ψ_R/F(φ_R), (2.16), the same for "
        "every normalised flux. At γ = 0.65 the cubic flux (1.5) is non-convex, yet the "
        "wave keeps a lens, with B swept further downstream than for the quadratic flux "
        "(fig. 12b).",
    ),
    LectureStep(
        "breaking",
        "Fig. 12c / 13c: lens-tail, γ = 0.9",
        "Particle paths and recirculation",
        "For strong asymmetry (γ = 0.9) a 'lens-tail' forms behind the lens, with length "
        "(2.26), part 4. Individual grains recirculate through the wave: small-particle "
        "paths follow (3.4)–(3.8) and (3.14)–(3.16), large-particle paths (3.9)–(3.13). "
        "Tap the concentration field to launch a particle at that height.",
    ),
    LectureStep(
        "shearbox",
        "Fig. 5(c): cubic, κ = 0.89, S_r = 0.030, S_r/D_r = 29.6",
        "The shear box",
        "In a periodic shear box (part 3, where the asymmetry is called κ) the mixture "
        "segregates in time instead of downstream distance. Without diffusion the final "
        "segregation time is (3.7); with diffusion the profile relaxes to the steady "
        "balance (3.12) between segregation and remixing, solved in closed form by (3.14).",
    ),
    LectureStep(
        "cone",
        "Fig. 5.10: run 64 (Q = 28.1 cm³/s), Table A",
        "Spreading on a cone",
        "Finally the flow spreads radially down a cone (part 5). It thins as it spreads and "
        "splits into fingers once it is thinner than a critical thickness h_crit; (5.63) "
        "gives h_crit = (2πkU₀)^(−2/5) (the printed (5.64) has the sign of the exponent "
        "wrong). Run 64 of Table B is the case of fig. 5.10.",
    ),
)

_STEP_RE = re.compile(r"\s*([0-9]{1,3})\s*")


def parse_step(raw: Any, n: int = len(STEPS)) -> int | None:
    """The lecture step in a URL value (``"3"``, ``b"3"`` or ``[b"3"]``), or None.

    Only a plain integer in ``1 … n`` counts; anything else (signs, decimals, text, out of
    range) is ignored, so a malformed link opens the explorer normally.
    """
    if isinstance(raw, (list, tuple)):
        raw = raw[0] if len(raw) == 1 else None
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", "replace")
    if isinstance(raw, bool) or raw is None:
        return None
    if isinstance(raw, int):
        k = raw
    else:
        m = _STEP_RE.fullmatch(str(raw))
        if m is None:
            return None
        k = int(m.group(1))
    return k if 1 <= k <= n else None


class Lecture(param.Parameterized):
    """Lecture mode for one :class:`app.shell.Explorer` (``step`` 0 = off)."""

    step = param.Integer(0, bounds=(0, len(STEPS)), doc="Current step, 1-based; 0: off.")

    def __init__(self, explorer: Any, bridge: Any = None, **params: Any) -> None:
        super().__init__(**params)
        self.explorer = explorer
        self.bridge = bridge
        self.steps = STEPS
        light = button_style(pn.widgets.Button, "light")
        btn = pn.widgets.Button
        self.back = btn(**caption(btn, "◀ Back"), width=90, css_classes=["segcore-back"], **light)
        self.next = btn(**caption(btn, "Next ▶"), width=90, css_classes=["segcore-next"], **light)
        self.end = btn(**caption(btn, "✕ End"), width=80, css_classes=["segcore-end"], **light)
        self.start = pn.widgets.Button(
            **caption(pn.widgets.Button, f"▶ Lecture: the thesis in {len(STEPS)} steps"),
            sizing_mode="stretch_width",
            css_classes=["segcore-lecture-start"],
            **button_style(pn.widgets.Button, "primary"),
        )
        self.heading = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(4, 10))
        self.narrative = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))
        self.back.on_click(lambda _: self.go(self.step - 1))
        self.next.on_click(lambda _: self.go(self.step + 1))
        self.end.on_click(lambda _: self.stop())
        self.start.on_click(lambda _: self.go(self.step or 1))
        self.panel = pn.Column(
            pn.Row(self.back, self.heading, self.next, self.end, sizing_mode="stretch_width"),
            self.narrative,
            visible=False,
            sizing_mode="stretch_width",
            css_classes=["segcore-lecture"],
            styles={"border-bottom": "2px solid #7a3410", "background": "#fff7ee"},
            margin=(0, 0, 6, 0),
        )
        if bridge is not None:
            bridge.on_step(lambda d: self.go(self.step + d) if self.step else None)

    # -- stepping ----------------------------------------------------------------------
    def go(self, k: int) -> None:
        """Open step ``k`` (clipped to 1 … N): its scene, its preset, its text, the URL."""
        k = min(max(int(k), 1), len(self.steps))
        st = self.steps[k - 1]
        self.explorer.show(st.slug)
        scene = self.explorer.scenes.get(st.slug)
        if scene is not None:
            if scene.preset.value != st.preset:
                scene.preset.value = st.preset  # shows the label; applies the preset
            else:
                scene.apply_preset(st.preset)
        self.step = k
        self.heading.object = f"**Lecture, step {k} of {len(self.steps)}: {st.title}**"
        self.narrative.object = st.text
        self.back.disabled = k == 1
        self.next.disabled = k == len(self.steps)
        self.panel.visible = True
        if self.bridge is not None:
            self.bridge.keys = True
        self._write_url(str(k))

    def stop(self) -> None:
        """Leave lecture mode (the scene and its values stay)."""
        self.step = 0
        self.panel.visible = False
        if self.bridge is not None:
            self.bridge.keys = False
        self._write_url(None)

    def start_from_url(self) -> int | None:
        """Open the step named by the session's ``?lecture=N`` (if valid); return it."""
        args = getattr(pn.state, "session_args", None) or {}
        try:
            k = parse_step(args.get(URL_KEY))
        except Exception:  # a strange request must not break the page
            k = None
        if k is not None:
            self.go(k)
        return k

    def _write_url(self, value: str | None) -> None:
        """Set (or, for None, remove) ``lecture`` in the address bar.

        Through the explorer's own URL writer when it has one (its query holds the step).
        """
        writer = getattr(self.explorer, "url", None)
        if writer is not None and hasattr(writer, "flush"):
            writer.flush()
            return
        loc = pn.state.location
        if loc is None:
            return
        try:
            if value is not None:
                loc.update_query(**{URL_KEY: value})
                return
            query = [(k, v) for k, v in urllib.parse.parse_qsl(loc.search[1:]) if k != URL_KEY]
            loc.search = ("?" + urllib.parse.urlencode(query)) if query else ""
        except Exception as exc:
            log.warning("could not write the lecture step to the URL: %s", exc)
