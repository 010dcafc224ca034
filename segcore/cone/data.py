"""Loaders for the cone experiments' tables (part 5 of Gajjar's thesis, Tables A–C).

The CSV files ship as package data in ``segcore/data/`` (see its README for their origin):

* ``cone_parameters.csv`` — Table A and the cone geometry of §5.1.1, part 5;
* ``cone_fingering_runs.csv`` — Table B (flux, critical radius ± error, number of fingers);
* ``cone_channel_widths.csv`` — Table C (flux, developed channels, finger width statistics).

Only the standard library ``csv`` module and numpy are used.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

__all__ = [
    "DATA_FILES",
    "data_path",
    "Parameter",
    "load_parameters",
    "table_a_si",
    "FingeringRuns",
    "load_fingering_runs",
    "ChannelWidths",
    "load_channel_widths",
]

#: The three shipped tables, by short name.
DATA_FILES = {
    "parameters": "cone_parameters.csv",
    "runs": "cone_fingering_runs.csv",
    "widths": "cone_channel_widths.csv",
}

# Unit conversions of the parameter table to SI.
_UNIT_TO_SI = {"deg": np.pi / 180.0, "mm": 1e-3, "cm3": 1e-6, "-": 1.0}


def data_path(name: str, path: str | Path | None = None) -> Path:
    """The file of table ``name`` ('parameters', 'runs', 'widths').

    Parameters
    ----------
    name : str
        Key of :data:`DATA_FILES`.
    path : str or Path, optional
        A CSV file (returned as is) or a directory holding the file under its standard name.
        Default: the package data directory.
    """
    if name not in DATA_FILES:
        raise ValueError(f"table name must be one of {sorted(DATA_FILES)}, got {name!r}")
    if path is None:
        return Path(str(resources.files("segcore") / "data" / DATA_FILES[name]))
    p = Path(path)
    if p.is_dir():
        p = p / DATA_FILES[name]
    if not p.is_file():
        raise ValueError(f"--data must be an existing CSV file or directory, got {str(path)!r}")
    return p


def _rows(p: Path, required: tuple[str, ...]) -> list[dict[str, str]]:
    with p.open(newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in required if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"data file {p.name} lacks the column(s) {missing}")
        rows = [r for r in reader if any((v or "").strip() for v in r.values())]
    if not rows:
        raise ValueError(f"data file {p.name} has no rows")
    return rows


@dataclass(frozen=True)
class Parameter:
    """One row of Table A: value in the table's unit and in SI."""

    name: str
    symbol: str
    value: float
    unit: str
    si: float
    note: str


def load_parameters(path: str | Path | None = None) -> dict[str, Parameter]:
    """Table A and the cone geometry (§5.1.1, part 5), keyed by symbol."""
    rows = _rows(data_path("parameters", path), ("name", "symbol", "value", "unit"))
    out: dict[str, Parameter] = {}
    for r in rows:
        unit = r["unit"].strip()
        value = float(r["value"])
        out[r["symbol"].strip()] = Parameter(
            r["name"].strip(),
            r["symbol"].strip(),
            value,
            unit,
            value * _UNIT_TO_SI.get(unit, 1.0),
            (r.get("note") or "").strip(),
        )
    return out


def table_a_si(path: str | Path | None = None) -> dict[str, float]:
    """Table A in SI units (angles in radians, lengths in m, volumes in m³)."""
    return {k: p.si for k, p in load_parameters(path).items()}


@dataclass(frozen=True)
class FingeringRuns:
    """Table B, part 5: one entry per monodisperse run."""

    run: np.ndarray
    Q_cm3s: np.ndarray
    r_crit_mm: np.ndarray
    r_crit_err_mm: np.ndarray
    n_fingers: np.ndarray

    def __len__(self) -> int:
        return int(self.run.size)


def load_fingering_runs(path: str | Path | None = None) -> FingeringRuns:
    """Table B: flux Q (cm³/s), r_crit ± error (mm) and the number of fingers."""
    cols = ("run", "flux_cm3_per_s", "r_crit_mm", "r_crit_err_mm", "n_fingers")
    rows = _rows(data_path("runs", path), cols)
    a = {c: np.array([float(r[c]) for r in rows]) for c in cols}
    return FingeringRuns(
        a["run"].astype(int),
        a["flux_cm3_per_s"],
        a["r_crit_mm"],
        a["r_crit_err_mm"],
        a["n_fingers"],
    )


@dataclass(frozen=True)
class ChannelWidths:
    """Table C, part 5: developed channels and finger widths."""

    run: np.ndarray
    Q_cm3s: np.ndarray
    n_channels: np.ndarray
    mean_width_mm: np.ndarray
    std_width_mm: np.ndarray

    def __len__(self) -> int:
        return int(self.run.size)


def load_channel_widths(path: str | Path | None = None) -> ChannelWidths:
    """Table C: flux, number of developed channels, mean and s.d. of the finger width."""
    cols = (
        "run",
        "flux_cm3_per_s",
        "n_developed_channels",
        "mean_finger_width_mm",
        "std_finger_width_mm",
    )
    rows = _rows(data_path("widths", path), cols)
    a = {c: np.array([float(r[c]) for r in rows]) for c in cols}
    return ChannelWidths(
        a["run"].astype(int),
        a["flux_cm3_per_s"],
        a["n_developed_channels"],
        a["mean_finger_width_mm"],
        a["std_finger_width_mm"],
    )
