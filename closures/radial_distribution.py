"""Radial distribution function at contact, g0(phi)."""

from __future__ import annotations

import numpy as np

from .particles import PACKING


def check_phi(phi, dim: int) -> np.ndarray:
    """Validate a solid (area) fraction: finite, 0 < phi < packing (see ``PACKING``)."""
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    arr = np.asarray(phi, dtype=float)
    pmax = PACKING[dim]
    what = "volume fraction" if dim == 3 else "area fraction"
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0) or np.any(arr >= pmax):
        raise ValueError(f"phi ({what}) must lie in (0, {pmax}) for dim={dim}, got {phi!r}")
    return arr


def g0_formula(phi, dim):
    """g0 without checks (numpy arrays or numba scalars).

    3D: Carnahan-Starling (2 - phi) / (2 (1 - phi)^3); 2D: Henderson
    (1 - 7 phi/16) / (1 - phi)^2 (paper, after Eq. 14).
    """
    if dim == 3:
        return (2.0 - phi) / (2.0 * (1.0 - phi) ** 3)
    return (1.0 - 7.0 * phi / 16.0) / (1.0 - phi) ** 2


def radial_distribution(phi, dim: int):
    """g0(phi) at contact (dimensionless): Carnahan-Starling (3D) or Henderson (2D).

    ``phi`` is the volume fraction (3D) or area fraction (2D), scalar or array, in
    (0, packing). Returns a float for a scalar input.
    """
    arr = check_phi(phi, dim)
    g = g0_formula(arr, dim)
    return float(g) if np.ndim(g) == 0 else g
