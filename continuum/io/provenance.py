"""Provenance of a run: the package version, the git commit and the versions of the libraries
(written into every params.json). No physics, no numerics."""

from __future__ import annotations

import importlib.metadata
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

PACKAGE = "granular-cooling"
REPO_ROOT = Path(__file__).resolve().parent.parent


def package_version() -> str:
    """Installed version of the package, else the version in pyproject.toml, else 'unknown'."""
    try:
        return importlib.metadata.version(PACKAGE)
    except importlib.metadata.PackageNotFoundError:
        pass
    try:
        import tomllib

        with open(REPO_ROOT / "pyproject.toml", "rb") as fh:
            return tomllib.load(fh)["project"]["version"] + " (source tree)"
    except Exception:  # noqa: BLE001 - provenance must never break a run
        return "unknown"


def _git_commit() -> str | None:
    try:
        out = subprocess.run(
            ["git", "-C", str(REPO_ROOT), "rev-parse", "HEAD"],
            capture_output=True, text=True, timeout=5, check=False,
        )
        return out.stdout.strip() or None if out.returncode == 0 else None
    except Exception:  # noqa: BLE001
        return None


def versions() -> dict[str, Any]:
    import matplotlib
    import scipy

    return {
        PACKAGE: package_version(),
        "git_commit": _git_commit(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "matplotlib": matplotlib.__version__,
    } | ({"py-pde": sys.modules["pde"].__version__} if "pde" in sys.modules else {})
