"""The explorer's state in the URL: one parser for every parameter type, one writer.

The query string holds the visible scene (``scene=``), the chosen preset of that scene
(``preset=``), the shared controls under their declared names (``gamma=0.9``) and each
scene's own parameters under ``<scene slug>.<name>`` (``shearbox.Sr=0.03``).  Every value is
parsed by its declaration (:meth:`segcore.params.Param.parse`: numbers, integers, booleans
and choices; booleans, NaN, ±inf, ``[0.5]``, over-long text refused) and checked against the
declaration's bounds before anything is applied; a refused, unknown or repeated key is
ignored and listed (escaped, truncated) in a warning.  Values are written rounded to the
widget's step.  The full scheme is documented in ``docs/url.md``.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import parse_qsl, urlencode

import panel as pn

from segcore.params import Param

from .debounce import Debounce
from .safe import escape_text

__all__ = [
    "ParsedQuery",
    "UrlWriter",
    "format_value",
    "parse_query",
    "preset_id",
    "preset_ids",
    "url_key",
    "warning_text",
]

#: Milliseconds after the last change at which the address bar follows the parameters.
URL_DELAY_MS = 250
#: Ignored keys listed by name in the warning (the others are counted).
MAX_LISTED = 8
#: Longest key shown in the warning, in characters.
MAX_KEY_SHOWN = 40


def url_key(slug: str, name: str) -> str:
    """The URL key of the scene ``slug``'s own parameter ``name``: ``"<slug>.<name>"``."""
    return f"{slug}.{name}"


def preset_id(label: str) -> str:
    """The URL spelling of a text: ASCII, lower case, words joined by ``-`` (≤ 60 chars)."""
    ascii_ = unicodedata.normalize("NFKD", label).encode("ascii", "ignore").decode()
    return re.sub(r"[^a-z0-9]+", "-", ascii_.lower()).strip("-")[:60].rstrip("-") or "preset"


def _short(label: str) -> str:
    """The figure part of a label: up to the first ``:`` or `` (``."""
    return re.split(r":| \(", label, maxsplit=1)[0]


def preset_ids(labels: Iterable[str]) -> dict[str, str]:
    """``id → label`` of a scene's presets.

    The id spells the label's figure part (``"Fig. 5(c): …"`` → ``fig-5-c``); presets of
    the same figure are spelled in full; ``-2``, ``-3`` … settle any remaining collision.
    """
    labels = list(labels)
    short = [preset_id(_short(s)) for s in labels]
    out: dict[str, str] = {}
    for label, sid in zip(labels, short, strict=True):
        base = pid = sid if short.count(sid) == 1 else preset_id(label)
        k = 2
        while pid in out:
            pid, k = f"{base}-{k}", k + 1
        out[pid] = label
    return out


def format_value(decl: Param, value: Any) -> str | None:
    """``value`` as URL text, rounded to the declaration's step; None if it is invalid.

    A number within float noise of the step grid is written as the grid value
    (``1.6100000000000003`` → ``1.61``); a number off the grid (a preset's exact φ_R) keeps
    its shortest exact spelling, so reopening the link restores it bit for bit.
    """
    try:
        v = decl.check(value)
    except ValueError:
        return None
    if decl.kind == "boolean":
        return "true" if v else "false"
    if decl.kind == "integer":
        return str(int(v))
    if decl.kind != "number":
        return str(v)
    v = float(v)
    r = decl.round_to_step(v)
    if decl.step is not None and abs(r - v) <= 1e-9 * max(decl.step, abs(v)):
        v = r
    return repr(v) if v != int(v) or abs(v) >= 1e15 else str(int(v))


@dataclass
class ParsedQuery:
    """A URL query split by destination; every value already parsed and validated."""

    scene: str | None = None
    preset: str | None = None
    lecture: int | None = None
    controls: dict[str, Any] = field(default_factory=dict)
    scenes: dict[str, dict[str, Any]] = field(default_factory=dict)
    ignored: list[tuple[str, str]] = field(default_factory=list)  # (key, reason)


