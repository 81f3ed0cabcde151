"""Map the declarative walls of :mod:`closures.walls` to py-pde boundary conditions.

Per axis, a wall is given for the lower and upper side. Periodic must be given on both
sides. The Johnson-Jackson wall becomes py-pde's Robin condition dTheta/dn + C Theta = 0
(the closure supplies C, see ``JohnsonJacksonWall.robin_coefficient``).
"""

from __future__ import annotations

import numpy as np

from closures.walls import AdiabaticWall, JohnsonJacksonWall, PeriodicBoundary, ThermalWall

WALL_TYPES = (PeriodicBoundary, AdiabaticWall, ThermalWall, JohnsonJacksonWall)
AXES = "xyz"  # axis names of py-pde's Cartesian grids
WALL_NAMES = {"periodic": PeriodicBoundary, "adiabatic": AdiabaticWall}


def normalise(walls, num_axes):
    """A list of (lower, upper) wall objects, one pair per axis, validated."""
    if isinstance(walls, WALL_TYPES) or isinstance(walls, str):
        walls = [walls] * num_axes
    walls = list(walls)
    if len(walls) != num_axes:
        raise ValueError(f"walls: need one entry per axis ({num_axes}), got {len(walls)}")
    out = []
    for ax, w in enumerate(walls):
        pair = tuple(w) if isinstance(w, (tuple, list)) else (w, w)
        if len(pair) != 2:
            raise ValueError(f"walls[{ax}]: give one wall or a (lower, upper) pair")
        pair = tuple(_as_wall(x, ax) for x in pair)
        if (isinstance(pair[0], PeriodicBoundary)) != (isinstance(pair[1], PeriodicBoundary)):
            raise ValueError(f"walls[{ax}]: periodic must be set on both sides of the axis")
        out.append(pair)
    return out


def _as_wall(w, ax):
    if isinstance(w, str):
        if w not in WALL_NAMES:
            raise ValueError(f"walls[{ax}]: no such boundary {w!r}; use one of "
                             f"{sorted(WALL_NAMES)}, ThermalWall(theta_w) or JohnsonJacksonWall(e_w)")
        return WALL_NAMES[w]()
    if not isinstance(w, WALL_TYPES):
        raise ValueError(f"walls[{ax}]: no such boundary {w!r}; use PeriodicBoundary, AdiabaticWall, "
                         "ThermalWall(theta_w) or JohnsonJacksonWall(e_w)")
    return w


def periodic_flags(walls):
    return [isinstance(lo, PeriodicBoundary) for lo, _ in walls]


def to_py_pde(walls, particles, phi, kappa_hat):
    """py-pde boundary conditions for Theta_T.

    ``phi`` and ``kappa_hat`` are cell arrays of the grid's shape; a Johnson-Jackson wall
    takes them from the cells next to the wall (one Robin coefficient per boundary cell).
    """
    phi = np.asarray(phi, float)
    kappa_hat = np.asarray(kappa_hat, float)
    bcs = {}
    for ax, (lo, hi) in enumerate(walls):
        name = AXES[ax]
        if isinstance(lo, PeriodicBoundary):
            bcs[name] = "periodic"
            continue
        bcs[name + "-"] = _side(lo, ax, 0, particles, phi, kappa_hat)
        bcs[name + "+"] = _side(hi, ax, -1, particles, phi, kappa_hat)
    return bcs


def _side(wall, ax, index, particles, phi, kappa_hat):
    if isinstance(wall, AdiabaticWall):
        return {"derivative": 0.0}
    if isinstance(wall, ThermalWall):
        return {"value": wall.theta_w}
    # Johnson-Jackson: Robin coefficient from the boundary cells
    phi_w = np.take(phi, index, axis=ax)
    kh_w = np.take(kappa_hat, index, axis=ax)
    c = wall.robin_coefficient(particles, phi_w, kh_w)
    c = np.asarray(c, float)
    value = float(c.flat[0]) if np.allclose(c, c.flat[0], rtol=1e-14, atol=0) else c
    return {"type": "mixed", "value": value, "const": 0.0}
