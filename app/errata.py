"""The errata page the explorer links to (``app/static/errata.html``, served at
``/app/static/errata.html`` by the Bokeh server for the ``app/`` directory).

The page is the section "Errata shown on screen" of ``docs/explorer-figures.md`` (the values
the explorer's notes refer to) followed by ``docs/errata.md`` (the errata of the reference
found by checking every formula numerically), rendered once to HTML; ``python -m app.errata`` rewrites it after an edit, and
``tests/app/test_errata_page.py`` checks the two agree.  The text is the project's own: no
visitor input is involved.
"""

from __future__ import annotations

import html
import re
from pathlib import Path

import markdown

ROOT = Path(__file__).resolve().parent.parent
SOURCE = ROOT / "docs" / "errata.md"
FIGURES = ROOT / "docs" / "explorer-figures.md"
SECTION = "## Errata shown on screen"
PAGE = Path(__file__).resolve().parent / "static" / "errata.html"

_TEMPLATE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>body {{ font-family: system-ui, sans-serif; max-width: 52rem; margin: 2rem auto;
padding: 0 1rem; line-height: 1.5; }} code {{ background: #f4f1ee; padding: 0 .2em; }}</style>
</head>
<body>
{body}
</body>
</html>
"""


def render(source: str) -> str:
    """The HTML page of the errata Markdown ``source``."""
    # Python-Markdown needs a blank line before a list (GitHub's renderer does not)
    source = re.sub(r"(?m)^(?!\s*[-*] |\s*$)(.+)\n(?=[-*] )", r"\1\n\n", source)
    body = markdown.markdown(source, extensions=["tables"])
    first = source.splitlines()[0].lstrip("# ").strip() if source.strip() else "Errata"
    return _TEMPLATE.format(title=html.escape(first), body=body)


def source() -> str:
    """The Markdown of the page: the on-screen section, then the full list."""
    figures = FIGURES.read_text(encoding="utf-8")
    start = figures.index(SECTION)
    end = figures.find("\n## ", start + len(SECTION))
    section = figures[start : end if end >= 0 else len(figures)].strip()
    full = SOURCE.read_text(encoding="utf-8")
    title, _, rest = full.partition("\n")
    return f"{title}\n\n{section}\n\n## All errata found\n{rest}"


def main() -> None:
    PAGE.parent.mkdir(exist_ok=True)
    PAGE.write_text(render(source()), encoding="utf-8")


if __name__ == "__main__":
    main()
