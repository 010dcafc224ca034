"""Measured concentration fields φ(x, z) for fitting (Gajjar 2016, thesis, part 2 §5–6).

A data set is a CSV table with a header naming the columns ``x``, ``z`` and ``phi``: the
downstream distance and the height in the theory's scaled units (the x, z of
:meth:`segcore.solution.Solution.phi_xz`) and the measured small-particle concentration.
Rows may come from any number of stations.  The text is parsed with :mod:`csv` and a strict
number pattern only (nothing is evaluated); every problem is reported as one ``ValueError``
naming the line, column or rule broken.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._typing import FloatArray

__all__ = [
    "FitData",
    "parse_csv",
    "load_csv",
    "check_identifiable",
    "MAX_BYTES",
    "MAX_ROWS",
    "MIN_ROWS",
    "COLUMNS",
]


#: Largest accepted file, in bytes (2 MiB).
MAX_BYTES = 2 * 1024 * 1024
#: Most data rows accepted (each residual evaluation is O(rows); 20 000 keeps a solve in ms).
MAX_ROWS = 20_000
#: Fewest data rows: more than the largest number of fitted parameters plus the noise level.
MIN_ROWS = 6
#: The required columns.
COLUMNS = ("x", "z", "phi")
#: Largest accepted downstream distance x (scaled units).
MAX_X = 1e6

# A plain decimal number: no ``nan``/``inf``, no underscores, no hex, nothing evaluated.
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


@dataclass(frozen=True)
class FitData:
    """A validated data set: arrays ``x``, ``z``, ``phi`` (one entry per measurement)."""

    x: FloatArray
    z: FloatArray
    phi: FloatArray
    name: str = "data"

    @property
    def n(self) -> int:
        """Number of measurements."""
        return int(self.x.size)

    @property
    def stations(self) -> FloatArray:
        """The distinct downstream positions x, sorted."""
        return np.unique(self.x)

    def to_csv(self) -> str:
        """The data as CSV text with the header ``x,z,phi``."""
        rows = ["x,z,phi"] + [
            f"{a:.10g},{b:.10g},{c:.10g}" for a, b, c in zip(self.x, self.z, self.phi, strict=True)
        ]
        return "\n".join(rows) + "\n"


def _number(cell: str, line: int, col: str) -> float:
    s = cell.strip()
    if not _NUMBER.match(s):
        shown = s if len(s) <= 20 else s[:20] + "…"
        raise ValueError(f"line {line}, column {col}: not a number: {shown!r}")
    v = float(s)
    if not math.isfinite(v):
        raise ValueError(f"line {line}, column {col}: number out of range")
    return v


def _header(row: list[str], line: int) -> dict[str, int]:
    names = [c.strip().lower() for c in row]
    seen: set[str] = set()
    for c in names:
        if c in seen:
            raise ValueError(f"line {line}: duplicate column {c[:20]!r} in the header")
        seen.add(c)
    missing = [c for c in COLUMNS if c not in names]
    if missing:
        raise ValueError(
            f"line {line}: the header must name the columns x, z, phi; missing: {', '.join(missing)}"
        )
    return {c: names.index(c) for c in COLUMNS}


def _decode(raw: bytes | str) -> str:
    if isinstance(raw, str):
        if len(raw.encode("utf-8", "surrogatepass")) > MAX_BYTES:
            raise ValueError(f"data file larger than the limit of {MAX_BYTES} bytes")
        return raw
    if len(raw) > MAX_BYTES:
        raise ValueError(f"data file larger than the limit of {MAX_BYTES} bytes")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ValueError("data file is not UTF-8 text") from None


def _rows(text: str) -> list[tuple[int, list[str]]]:
    """Non-empty, non-comment rows with their line numbers (``#`` starts a comment line)."""
    if "\x00" in text:
        raise ValueError("data file is not text (contains NUL bytes)")
    out = []
    for i, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        if not row or all(not c.strip() for c in row):
            continue
        if row[0].lstrip().startswith("#"):
            continue
        out.append((i, row))
        if len(out) > MAX_ROWS + 1:
            raise ValueError(f"data file has more than the limit of {MAX_ROWS} data rows")
    return out


def _check_ranges(x: FloatArray, z: FloatArray, phi: FloatArray, lines: list[int]) -> None:
    for arr, name, lo, hi in ((x, "x", 0.0, MAX_X), (z, "z", 0.0, 1.0), (phi, "phi", 0.0, 1.0)):
        bad = np.nonzero((arr < lo) | (arr > hi))[0]
        if bad.size:
            j = int(bad[0])
            raise ValueError(
                f"line {lines[j]}: {name} must lie in [{lo:g}, {hi:g}], got {arr[j]:g}"
            )
    key = np.stack([x, z], axis=1)
    _, first, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    if np.any(counts > 1):
        j = int(first[np.argmax(counts > 1)])
        raise ValueError(
            f"duplicate measurement at x = {x[j]:g}, z = {z[j]:g} (line {lines[j]} and later)"
        )


def parse_csv(raw: bytes | str, name: str = "data") -> FitData:
    """Parse and validate CSV text (or bytes) into :class:`FitData`.

    Raises ``ValueError`` (one line) on an empty or over-large file (:data:`MAX_BYTES`,
    :data:`MAX_ROWS`), a missing or duplicate column, a row of the wrong length, a cell that
    is not a plain decimal number (``nan``, ``inf`` are refused), ``x < 0``, ``z`` or ``phi``
    outside [0, 1], or two measurements at the same (x, z).
    """
    rows = _rows(_decode(raw))
    if not rows:
        raise ValueError("data file is empty (a header x,z,phi and data rows are needed)")
    line0, head = rows[0]
    idx = _header(head, line0)
    if len(rows) - 1 < MIN_ROWS:
        raise ValueError(f"data file has {len(rows) - 1} data rows; at least {MIN_ROWS} are needed")
    vals = np.empty((len(rows) - 1, 3))
    lines = []
    for k, (line, row) in enumerate(rows[1:]):
        if len(row) != len(head):
            raise ValueError(f"line {line}: {len(row)} cells, the header has {len(head)}")
        for j, col in enumerate(COLUMNS):
            vals[k, j] = _number(row[idx[col]], line, col)
        lines.append(line)
    x, z, phi = (np.ascontiguousarray(vals[:, j]) for j in range(3))
    _check_ranges(x, z, phi, lines)
    return FitData(x, z, phi, name)


def load_csv(path: str | Path) -> FitData:
    """Read and parse a CSV file (its size is checked before it is read)."""
    p = Path(path)
    try:
        size = p.stat().st_size
    except OSError:
        raise ValueError(f"data file {str(path)[:200]!r} cannot be read") from None
    if size > MAX_BYTES:
        raise ValueError(f"data file larger than the limit of {MAX_BYTES} bytes")
    try:
        raw = p.read_bytes()
    except OSError:
        raise ValueError(f"data file {str(path)[:200]!r} cannot be read") from None
    return parse_csv(raw, p.name)


def check_identifiable(data: FitData, n_params: int) -> None:
    """``ValueError`` unless the data can identify ``n_params`` parameters plus the noise.

    At the inflow x = 0 the field is the inflow condition alone, independent of S_r and the
    flux, so at least one station must lie at x > 0; a constant φ carries no structure; and
    the rows must outnumber the parameters plus the noise level.
    """
    if not np.any(data.x > 0.0):
        raise ValueError(
            "data cannot identify S_r or the flux: every row is at x = 0 (the inflow); "
            "add a station at x > 0"
        )
    if float(np.ptp(data.phi)) == 0.0:
        raise ValueError("data cannot identify the parameters: phi is constant in every row")
    if np.unique(data.z).size < 2:
        raise ValueError("data cannot identify the parameters: every row has the same z")
    if data.n < n_params + 2:
        raise ValueError(
            f"data has {data.n} rows; fitting {n_params} parameters needs at least {n_params + 2}"
        )
