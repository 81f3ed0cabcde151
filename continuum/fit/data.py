"""Measured cooling curves: the CSV format a fit reads, and its checks.

A file holds one table with named columns whose names carry their SI units::

    # any comment lines (also between rows)
    t_s,theta_t_m2_s2,sigma_theta_t_m2_s2,theta_r_m2_s2
    0.0,2.50e-3,1.2e-4,1.0e-3
    0.1,2.31e-3,1.1e-4,

Columns (:data:`SERIES`): ``t_s`` (time [s], required, >= 0 and strictly increasing), and at
least one measured series: ``theta_t_m2_s2`` (Theta_T = <c^2>/N per translational degree of
freedom [m^2/s^2]), ``theta_r_m2_s2`` (Theta_R per rotational degree of freedom [m^2/s^2]),
``theta_r_over_theta_t`` (their ratio, dimensionless). Each may have its standard deviation
``sigma_<column>`` in the same units (> 0). An empty cell (or ``nan``) is a value not measured
at that time. Without a sigma column the series' noise is taken as an unknown constant
*relative* error, sigma_i = s |y_i|, with s estimated from the residuals (continuum.fit).

A malformed file is refused with a ValueError that names the line (1-based, counting comment
lines) and the column (1-based index and name).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from continuum.io.files import write_csv

TIME_COLUMN = "t_s"


@dataclass(frozen=True)
class SeriesKind:
    """One kind of measured series: its short name, CSV column, unit and plot label."""

    name: str
    column: str
    unit: str
    label: str
    #: a zero value is physical (with a given sigma); Theta_T must be > 0
    zero_allowed: bool

    @property
    def sigma_column(self) -> str:
        return "sigma_" + self.column


#: The series a fit can use, by short name.
SERIES = {
    "theta_t": SeriesKind("theta_t", "theta_t_m2_s2", "m^2/s^2", "Theta_T", False),
    "theta_r": SeriesKind("theta_r", "theta_r_m2_s2", "m^2/s^2", "Theta_R", True),
    "ratio": SeriesKind("ratio", "theta_r_over_theta_t", "", "Theta_R/Theta_T", True),
}
_BY_COLUMN = {k.column: k for k in SERIES.values()}
_SIGMA_COLUMNS = {k.sigma_column: k for k in SERIES.values()}


@dataclass
class CoolingData:
    """Measured series on common times ``t`` [s]; NaN marks a value not measured at that time.

    ``values[name]`` and ``sigma[name]`` are arrays as long as ``t`` (``sigma[name]`` is None when
    the file gives no sigma column for that series: unknown relative noise).
    """

    t: np.ndarray
    values: dict
    sigma: dict
    source: str = "<memory>"
    comments: list = field(default_factory=list)

    def __post_init__(self):
        self.t = np.asarray(self.t, dtype=float)
        for name in list(self.values):
            if name not in SERIES:
                raise ValueError(f"unknown series {name!r}; valid names: {', '.join(SERIES)}")
            self.values[name] = np.asarray(self.values[name], dtype=float)
            s = self.sigma.get(name)
            self.sigma[name] = None if s is None else np.broadcast_to(np.asarray(s, float), self.t.shape).copy()

    @property
    def series(self) -> list[str]:
        """The names of the measured series, in :data:`SERIES` order."""
        return [n for n in SERIES if n in self.values]

    def measured(self, name) -> np.ndarray:
        """Boolean mask of the times at which series ``name`` was measured."""
        return np.isfinite(self.values[name])

    def n_points(self, series=None) -> int:
        return int(sum(self.measured(n).sum() for n in (series or self.series)))

    def rows(self, mask) -> "CoolingData":
        """The data at the times selected by the boolean ``mask`` (e.g. a held-out part)."""
        mask = np.asarray(mask, bool)
        return CoolingData(self.t[mask], {k: v[mask] for k, v in self.values.items()},
                           {k: (None if s is None else s[mask]) for k, s in self.sigma.items()},
                           self.source, list(self.comments))


def _fail(path, line, col, name, what):
    where = f"{path}: line {line}"
    if col is not None:
        where += f", column {col} ({name})"
    raise ValueError(f"{where}: {what}")


def read_cooling_csv(path) -> CoolingData:
    """Read a measured cooling curve (format of the module docstring); ValueError naming the
    line and column of anything malformed."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise FileNotFoundError(f"data file {path} does not exist") from None
    except UnicodeDecodeError as err:
        raise ValueError(f"{path}: not a UTF-8 text file ({err.reason} at byte {err.start})") from None
    header, header_line, rows, comments = None, 0, [], []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            comments.append(line.lstrip("#").strip())
            continue
        fields = [f.strip() for f in line.split(",")]
        if header is None:
            header, header_line = fields, number
            _check_header(path, number, header)
            continue
        if len(fields) != len(header):
            _fail(path, number, None, None, f"{len(fields)} fields, but the header (line {header_line}) "
                  f"has {len(header)} columns: {','.join(header)}")
        rows.append((number, fields))
    if header is None:
        raise ValueError(f"{path}: no header line (expected e.g. '{TIME_COLUMN},theta_t_m2_s2')")
    if not rows:
        raise ValueError(f"{path}: no data rows after the header (line {header_line})")
    cols = {name: np.empty(len(rows)) for name in header}
    for i, (number, fields) in enumerate(rows):
        for j, (name, value) in enumerate(zip(header, fields), start=1):
            cols[name][i] = _number(path, number, j, name, value)
    _check_values(path, header, rows, cols)
    values = {k.name: cols[k.column] for k in SERIES.values() if k.column in cols}
    sigma = {k.name: cols.get(k.sigma_column) for k in SERIES.values() if k.column in cols}
    return CoolingData(cols[TIME_COLUMN], values, sigma, str(path), comments)


