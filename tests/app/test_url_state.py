"""The URL parser of the explorer (issue 9 B) and the escaping of echoed text (issue 9 A).

Every URL key of every scene is fed a corpus of malformed values (wrong type, non-finite,
out of range, over-long, repeated, empty); the value must be ignored with a warning exactly
when its declaration refuses it, the defaults must stay, the Explorer must build and the
warning must be escaped and bounded.
"""

from __future__ import annotations

import html
import itertools
import re

import pytest

from app.controls import DECLARATIONS, URL_PARAMETERS
from app.safe import escape_text
from app.scenes import SCENES
from app.shell import Explorer
from app.urlstate import MAX_LISTED, format_value, parse_query, preset_ids, url_key
from segcore.numerics.schemes import SCHEME_NAMES
from segcore.params import PROBLEMS

#: Malformed URL values (the 1 MB one included).
CORPUS = ["True", "False", "None", "nan", "inf", "-inf", "1e400", "[0.5]", "", " ", "0x10",
          "1,5", "x" * 1_000_000, "0.5\x00", "1e-400e", "{}"]  # fmt: skip

PAYLOADS = [
    "<script>window.__xss=1</script>",
    "<img src=x onerror=alert(document.domain)>",
    "`<img src=x onerror=alert(1)>`",
    "[click](javascript:alert(1))",
    "$$\\href{javascript:alert(1)}{x}$$",
    "\\(\\href{javascript:alert(1)}{x}\\)",
    "*a*{onclick=alert(1)}",
    '<details open ontoggle="alert(1)">',
]


def _declarations():
    scenes = {}
    for spec in SCENES:
        cls = spec.load()
        scenes[spec.slug] = {n: cls.declaration(n) for n in cls.url_parameters}
    controls = {n: DECLARATIONS[n] for n in URL_PARAMETERS}
    presets = {spec.slug: list(spec.load().presets) for spec in SCENES}
    return controls, scenes, presets


CONTROLS, SCENE_DECLS, PRESETS = _declarations()
ALL_KEYS = [(k, d) for k, d in CONTROLS.items()] + [
    (url_key(s, n), d) for s, ds in SCENE_DECLS.items() for n, d in ds.items()
]


def _refused(decl, text) -> bool:
    try:
        decl.parse(text)
    except ValueError:
        return True
    return False


def test_every_scene_parameter_is_declared():
    for spec in SCENES:
        cls = spec.load()
        for name in cls.url_parameters:
            decl = cls.declaration(name)
            assert decl.name == name
            assert getattr(cls, name) == decl.default  # the widget's default is declared
    assert PROBLEMS["explorer/solver-lab"]["scheme"].choices == tuple(SCHEME_NAMES)


def test_cone_defaults_are_table_a():
    import numpy as np

    from segcore.cone.material import table_a_material
    from segcore.cone.simulation import GATE_RADIUS

    A, P = table_a_material(), PROBLEMS["explorer/cone"]
    for name, value in [("zeta", np.degrees(A.zeta)), ("zeta1", np.degrees(A.zeta1)),
                        ("zeta2", np.degrees(A.zeta2)), ("zeta3", np.degrees(A.zeta3)),
                        ("L_mm", A.L * 1e3), ("d_mm", A.d * 1e3), ("beta_f", A.beta),
                        ("nu", A.nu), ("r0_mm", GATE_RADIUS * 1e3)]:  # fmt: skip
        assert P[name].default == pytest.approx(value, rel=1e-9), name


@pytest.mark.parametrize("value", CORPUS, ids=lambda v: repr(v[:12]) + f"/{len(v)}")
def test_parser_ignores_exactly_what_the_declaration_refuses(value):
    from urllib.parse import quote

    query = "&".join(f"{quote(k)}={quote(value)}" for k, _ in ALL_KEYS)
    parsed = parse_query("?" + query, CONTROLS, SCENE_DECLS, PRESETS)
    ignored = {k for k, _ in parsed.ignored}
    for key, decl in ALL_KEYS:
        assert (key in ignored) == _refused(decl, value), key
    accepted = dict(parsed.controls)
    for slug, vals in parsed.scenes.items():
        accepted.update({url_key(slug, n): v for n, v in vals.items()})
    for key, decl in ALL_KEYS:
        if key not in ignored:  # only booleans take True/False
            assert decl.kind == "boolean" and accepted[key] is (value == "True")


def test_repeated_and_unknown_keys_are_ignored():
    parsed = parse_query("?gamma=0.3&gamma=0.4&nope=1&scene=nowhere&preset=x",
                         CONTROLS, SCENE_DECLS, PRESETS)  # fmt: skip
    reasons = dict(parsed.ignored)
    assert "gamma" not in parsed.controls and "2 times" in reasons["gamma"]
    assert set(reasons) == {"gamma", "nope", "scene", "preset"}


