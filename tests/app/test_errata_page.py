"""The errata page served by the explorer is docs/errata.md, rendered; the notes link to it."""

from __future__ import annotations

from app import errata, theme


def test_served_errata_page_matches_the_docs():
    committed = errata.PAGE.read_text(encoding="utf-8")
    assert committed == errata.render(errata.source()), "run python -m app.errata"
    for value in ("1.078", "0.3475"):  # the values the on-screen notes are about
        assert value in committed


def test_errata_notes_link_to_the_served_page():
    note = theme.errata_note("h_crit differs")
    assert "(app/static/errata.html)" in note
