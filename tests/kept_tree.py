"""A folder built once for the content it is built from, and kept between test runs.

The how-to tests (test_adding_a_closure, test_adding_a_solver) run a copy of the package with a
page's new files in it. Numba's on-disk cache is keyed on each source file's path and
modification time, so a copy in a new temporary folder compiles every kernel it runs from
scratch on every run. A copy at a path named
by a hash of everything it is made from, left in place after the run, keeps its paths and times:
the next run with the same sources reuses its compiled code, and any edit of those sources (or
of the test) gives a new folder and a clean compile, exactly as ``closures._compile`` does for
the package itself.

The folders live beside the package's numba cache (``closures._compile._cache_root()``'s parent,
``test-trees/``); the newest :data:`KEEP` per name are kept.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
import time
from pathlib import Path

#: Folders kept per name (source states); older ones are deleted when a new one is built.
KEEP = 3


def _root() -> Path:
    from closures import _compile

    return _compile._cache_root().parent / "test-trees"


def _digest(inputs) -> str:
    """SHA-256 over every file under ``inputs`` (files or folders; relative path and bytes)."""
    import numba

    h = hashlib.sha256(f"numba {numba.__version__} python {sys.version}".encode())
    for base in map(Path, inputs):
        files = sorted(p for p in base.rglob("*") if p.is_file() and "__pycache__" not in p.parts) \
            if base.is_dir() else [base]
        for p in files:
            h.update(str(p.relative_to(base.parent)).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def kept_tree(name, inputs, build) -> Path:
    """The folder ``<root>/<name>-<hash of inputs>``, made by ``build(folder)`` if it is not there.

    ``build`` writes the tree into an empty staging folder, which is renamed into place only when
    it returns (a failed build leaves nothing behind; two processes building at once both end
    with the one folder). The folder is not to be written to afterwards: a run writes its outputs
    elsewhere, so the tree's sources keep their modification times.
    """
    root = _root()
    root.mkdir(parents=True, exist_ok=True)
    final = root / f"{name}-{_digest(inputs)}"
    if (final / ".complete").exists():
        os.utime(final)
        return final
    stage = root / f".{final.name}.{os.getpid()}"
    shutil.rmtree(stage, ignore_errors=True)
    stage.mkdir()
    try:
        build(stage)
        (stage / ".complete").write_text("")
        os.rename(stage, final)
    except OSError:
        if not (final / ".complete").exists():
            raise
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    old = sorted((d for d in root.glob(f"{name}-*") if d != final), key=lambda d: d.stat().st_mtime)
    for d in old[:max(0, len(old) - (KEEP - 1))]:
        if time.time() - d.stat().st_mtime > 3600:  # another run may still be using it
            shutil.rmtree(d, ignore_errors=True)
    return final