@pytest.mark.parametrize("spec", SCENES, ids=lambda s: s.slug)
def test_explorer_builds_with_every_key_malformed(spec):
    """All keys of the scene get a malformed value (and a payload); defaults stay."""
    keys = [(k, d) for k, d in ALL_KEYS if "." not in k or k.startswith(spec.slug + ".")]
    values = itertools.cycle(CORPUS[2:] + PAYLOADS)  # no True/False: every value is refused
    pairs = [(k, next(values)) for k, _ in keys]
    from urllib.parse import urlencode

    ex = Explorer(query="?" + urlencode([("scene", spec.slug), *pairs]))
    assert ex.scene == spec.slug and spec.slug in ex.scenes
    scene = ex.scenes[spec.slug]
    for key, decl in keys:
        target, name = (scene, key.split(".", 1)[1]) if "." in key else (ex.controls, key)
        assert getattr(target, name) == decl.default, key
    _assert_safe_warning(ex, expected=len(keys))
    assert ex.template() is not None


def _assert_safe_warning(ex: Explorer, expected: int) -> None:
    text = ex.url_alert.object
    assert ex.url_alert.visible and text.startswith("**Ignored URL parameters**")
    body = text[len("**Ignored URL parameters**") :]
    for bad in ("<", ">", "`", "$$", "](", "\\(", "{", "\n"):
        assert bad not in body, bad
    assert len(text) < 4000  # truncated: the 1 MB value is not echoed
    if expected > MAX_LISTED:
        assert f"and {expected - MAX_LISTED} more" in text


def test_two_thousand_keys():
    query = "?scene=flux&" + "&".join(f"k{i}=<b>{i}</b>" for i in range(2000))
    ex = Explorer(query=query)
    _assert_safe_warning(ex, expected=2000)
    assert ex.controls.gamma == DECLARATIONS["gamma"].default


@pytest.mark.parametrize(
    "query", ["?gamma=True", "?scene=graded&psiA=False", "?scene=cone&cone.Q=True&Q=True"]
)
def test_the_blank_page_queries_of_the_issue_render(query):
    ex = Explorer(query=query)
    assert ex.url_alert.visible and ex.template() is not None
    assert ex.controls.gamma == 0.9 and ex.controls.psiA == 0.5


def test_valid_values_and_preset_are_applied():
    pid = next(iter(preset_ids(PRESETS["graded"])))
    ex = Explorer(query=f"?scene=graded&preset={pid}&gamma=0.7&projector=1&graded.ratio=2.5")
    g = ex.scenes["graded"]
    assert not ex.url_alert.visible, ex.url_alert.object
    assert g.preset.value == preset_ids(PRESETS["graded"])[pid]
    assert ex.controls.gamma == 0.7  # the explicit value wins over the preset's
    assert ex.controls.projector is True and g.ratio == 2.5
    assert ex.url.search.startswith(f"?scene=graded&preset={pid}&gamma=0.7&")


def test_unknown_preset_is_ignored_with_an_escaped_warning():
    ex = Explorer(query="?scene=flux&preset=<img src=x onerror=alert(1)>")
    assert ex.url_alert.visible and "<img" not in ex.url_alert.object
    assert "&#60;img" in ex.url_alert.object and "preset=" not in ex.url.search


@pytest.mark.parametrize("payload", PAYLOADS)
def test_escape_text_is_inert_and_lossless(payload):
    out = escape_text(payload)
    for bad in ("<", ">", "`", "$$", "](", "\\(", "\\href", "{", "*"):
        assert bad not in out
    assert html.unescape(out).replace("\u200b", "") == payload


def test_scene_alert_escapes_the_message():
    ex = Explorer(query="?scene=flux")
    scene = ex.scenes["flux"]
    scene.show_error("bad value <img src=x onerror=alert(1)> `x` $$\\href{javascript:1}{y}$$")
    assert "<img" not in scene.alert.object and "`" not in scene.alert.object
    assert scene.alert.disable_math and ex.url_alert.disable_math


def test_format_value_rounds_noise_only():
    sr = DECLARATIONS["Sr"]
    assert format_value(sr, 1.6100000000000003) == "1.61"
    assert format_value(sr, 0.123456) == "0.123456"  # off the grid: exact
    assert format_value(sr, -1.0) is None  # invalid values are not written
    assert format_value(DECLARATIONS["projector"], True) == "true"
    assert re.fullmatch(r"\d+", format_value(PROBLEMS["explorer/cone"]["sim_n"], 200))


def test_docs_list_every_key_and_preset():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "url.md").read_text()
    for key, _ in ALL_KEYS:
        assert f"`{key}`" in text, key
    for labels in PRESETS.values():
        for pid in preset_ids(labels):
            assert f"`{pid}`" in text, pid


@pytest.mark.parametrize(
    ("slug", "name", "value"),
    [("solver-lab", "n", 10**9), ("shearbox", "t_end", 1e9), ("wave-formation", "n", 10**6),
     ("cone", "sim_n", 10**6), ("flux", "probe", float("nan"))],
)  # fmt: skip
def test_typed_values_beyond_the_declaration_are_refused_before_computing(slug, name, value):
    ex = Explorer(query=f"?scene={slug}")
    scene = ex.scenes[slug]
    if hasattr(scene, "wait"):
        assert scene.wait(120)
    setattr(scene, name, value)  # what the widget's text box accepts
    if slug == "cone":
        with pytest.raises(ValueError, match=name):
            scene.run_simulation()
    else:
        assert scene.alert.visible and name in scene.alert.object
        decl = scene.declaration(name)
        assert escape_text(decl.range_text()) in scene.alert.object
