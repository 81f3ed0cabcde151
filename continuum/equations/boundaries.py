"""Walls per axis: normalise a scene's wall declaration into (lower, upper) pairs of wall objects.

Per axis, a wall is given for the lower and upper side. Periodic must be given on both sides.
A wall may be a closures.walls object or the name of a wall without parameters ("periodic",
"adiabatic"); the walls state their own ghost-cell forms and py-pde conditions
(continuum.equations.conduction builds them).
"""

from __future__ import annotations

from closures.walls import REGISTRY, Wall

AXES = "xyz"  # axis names of py-pde's Cartesian grids


def normalise(walls, num_axes):
    """A list of (lower, upper) wall objects, one pair per axis, validated."""
    if isinstance(walls, (Wall, str)):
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
        if pair[0].periodic != pair[1].periodic:
            raise ValueError(f"walls[{ax}]: periodic must be set on both sides of the axis")
        out.append(pair)
    return out


def _as_wall(w, ax):
    if isinstance(w, str):
        if w not in REGISTRY:
            raise ValueError(f"walls[{ax}]: no such boundary {w!r}; valid names: {', '.join(REGISTRY.names())} "
                             "(walls with parameters as closures.walls objects, e.g. ThermalWall(theta_w))")
        try:
            return REGISTRY.create(w)
        except TypeError:
            raise ValueError(f"walls[{ax}]: the wall {w!r} needs parameters; give a closures.walls "
                             "object, e.g. ThermalWall(theta_w) or JohnsonJacksonWall(e_w)") from None
        except ValueError as err:
            raise ValueError(f"walls[{ax}]: {err}") from None
    if not isinstance(w, Wall):
        raise ValueError(f"walls[{ax}]: no such boundary {w!r}; use one of {', '.join(REGISTRY.names())} "
                         "(closures.walls objects or the names of walls without parameters)")
    return w


def periodic_flags(walls):
    return [bool(lo.periodic) for lo, _ in walls]