def _check_header(path, number, header):
    seen = {}
    for j, name in enumerate(header, start=1):
        if name in seen:
            _fail(path, number, j, name, f"duplicate column (also column {seen[name]})")
        seen[name] = j
        if name != TIME_COLUMN and name not in _BY_COLUMN and name not in _SIGMA_COLUMNS:
            valid = [TIME_COLUMN] + [c for k in SERIES.values() for c in (k.column, k.sigma_column)]
            _fail(path, number, j, name, "unknown column; a column name carries its SI unit, valid "
                  f"names: {', '.join(valid)}")
    if TIME_COLUMN not in seen:
        _fail(path, number, None, None, f"no time column {TIME_COLUMN!r} (time in seconds)")
    if not any(k.column in seen for k in SERIES.values()):
        _fail(path, number, None, None, "no measured series: expected at least one of "
              + ", ".join(k.column for k in SERIES.values()))
    for sig, kind in _SIGMA_COLUMNS.items():
        if sig in seen and kind.column not in seen:
            _fail(path, number, seen[sig], sig, f"a sigma column without its series {kind.column!r}")


def _number(path, line, col, name, value):
    if value == "" or value.lower() == "nan":
        if name == TIME_COLUMN:
            _fail(path, line, col, name, "the time is missing")
        return math.nan
    try:
        v = float(value)
    except ValueError:
        _fail(path, line, col, name, f"{value!r} is not a number")
    if not math.isfinite(v):
        _fail(path, line, col, name, f"{value!r} is not finite")
    return v


def _check_values(path, header, rows, cols):
    index = {name: j for j, name in enumerate(header, start=1)}
    lines = [number for number, _ in rows]
    t = cols[TIME_COLUMN]
    j = index[TIME_COLUMN]
    if t[0] < 0:
        _fail(path, lines[0], j, TIME_COLUMN, f"time {float(t[0])!r} s is negative (t = 0 is where theta_t0 holds)")
    for i in np.flatnonzero(np.diff(t) <= 0):
        _fail(path, lines[i + 1], j, TIME_COLUMN,
              f"times must increase strictly: {float(t[i + 1])!r} s after {float(t[i])!r} s (line {lines[i]})")
    for kind in SERIES.values():
        if kind.column not in cols:
            continue
        y = cols[kind.column]
        sig = cols.get(kind.sigma_column)
        jy = index[kind.column]
        unit = f" {kind.unit}" if kind.unit else ""
        for i in range(len(t)):
            if math.isnan(y[i]):
                if sig is not None and not math.isnan(sig[i]):
                    _fail(path, lines[i], index[kind.sigma_column], kind.sigma_column,
                          f"a sigma without a value of {kind.column}")
                continue
            zero_ok = kind.zero_allowed and sig is not None
            if y[i] < 0 or (y[i] == 0 and not zero_ok):
                need = ">= 0 (with a sigma column)" if kind.zero_allowed else "> 0"
                _fail(path, lines[i], jy, kind.column, f"{float(y[i])!r}{unit}: must be {need}")
            if sig is not None:
                js = index[kind.sigma_column]
                if math.isnan(sig[i]):
                    _fail(path, lines[i], js, kind.sigma_column, f"missing: {kind.column} is given on this line")
                if sig[i] <= 0:
                    _fail(path, lines[i], js, kind.sigma_column, f"{float(sig[i])!r}{unit}: a standard deviation must be > 0")
        if not np.isfinite(y).any():
            _fail(path, lines[0], jy, kind.column, "no value in the whole column")


def write_cooling_csv(path, data: CoolingData, comments=()) -> Path:
    """Write ``data`` in the format :func:`read_cooling_csv` reads (atomically; NaN = not measured)."""
    columns = {TIME_COLUMN: data.t}
    for name in data.series:
        kind = SERIES[name]
        columns[kind.column] = data.values[name]
        if data.sigma.get(name) is not None:
            columns[kind.sigma_column] = data.sigma[name]
    return write_csv(path, columns, comments)
