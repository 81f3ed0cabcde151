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

import contextlib
import dataclasses
import json
import math
import os
import re
import shutil
import tempfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = [
    "OutputError",
    "prepare_output_dir",
    "output_folder",
    "remove_files",
    "remove_orphan_temporaries",
    "write_csv",
    "read_csv",
    "write_json",
    "save_figure",
    "atomic_write",
]


class OutputError(ValueError):
    """An output folder that cannot be used (not creatable, not writable, not a folder): a usage
    error, reported as one line."""


def _os_reason(err: OSError) -> str:
    return err.strerror or str(err)


def _check_writable(p: Path) -> None:
    """Create and remove a probe file in the folder ``p`` (os.access is no proof: root, read-only
    file systems, ACLs)."""
    try:
        before = p.stat()
        fd, probe = tempfile.mkstemp(prefix=".write-probe.", suffix=".tmp", dir=p)
        os.close(fd)
        os.unlink(probe)
        try:  # the probe leaves no trace, not even the folder's modification time
            os.utime(p, ns=(before.st_atime_ns, before.st_mtime_ns))
        except OSError:
            pass
    except OSError as err:
        raise OutputError(f"output folder {str(p)!r} is not writable ({_os_reason(err)}); "
                          "choose another --output") from None


def _check_target(p: Path, force: bool, resume: bool) -> None:
    if p.exists() or p.is_symlink():
        if not p.is_dir():
            raise FileExistsError(f"output path {str(p)!r} exists and is not a directory; choose another --output")
        if not resume and not force and any(p.iterdir()):
            raise FileExistsError(
                f"output directory {str(p)!r} already exists and is not empty; "
                "pass --force to overwrite its files or choose another --output")
    elif resume:
        raise FileNotFoundError(f"--resume: output folder {str(p)!r} does not exist (nothing to resume)")
    else:
        # the nearest existing ancestor must be a folder (not a file, not missing)
        parent = p.parent
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if not parent.is_dir():
            raise OutputError(f"cannot create output folder {str(p)!r}: {str(parent)!r} is not a folder; "
                              "choose another --output")


def _make_folder(p: Path) -> Path | None:
    """mkdir -p ``p``; returns the top-most folder this call created (None if it existed)."""
    missing = []
    q = p
    while not q.exists():
        missing.append(q)
        if q == q.parent:
            break
        q = q.parent
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        for d in missing:  # remove whatever part of the chain was made
            try:
                d.rmdir()
            except OSError:
                pass
        raise OutputError(f"cannot create output folder {str(p)!r} ({_os_reason(err)}); "
                          "choose another --output") from None
    return missing[-1] if missing else None


def prepare_output_dir(path: str | os.PathLike, force: bool = False) -> Path:
    """Create the output directory ``path`` and return it as an absolute Path.

    A missing directory (and its parents) is created.  An existing empty
    directory is accepted.  An existing non-empty directory is refused with
    :class:`FileExistsError` unless ``force`` is true, in which case files in it
    are overwritten as they are written (nothing is deleted).  A path that
    exists but is not a directory, a folder that cannot be created or is not
    writable is refused with :class:`OutputError` (a ValueError: one line, no
    traceback on the command line). See :func:`output_folder` for the variant that
    removes a folder it created when the run fails.
    """
    p = _absolute(path)
    _check_target(p, force, resume=False)
    created = _make_folder(p)
    try:
        _check_writable(p)
    except OutputError:
        _remove_created(created)
        raise
    return p


def _absolute(path) -> Path:
    text = os.fspath(path)
    if not str(text).strip():
        raise OutputError("the output folder must be a path, got an empty string (--output '')")
    return Path(text).expanduser().absolute()


def _remove_created(created: Path | None) -> None:
    if created is not None:
        shutil.rmtree(created, ignore_errors=True)


@contextlib.contextmanager
def output_folder(path, *, force=False, resume=False, keep_on=(), keep_if=None):
    """Context manager: the checked, writable output folder ``path`` (absolute Path).

    Refused (before anything is created): a path that is not a folder; a non-empty folder
    without ``force`` or ``resume``; with ``resume`` a missing folder; a folder that cannot be
    created or written. A folder this call created is removed again if the block raises (no
    empty or half-written folder of a failed run stays behind), unless the exception is one of
    ``keep_on`` (e.g. an interrupted run, which ``--resume`` continues) or the folder holds the
    file ``keep_if`` (e.g. a checkpoint: the frames before a failure are kept).
    """
    p = _absolute(path)
    _check_target(p, force, resume)
    created = _make_folder(p)
    try:
        _check_writable(p)
        yield p
    except BaseException as exc:
        keep = isinstance(exc, tuple(keep_on)) or (keep_if is not None and (p / keep_if).exists())
        if not keep:
            _remove_created(created)
        raise


#: the temporary files of atomic_write and the VTK writer: ".<name>.<8 random chars>.tmp"
_TEMPORARY = re.compile(r"^\..+\.[A-Za-z0-9_]{8}\.tmp$")


def remove_orphan_temporaries(folder) -> list[str]:
    """Remove the temporary files a killed writer left in ``folder`` (``.<name>.XXXXXXXX.tmp``);
    returns their names."""
    removed = []
    for f in sorted(Path(folder).iterdir()):
        if f.is_file() and _TEMPORARY.match(f.name):
            try:
                f.unlink()
                removed.append(f.name)
            except FileNotFoundError:
                pass
    return removed


def remove_files(folder, names=(), patterns=()) -> list[str]:
    """Remove the files of ``folder`` named in ``names`` or matching one of the regular expressions
    ``patterns`` (full match), and orphan temporaries; returns the names removed (sorted)."""
    regex = [re.compile(p) for p in patterns]
    removed = []
    for f in sorted(Path(folder).iterdir()):
        if f.is_file() and (f.name in names or any(r.fullmatch(f.name) for r in regex)):
            f.unlink()
            removed.append(f.name)
    return sorted(removed + remove_orphan_temporaries(folder))


def default_file_mode() -> int:
    """0666 minus the umask: the mode of a file written with open() (mkstemp gives 0600)."""
    return 0o666 & ~_current_umask()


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
        os.chmod(tmp_name, default_file_mode())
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
