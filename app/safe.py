"""Text a visitor can influence, made safe for the explorer's Markdown, HTML and Alert panes.

Every message that may echo user input (a URL value, a ``ValueError`` text, an exception
of a scene that failed to load) goes through :func:`escape_text` before it meets a pane that
renders Markdown, HTML or mathematics: HTML special characters and every character with a
meaning in Markdown (links, emphasis, code spans, tables, headings) become numeric character
references, which Markdown renders as the literal character and never as syntax; the TeX
delimiters of MathJax/KaTeX (``$$``, ``\\(``, ``\\[``) are broken by a zero-width space, so
nothing is typeset (``\\href{javascript:…}`` included); line breaks become spaces, so the text
stays one inline paragraph.
"""

from __future__ import annotations

__all__ = ["escape_text", "truncate"]

#: Characters replaced by their numeric character reference (``_`` stays: an intraword
#: underscore is never emphasis, and parameter names such as ``t_end`` stay readable).
_SPECIAL = "&<>\"'`*{}[]()#+-!|~:=\\$%@^"
_MAP = {ord(c): f"&#{ord(c)};" for c in _SPECIAL}
# break the TeX delimiters $$, \( and \[ of MathJax / KaTeX in the rendered text
_MAP[ord("$")] = "&#36;&#8203;"
_MAP[ord("\\")] = "&#92;&#8203;"
for _c in "\r\n\t\f\v":
    _MAP[ord(_c)] = " "
# characters that are invisible or reorder text (bidi controls) are dropped
for _c in "\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\x00":
    _MAP[ord(_c)] = ""

#: Longest user-derived text shown, in characters (before escaping).
MAX_SHOWN = 120


def truncate(text: str, limit: int = MAX_SHOWN) -> str:
    """``text`` cut to ``limit`` characters, with ``…`` when it was longer."""
    return text if len(text) <= limit else text[: max(0, limit - 1)] + "…"


def escape_text(text: object, limit: int | None = None) -> str:
    """``text`` as inert Markdown/HTML: shown literally, never rendered as markup or math.

    Parameters
    ----------
    text : object
        Any value; it is converted with ``str`` first.
    limit : int, optional
        Cut the text to this many characters first (see :func:`truncate`).

    Returns
    -------
    str
        The escaped text; every character with a meaning in HTML, Markdown or TeX is a
        numeric character reference.
    """
    s = str(text)
    if limit is not None:
        s = truncate(s, limit)
    return s.translate(_MAP)
