"""Export in a real browser (issue 10, G): PNG, SVG and CSV downloads, "copy link".

Headless Chromium must receive each file (``page.expect_download``).  The PNG must decode
at the plot's size in device pixels (its IHDR width/height against the plot's CSS px ×
``devicePixelRatio``), the SVG must parse as XML and hold the plot's paths and its typeset
axis label (BokehJS embeds each MathJax label as a nested SVG ``<image>``: glyph outlines
whose ``data-c`` attributes name the characters), a CSV must parse with its parameter header, and "copy link" must put the page address on the
clipboard.
"""

from __future__ import annotations

import base64
import csv
import io
import struct
import unicodedata
import urllib.parse
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from .page_helpers import goto

pytestmark = pytest.mark.browser

#: JavaScript: CSS size of every figure's PlotView (what ``export`` paints), and the DPR.
PLOT_SIZE_JS = """() => {
  const sizes = [];
  const all = (v) => {
    if (v == null) return;
    if (v.model && v.model.type === 'Figure') sizes.push([v.model.id, v.bbox.width, v.bbox.height]);
    for (const c of (v.children_views ? v.children_views() : [])) all(c);
  };
  for (const r of Bokeh.index) all(r);
  return {sizes, ratio: window.devicePixelRatio};
}"""


def png_size(data: bytes) -> tuple[int, int]:
    """Width and height from a PNG's IHDR chunk (bytes 16–24)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", data[:8]
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


XLINK = "{http://www.w3.org/1999/xlink}href"


def math_texts(root: ET.Element) -> list[str]:
    """The texts typeset in the SVG's embedded MathJax images (one string per image).

    Each ``<image href="data:image/svg+xml,…">`` is decoded and parsed; every glyph
    reference (``<use data-c="1D6FE" xlink:href="#…">``) must point at an outline in the
    image's ``<defs>`` (non-empty unless a space), and the ``data-c`` code points spell the
    text (NFKC: 𝛾 → γ, no-break space → space).
    """
    out = []
    for el in root.iter():
        href = el.get("href") or el.get(XLINK) or ""
        if not (el.tag.endswith("image") and href.startswith("data:image/svg+xml")):
            continue
        head, body = href.split(",", 1)
        raw = base64.b64decode(body) if head.endswith(";base64") else urllib.parse.unquote(body)
        inner = ET.fromstring(raw)
        outline = {e.get("id"): e.get("d", "") for e in inner.iter() if e.tag.endswith("path")}
        chars = []
        for e in inner.iter():
            code = e.get("data-c")
            if code is None:
                continue
            char = chr(int(code, 16))
            ref = e.get(XLINK) or e.get("href")
            if ref is not None:  # the glyph's outline is in the file (empty for a space)
                assert ref.startswith("#") and ref[1:] in outline, ref
                assert outline[ref[1:]].strip() or char.isspace(), ref
            chars.append(char)
        out.append(" ".join(unicodedata.normalize("NFKC", "".join(chars)).split()))
    return out


def download(page, locator, tmp_path: Path) -> tuple[str, bytes]:
    with page.expect_download(timeout=60000) as info:
        locator.click()
    d = info.value
    target = tmp_path / d.suggested_filename
    d.save_as(target)
    return d.suggested_filename, target.read_bytes()


def test_png_svg_csv_downloads_and_copy_link(browser, explorer_url, tmp_path):
    ctx = browser.new_context(
        viewport={"width": 1366, "height": 768}, device_scale_factor=2, accept_downloads=True
    )
    origin = explorer_url.rsplit("/", 1)[0]
    ctx.grant_permissions(["clipboard-read", "clipboard-write"], origin=origin)
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene=homogeneous&gamma=0.9&phi0=0.5&Sr=0.5")
        info = page.evaluate(PLOT_SIZE_JS)
        assert info["ratio"] == 2
        # the export bar's first row is the scene's first figure
        name, data = download(page, page.locator(".segcore-export-png button").first, tmp_path)
        assert name == "segcore-homogeneous-1.png"
        w, h = png_size(data)
        sizes = {(round(a * info["ratio"]), round(b * info["ratio"])) for _, a, b in info["sizes"]}
        assert (w, h) in sizes, (w, h, sizes)
        assert w >= 400 and h >= 400  # a real plot at 2 device px per CSS px

        name, data = download(page, page.locator(".segcore-export-svg button").first, tmp_path)
        assert name == "segcore-homogeneous-1.svg"
        root = ET.fromstring(data)
        assert root.tag.endswith("svg")
        css = {(round(a), round(b)) for _, a, b in info["sizes"]}
        assert (round(float(root.get("width"))), round(float(root.get("height")))) in css
        paths = [e for e in root.iter() if e.tag.endswith("path")]
        assert len(paths) >= 10  # axes, grid, curves of the phase diagram
        # the typeset x-axis label is in the vector file (outlines + character codes)
        labels = math_texts(root)
        assert "γ (flux asymmetry, dimensionless)" in labels, labels

        name, data = download(page, page.get_by_role("button", name="(ξ, ψ) lines (CSV)"), tmp_path)
        assert name.endswith(".csv")
        lines = data.decode("utf-8").splitlines()
        header = [x for x in lines if x.startswith("#")]
        assert header and "gamma = 0.9" in header[0] and "phi0 = 0.5" in header[0]
        rows = list(csv.reader(io.StringIO("\n".join(x for x in lines if not x.startswith("#")))))
        assert len(rows) > 10 and len({len(r) for r in rows}) == 1

        href = page.evaluate("() => window.location.href")
        assert "gamma=0.9" in href
        page.locator(".segcore-copy-link button").click()
        page.wait_for_function(
            "() => navigator.clipboard.readText().then((t) => t.length > 0)", timeout=10000
        )
        assert page.evaluate("() => navigator.clipboard.readText()") == href
    finally:
        ctx.close()
