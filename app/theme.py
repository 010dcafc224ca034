"""One look for every figure of the explorer: colours, line styles, number formatting.

The figures reproduce those of Gajjar's thesis (part 2: Gajjar & Gray 2014, J. Fluid Mech.
757; part 4: Gajjar et al. 2016, J. Fluid Mech. 794).  Their conventions, used by every scene:

- the concentration φ of small particles is drawn with ONE colour map, :data:`PHI_PALETTE`
  (white φ = 0, large particles → burnt orange φ = 1, small particles), always over [0, 1]
  and always with a colour bar titled φ;
- shocks thick solid, semi-shocks thick dash-dot, fan edges thick dashed, characteristics
  thin (part 2, figs 7, 10, 13); large-particle paths solid, small-particle paths dashed
  (part 4, fig. 13);
- several members of a family (γ = 0.35, 0.9, the quadratic …) are told apart by
  :data:`FAMILY_DASHES` in the order the captions list them;
- pinned curves (kept for comparison) are thin, grey and dashed (:data:`PIN_STYLE`);
- tiny numbers are shown as 0 (:func:`fmt`), never as 4.94e-324.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

__all__ = [
    "PHI_PALETTE",
    "INK",
    "GREY",
    "ACCENT",
    "CURRENT",
    "POINT",
    "BANDS",
    "FAMILY_DASHES",
    "PIN_STYLE",
    "MAX_PINS",
    "SPECIES_STYLE",
    "TINY",
    "fmt",
    "ERRATA_URL",
    "errata_note",
]


def _phi_palette(n: int = 256) -> list[str]:
    """White (φ = 0, large particles) → burnt orange (φ = 1, small particles)."""
    stops = np.array(
        [[255, 255, 255], [253, 224, 178], [246, 170, 90], [214, 104, 30], [150, 60, 12]],
        dtype=float,
    )
    t = np.linspace(0.0, 1.0, n)
    pos = np.linspace(0.0, 1.0, len(stops))
    rgb = np.stack([np.interp(t, pos, stops[:, k]) for k in range(3)], axis=1).round().astype(int)
    return ["#{:02x}{:02x}{:02x}".format(*c) for c in rgb]


#: The φ colour map of every concentration plot of every scene.
PHI_PALETTE: list[str] = _phi_palette()

#: Curves of the current state (black, as printed).
INK = "#111111"
#: Reference curves (the quadratic flux, data, static lines).
GREY = "#8a8a8a"
#: The current γ / current parameters (a marker or a highlighted curve).
ACCENT = "#c0560f"
#: The marker of the current point on a parameter diagram.
CURRENT = "#1f4e9c"
#: Named points (A, B, …) and special points (φ_C, φ_D, …).
POINT = "#1f4e9c"
#: The three regions of a structure diagram (figs 8, 11 of part 2; the γ strip of part 4).
BANDS = ("#fde9d2", "#f6c08a", "#e38b4a")

#: Dash patterns for the members of a family, in caption order.
FAMILY_DASHES = ("solid", "dashed", "dashdot", "dotted")

#: Style of a pinned (kept) curve.
PIN_STYLE: dict[str, Any] = {"line_color": "#7a7a7a", "line_width": 1.3, "line_dash": "dashed"}
#: At most this many pins per figure (each is one more curve to send and draw).
MAX_PINS = 6

#: Particle paths (part 4, fig. 13): large solid black, small dashed red.
SPECIES_STYLE: dict[str, dict[str, Any]] = {
    "large": {"color": INK, "dash": "solid"},
    "small": {"color": "#c0392b", "dash": "dashed"},
}

#: Magnitudes below this are shown as 0.
TINY = 1e-12


def fmt(value: Any, digits: int = 4, *, none: str = "—") -> str:
    """A number for the screen: ``digits`` significant digits, |v| < :data:`TINY` as "0".

    ``None`` gives ``none``; ±∞ gives "∞"/"−∞"; NaN gives "—".  Never a denormal such as
    4.94e-324, never a negative zero.
    """
    if value is None:
        return none
    v = float(value)
    if math.isnan(v):
        return "—"
    if math.isinf(v):
        return "∞" if v > 0 else "−∞"
    if abs(v) < TINY:
        return "0"
    return f"{v:.{int(digits)}g}"


#: Where the errata of the reference are documented: the page the explorer itself serves
#: (``docs/errata.md`` rendered by :mod:`app.errata`, relative to the ``/app`` page); a
#: deployment that publishes the docs elsewhere sets ``SEGCORE_EXPLORER_ERRATA_URL``.
ERRATA_URL = os.environ.get("SEGCORE_EXPLORER_ERRATA_URL", "app/static/errata.html")


def errata_note(text: str) -> str:
    """A Markdown note that a value differs from the printed thesis, with the errata link.

    ``text`` is the project's own wording (never visitor input).
    """
    return f"⚠ {text} — see [Errata found in the reference]({ERRATA_URL})."