def _fields(search: str) -> tuple[dict[str, str], list[tuple[str, str]]]:
    """Raw ``key → value`` (first occurrence order); repeated keys are refused."""
    pairs = parse_qsl(search.lstrip("?"), keep_blank_values=True)
    counts: dict[str, int] = {}
    for k, _ in pairs:
        counts[k] = counts.get(k, 0) + 1
    raw = {k: v for k, v in pairs if counts[k] == 1}
    repeated = [(k, f"given {counts[k]} times") for k in counts if counts[k] > 1]
    return raw, repeated


def parse_query(
    search: str,
    controls: Mapping[str, Param],
    scenes: Mapping[str, Mapping[str, Param]],
    presets: Mapping[str, Iterable[str]],
) -> ParsedQuery:
    """Parse a query string against the declarations.

    Parameters
    ----------
    search : str
        The query (``"?scene=graded&gamma=0.35"``, the ``?`` optional).
    controls : mapping
        ``key → Param`` of the shared controls (key = parameter name).
    scenes : mapping
        ``slug → {name → Param}`` of every scene's own URL parameters.
    presets : mapping
        ``slug → preset labels`` of every scene.

    Returns
    -------
    ParsedQuery
        The accepted values and the ignored keys with the reason (user text, unescaped).
    """
    raw, ignored = _fields(search)
    out = ParsedQuery(ignored=ignored)
    own = {url_key(s, n): (s, n, d) for s, ds in scenes.items() for n, d in ds.items()}
    for key, text in raw.items():
        try:
            if key == "scene":
                if text not in scenes:
                    raise ValueError(f"scene must be one of {', '.join(scenes)}")
                out.scene = text
            elif key == "preset":
                out.preset = text  # checked against the scene's presets below
            elif key == "lecture":
                from .lecture import parse_step

                out.lecture = parse_step(text)
                if out.lecture is None:
                    raise ValueError("lecture must be a step number of the lecture")
            elif key in controls:
                out.controls[key] = controls[key].parse(text)
            elif key in own:
                slug, name, decl = own[key]
                out.scenes.setdefault(slug, {})[name] = decl.parse(text)
            else:
                raise ValueError("unknown parameter")
        except ValueError as exc:
            out.ignored.append((key, str(exc)))
    if out.preset is not None:
        slug = out.scene if out.scene is not None else next(iter(scenes), None)
        if slug is None or out.preset not in preset_ids(presets.get(slug, ())):
            out.ignored.append(("preset", f"no preset {out.preset!r} in this scene"))
            out.preset = None
    return out


def warning_text(ignored: list[tuple[str, str]]) -> str:
    """The escaped Markdown of the "Ignored URL parameters" warning ("" if none)."""
    if not ignored:
        return ""
    items = [
        f"{escape_text(k, MAX_KEY_SHOWN)} ({escape_text(reason, 120)})"
        for k, reason in ignored[:MAX_LISTED]
    ]
    more = len(ignored) - MAX_LISTED
    tail = f"; and {more} more" if more > 0 else ""
    return "**Ignored URL parameters** (the defaults stay): " + "; ".join(items) + tail + "."


class UrlWriter:
    """Writes ``query()`` to the address bar once the parameters pause.

    In a server session the address bar follows :data:`URL_DELAY_MS` after the last change
    (one history update per pause, not one per slider step); outside one (tests, scripts)
    at once.  ``search`` is the last query written.
    """

    def __init__(self, query: Callable[[], str]) -> None:
        self.query = query
        self.search = ""
        self._later = Debounce(self.flush, URL_DELAY_MS)

    def changed(self, *_: Any) -> None:
        """Schedule a write (a watcher callback); outside a server session write at once."""
        if not self._later.poke():
            self.flush()

    def flush(self) -> None:
        """Write the current query to the location (if there is one) now."""
        search = "?" + self.query()
        self.search = search
        loc = pn.state.location
        if loc is not None and loc.search != search:
            loc.search = search


def encode(pairs: Iterable[tuple[str, str]]) -> str:
    """``urlencode`` keeping ``.`` and ``-`` of the keys readable."""
    return urlencode(list(pairs), safe=".-")
