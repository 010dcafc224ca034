"""segcore.fit data loading: every bad data set is one ValueError (API) / exit 2 + one line (CLI)."""

from __future__ import annotations

import numpy as np
import pytest

from segcore.cli import main
from segcore.fit import MAX_BYTES, MAX_ROWS, fit, parse_csv

GOOD_ROWS = [f"{x},{z},{0.5}" for x in (0.0, 0.5) for z in (0.1, 0.3, 0.5, 0.7)]
GOOD = "x,z,phi\n" + "\n".join(GOOD_ROWS) + "\n"


def _csv(rows: list[str], header: str = "x,z,phi") -> str:
    return header + "\n" + "\n".join(rows) + "\n"


def _varied(x_values=(0.0, 0.5)) -> list[str]:
    return [f"{x},{z},{z}" for x in x_values for z in (0.1, 0.2, 0.3, 0.5, 0.6, 0.7)]


#: (name, CSV text, word the one-line message must contain)
BAD = [
    ("empty", "", "empty"),
    ("only comments", "# a comment\n\n", "empty"),
    ("header only", "x,z,phi\n", "at least"),
    ("missing column", _csv([r.rsplit(",", 1)[0] for r in GOOD_ROWS], "x,z"), "missing: phi"),
    ("duplicate column", _csv([r + ",1" for r in GOOD_ROWS], "x,z,phi,z"), "duplicate column"),
    ("non-numeric", _csv(GOOD_ROWS[:-1] + ["0.5,0.7,abc"]), "not a number"),
    ("python expression", _csv(GOOD_ROWS[:-1] + ["0.5,0.7,__import__('os')"]), "not a number"),
    ("nan", _csv(GOOD_ROWS[:-1] + ["0.5,0.7,nan"]), "not a number"),
    ("inf", _csv(GOOD_ROWS[:-1] + ["inf,0.7,0.5"]), "not a number"),
    ("underscore number", _csv(GOOD_ROWS[:-1] + ["0.5,0.7,1_0"]), "not a number"),
    ("overflow", _csv(GOOD_ROWS[:-1] + ["1e999,0.7,0.5"]), "out of range"),
    ("empty cell", _csv(GOOD_ROWS[:-1] + ["0.5,,0.5"]), "not a number"),
    ("short row", _csv(GOOD_ROWS[:-1] + ["0.5,0.7"]), "cells"),
    ("z above 1", _csv(GOOD_ROWS[:-1] + ["0.5,1.2,0.5"]), "z must lie in [0, 1]"),
    ("phi below 0", _csv(GOOD_ROWS[:-1] + ["0.5,0.7,-0.1"]), "phi must lie in [0, 1]"),
    ("x negative", _csv(GOOD_ROWS[:-1] + ["-0.5,0.7,0.5"]), "x must lie in"),
    ("duplicate point", _csv(GOOD_ROWS + [GOOD_ROWS[-1]]), "duplicate measurement"),
    ("NUL bytes", "x,z,phi\n\x00\n", "not text"),
]

#: data sets that parse but cannot identify the parameters
UNIDENTIFIABLE = [
    ("inflow only", _csv(_varied((0.0,))), "x > 0"),
    ("constant phi", GOOD, "constant"),
    ("one height", _csv([f"{x},0.5,{x / 10}" for x in range(1, 9)]), "same z"),
]


@pytest.mark.parametrize("name,text,word", BAD, ids=[b[0] for b in BAD])
def test_bad_csv_raises_value_error(name, text, word):
    with pytest.raises(ValueError, match=None) as e:
        parse_csv(text)
    assert word in str(e.value)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize(
    "name,text,word", BAD + UNIDENTIFIABLE, ids=[b[0] for b in BAD + UNIDENTIFIABLE]
)
def test_bad_csv_cli_exit_2_one_line(tmp_path, capsys, name, text, word):
    path = tmp_path / "data.csv"
    path.write_text(text)
    code = main(["fit", "homogeneous", "--data", str(path), "--boot", "0", "--grid", "2"])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("segcore fit: error:")
    assert word in lines[0]


@pytest.mark.parametrize("name,text,word", UNIDENTIFIABLE, ids=[u[0] for u in UNIDENTIFIABLE])
def test_unidentifiable_api(name, text, word):
    data = parse_csv(text)
    for problem in ("homogeneous", "graded"):
        with pytest.raises(ValueError) as e:
            fit(problem, data, n_boot=0, n_grid=2)
        assert word in str(e.value)


def test_not_utf8_and_too_large():
    with pytest.raises(ValueError, match="UTF-8"):
        parse_csv(b"x,z,phi\n\xff\xfe,1,1\n")
    with pytest.raises(ValueError, match=f"limit of {MAX_BYTES} bytes"):
        parse_csv(b"x" * (MAX_BYTES + 1))
    rows = [f"{i / MAX_ROWS},{0.5},{0.5}" for i in range(MAX_ROWS + 1)]
    with pytest.raises(ValueError, match=f"more than the limit of {MAX_ROWS}"):
        parse_csv(_csv(rows))


def test_missing_file_and_bad_options(tmp_path, capsys):
    assert main(["fit", "graded", "--data", str(tmp_path / "none.csv")]) == 2
    assert "cannot be read" in capsys.readouterr().err
    path = tmp_path / "d.csv"
    path.write_text(_csv(_varied()))
    for opts, word in [
        (["--family", "nope"], "family"),
        (["--boot", "-1"], "n_boot"),
        (["--grid", "99"], "n_grid"),
        (["--profile", "linear:2"], "alpha"),
    ]:
        assert main(["fit", "graded", "--data", str(path), *opts]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and word in err[0]


def test_good_csv_parses_with_comments_bom_and_column_order():
    text = "\ufeff# synthetic\nphi, X ,z\n" + "\n".join(
        f"{z},{x},{z}" for x in (0, 1) for z in (0.2, 0.4, 0.6)
    )
    d = parse_csv(text.encode("utf-8"))
    assert d.n == 6
    np.testing.assert_array_equal(d.x, [0, 0, 0, 1, 1, 1])
    np.testing.assert_array_equal(d.phi, d.z)
    again = parse_csv(d.to_csv())
    np.testing.assert_array_equal(again.phi, d.phi)
