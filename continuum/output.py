"""Output directories and atomic writers for CSV, JSON and figures.

Numerics/IO only: nothing here knows any physics.

Every writer writes to a temporary file in the destination directory and then
moves it into place with :func:`os.replace`, which is atomic on POSIX and
Windows when source and destination are on the same file system.  A crash or
an exception part-way through therefore never leaves a half-written file
under the final name, and the temporary file is removed on failure.

CSV layout written by :func:`write_csv` (and read back by :func:`read_csv`)::

    # provenance comment 1
    # provenance comment 2
    t_s,theta_t_m2_s2
    0.0,0.0025
    0.01,0.0024318...

Units belong in the column names (``t_s``, ``theta_t_m2_s2``).  Floats are
written with :func:`repr`, the shortest string that round-trips exactly, so
values read back are bit-identical to the values written.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = [
    "prepare_output_dir",
    "write_csv",
    "read_csv",
    "write_json",
    "save_figure",
    "atomic_write",
]


def prepare_output_dir(path: str | os.PathLike, force: bool = False) -> Path:
    """Create the output directory ``path`` and return it as an absolute Path.

    A missing directory (and its parents) is created.  An existing empty
    directory is accepted.  An existing non-empty directory is refused with
    :class:`FileExistsError` unless ``force`` is true, in which case files in it
    are overwritten as they are written (nothing is deleted).  A path that
    exists but is not a directory is always refused.
    """
    p = Path(path).expanduser().absolute()
    if p.exists():
        if not p.is_dir():
            raise FileExistsError(
                f"output path {str(p)!r} exists and is not a directory; "
                "choose another --output"
            )
        if not force and any(p.iterdir()):
            raise FileExistsError(
                f"output directory {str(p)!r} already exists and is not empty; "
                "pass --force to overwrite its files or choose another --output"
            )
    p.mkdir(parents=True, exist_ok=True)
    return p


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike, write: Callable[[IO], Any], binary: bool = False) -> Path:
    """Call ``write(fileobj)`` on a temporary file next to ``path``, then move it into place.

    The temporary file lives in the same directory (so :func:`os.replace` is an
    atomic rename), is flushed and fsynced before the rename, gets the usual
    permissions (0666 minus the umask, not mkstemp's 0600), and is removed if
    ``write`` raises.  Returns the final path.
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        mode = "wb" if binary else "w"
        kwargs = {} if binary else {"encoding": "utf-8", "newline": "\n"}
        with os.fdopen(fd, mode, **kwargs) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp_name, 0o666 & ~_current_umask())
        os.replace(tmp_name, path)
    except BaseException:
        try:
            os.unlink(tmp_name)
        except FileNotFoundError:
            pass
        raise
    return path


def _format_column(name: str, values: np.ndarray) -> list[str]:
    if values.dtype.kind == "f":
        return [repr(float(v)) for v in values]
    if values.dtype.kind in "iub":
        return [str(int(v)) for v in values]
    out = [str(v) for v in values]
    for s in out:
        if any(c in s for c in ",\n\r\""):
            raise ValueError(f"column {name!r}: value {s!r} contains a comma, quote or newline")
    return out


def write_csv(
    path: str | os.PathLike,
    columns: Mapping[str, Any],
    comments: Iterable[str] = (),
) -> Path:
    """Write equally long 1-D columns to a CSV file, atomically.

    ``columns`` maps a column name (with its units, e.g. ``"t_s"``) to an
    array-like.  ``comments`` are written first, each line prefixed with
    ``"# "`` (multi-line strings become several comment lines).  Floats are
    written with full (round-trip) precision; non-finite floats as
    ``nan``/``inf``/``-inf``.
    """
    if not columns:
        raise ValueError("write_csv needs at least one column")
    names = list(columns)
    for name in names:
        if not name or any(c in name for c in ",\n\r\"#"):
            raise ValueError(f"invalid column name {name!r}")
    arrays = [np.asarray(columns[n]) for n in names]
    for n, a in zip(names, arrays):
        if a.ndim != 1:
            raise ValueError(f"column {n!r} is not one-dimensional (shape {a.shape})")
    lengths = {len(a) for a in arrays}
    if len(lengths) != 1:
        raise ValueError(
            "columns differ in length: " + ", ".join(f"{n}={len(a)}" for n, a in zip(names, arrays))
        )
    formatted = [_format_column(n, a) for n, a in zip(names, arrays)]
    comment_lines = [line for c in comments for line in str(c).splitlines() or [""]]

    def _write(fh):
        for line in comment_lines:
            fh.write(f"# {line}\n" if line else "#\n")
        fh.write(",".join(names) + "\n")
        for row in zip(*formatted):
            fh.write(",".join(row) + "\n")

    return atomic_write(path, _write)


def read_csv(path: str | os.PathLike) -> tuple[dict[str, np.ndarray], list[str]]:
    """Read a CSV written by :func:`write_csv`.

    Returns ``(columns, comments)``: a dict of float arrays keyed by column name
    (in file order) and the comment lines without their ``"# "`` prefix.
    Columns that are not numeric are returned as arrays of strings.
    """
    comments: list[str] = []
    header: list[str] | None = None
    rows: list[list[str]] = []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            line = line.rstrip("\r\n")
            if header is None and line.startswith("#"):
                comments.append(line[2:] if line.startswith("# ") else line[1:])
                continue
            if header is None:
                header = line.split(",")
                continue
            if line:
                rows.append(line.split(","))
    if header is None:
        raise ValueError(f"{path}: no header line")
    cols: dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        raw = [r[j] for r in rows]
        try:
            cols[name] = np.array([float(v) for v in raw], dtype=float)
        except ValueError:
            cols[name] = np.array(raw, dtype=str)
    return cols, comments


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.asdict(obj)
    if isinstance(obj, (set, frozenset)):
        return sorted(obj)
    raise TypeError(f"object of type {type(obj).__name__} is not JSON serialisable")


def _check_finite(obj: Any, where: str = "$") -> None:
    if isinstance(obj, float) and not math.isfinite(obj):
        raise ValueError(f"non-finite float {obj!r} at {where}; JSON cannot represent it")
    if isinstance(obj, Mapping):
        for k, v in obj.items():
            _check_finite(v, f"{where}.{k}")
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _check_finite(v, f"{where}[{i}]")


def write_json(path: str | os.PathLike, obj: Any) -> Path:
    """Write ``obj`` as indented JSON, atomically.

    numpy scalars and arrays, paths, sets and dataclass instances are
    converted.  NaN and infinity are refused (they are not valid JSON).
    """
    text = json.dumps(obj, indent=2, default=_json_default, allow_nan=True)
    _check_finite(json.loads(text))
    return atomic_write(path, lambda fh: fh.write(text + "\n"))


def save_figure(fig, path: str | os.PathLike, dpi: int = 150, **savefig_kwargs) -> Path:
    """Save a matplotlib figure atomically; the format comes from the file suffix."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    return atomic_write(
        path, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi, **savefig_kwargs), binary=True
    )
