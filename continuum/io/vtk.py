"""VTK time series for ParaView: one ``.vtu`` file per frame through meshio, and a ``.pvd`` index.

The grid's cells become quads (2D), hexahedra (3D) or lines (1D) of an unstructured grid,
with cell data named with their units (``Theta_T_m2_s2``). The ``.pvd`` collection lists
every frame with its time, so ParaView opens the whole series at once. All files are
written atomically (temporary file, then rename), with the usual mode (0666 minus the umask).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from continuum.io.files import atomic_write, default_file_mode


def grid_mesh(grid):
    """(points, cells) of a py-pde Cartesian grid as an unstructured mesh, in metres."""
    edges = [np.linspace(lo, hi, n + 1) for (lo, hi), n in zip(grid.axes_bounds, grid.shape)]
    n_axes = len(edges)
    nodes = np.stack(np.meshgrid(*edges, indexing="ij"), axis=-1).reshape(-1, n_axes)
    points = np.zeros((nodes.shape[0], 3))
    points[:, :n_axes] = nodes
    shape_nodes = tuple(n + 1 for n in grid.shape)
    idx = np.arange(points.shape[0]).reshape(shape_nodes)
    if n_axes == 1:
        cells = [("line", np.stack([idx[:-1], idx[1:]], axis=-1))]
    elif n_axes == 2:
        quad = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], axis=-1)
        cells = [("quad", quad.reshape(-1, 4))]
    else:
        c = [idx[:-1, :-1, :-1], idx[1:, :-1, :-1], idx[1:, 1:, :-1], idx[:-1, 1:, :-1],
             idx[:-1, :-1, 1:], idx[1:, :-1, 1:], idx[1:, 1:, 1:], idx[:-1, 1:, 1:]]
        cells = [("hexahedron", np.stack(c, axis=-1).reshape(-1, 8))]
    return points, cells


class VTKSeries:
    """Writes ``<stem>_<k>.vtu`` frames and keeps ``<stem>.pvd`` up to date after each frame."""

    def __init__(self, directory, grid, stem="field"):
        self.directory = Path(directory)
        self.stem = stem
        self.points, self.cells = grid_mesh(grid) if grid is not None else (None, None)
        self.entries: list[tuple[float, str]] = []

    @classmethod
    def from_mesh(cls, directory, points, cells, stem="field"):
        """A series on an unstructured mesh: ``points`` (n, 3) [m] and meshio cell blocks
        (the FEniCSx backend, continuum.backends.fenicsx)."""
        series = cls(directory, None, stem)
        series.points, series.cells = np.asarray(points, float), cells
        return series

    def write_frame(self, index: int, t: float, cell_data: dict[str, np.ndarray], point_data=None):
        """Write frame ``index`` at time ``t`` [s]; arrays of the grid's shape (C order), or vectors
        of shape (3, *grid shape) (written as 3-component cell vectors); ``point_data``: arrays over
        the points (an unstructured mesh's nodal fields)."""
        name = f"{self.stem}_{index:05d}.vtu"
        ncells = len(self.cells[0][1])
        data = {}
        for k, v in cell_data.items():
            v = np.asarray(v, dtype=float)
            if v.size == 3 * ncells and v.shape[0] == 3:
                data[k] = [np.ascontiguousarray(v.reshape(3, -1).T)]
            else:
                data[k] = [np.ascontiguousarray(v).reshape(-1)]
        points = {k: np.ascontiguousarray(np.asarray(v, float)).reshape(-1) for k, v in (point_data or {}).items()}
        mesh = meshio.Mesh(self.points, self.cells, cell_data=data, point_data=points)
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=self.directory)
        os.close(fd)
        try:
            meshio.write(tmp, mesh, file_format="vtu")
            os.chmod(tmp, default_file_mode())  # mkstemp made it 0600; a frame is a file like any other
            os.replace(tmp, self.directory / name)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        self.entries = [e for e in self.entries if e[1] != name] + [(float(t), name)]
        self.write_index()

    def write_index(self):
        lines = ['<?xml version="1.0"?>',
                 '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                 "  <Collection>"]
        for t, name in sorted(self.entries):
            lines.append(f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(name)}/>')
        lines += ["  </Collection>", "</VTKFile>", ""]
        atomic_write(self.directory / f"{self.stem}.pvd", lambda fh: fh.write("\n".join(lines)))
