"""Output of the FEniCSx backend: the array names, the ParaView series of a solver and meshio cells.

:data:`THETA_T_NAME`, :data:`THETA_R_NAME` and :data:`PHI_NAME` are the names of the fields (the
py-pde side's, here point data). :class:`VTKFrames` writes a
:class:`continuum.backends.fenicsx.conduction.FenicsxConduction`'s state as the series field.pvd +
field_*.vtu (continuum.io.vtk.VTKSeries), from serial runs only; :func:`meshio_cells` turns the VTK
connectivity of ``dolfinx.plot.vtk_mesh`` into meshio cell blocks; :class:`RunState` and
:class:`FrameSeries` are a solver's state and series as the run loop sees them. Importing this
module does not import DOLFINx.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from continuum.backends.fenicsx.conduction import FenicsxConduction

#: Array names of the output, as continuum.equations.conduction_pde.GranularEnergyPDE.frame_fields (here point data).
THETA_T_NAME = "Theta_T_m2_s2"
THETA_R_NAME = "Theta_R_m2_s2"
PHI_NAME = "phi"


class VTKFrames:
    """The ParaView series of a :class:`FenicsxConduction` (continuum.io.vtk.VTKSeries on the
    P1 mesh: point data with the py-pde side's array names, Theta_T_m2_s2 and phi)."""

    def __init__(self, directory, solver: FenicsxConduction, stem="field"):
        from dolfinx import plot

        from continuum.io.vtk import VTKSeries

        if solver.comm.size > 1:
            raise NotImplementedError("the FEniCSx prototype writes its series from serial runs only")
        Path(directory).mkdir(parents=True, exist_ok=True)
        topology, cell_types, x = plot.vtk_mesh(solver.V)
        self.solver = solver
        self.series = VTKSeries.from_mesh(directory, x, meshio_cells(topology, cell_types), stem=stem)

    def write(self, index, t):
        s = self.solver
        data = {THETA_T_NAME: s.theta, PHI_NAME: s.phi_nodes}
        if s.rotating and s.lumped:
            data[THETA_R_NAME] = s.theta_r  # at the P1 nodes (with quadrature points it is not nodal)
        self.series.write_frame(index, t, {}, point_data=data)


class RunState:
    """A solver's state as the run loop (continuum.run.loop.FieldRun) sees it: ``data``, an array
    (the nodal arrays of the conduction level, the conserved state of the hydrodynamic one)."""

    def __init__(self, data):
        self.data = data

    def copy(self):
        return RunState(np.array(self.data, copy=True))


class FrameSeries:
    """A continuum.io.vtk.VTKSeries ``series`` with the interface the run loop's frames use
    (write_frame, entries, stem); ``write(index, t, data)`` writes one frame."""

    def __init__(self, series, write):
        self.series = series
        self.stem = series.stem
        self._write = write

    @property
    def entries(self):
        return self.series.entries

    @entries.setter
    def entries(self, value):
        self.series.entries = value

    def write_frame(self, index, t, data):
        self._write(index, t, data)


_VTK_TO_MESHIO = {3: "line", 5: "triangle", 9: "quad", 10: "tetra", 12: "hexahedron", 21: "line3",
                  22: "triangle6", 24: "tetra10", 28: "quad9", 29: "hexahedron27"}


def meshio_cells(topology, cell_types):
    """meshio cell blocks of dolfinx.plot.vtk_mesh's VTK connectivity ([n, i0, ..., n, ...])."""
    kinds = np.unique(cell_types)
    if kinds.size != 1:
        raise NotImplementedError("mixed cell types")
    vtk = int(kinds[0])
    if vtk not in _VTK_TO_MESHIO:
        raise NotImplementedError(f"VTK cell type {vtk}")
    n = int(topology[0])
    return [(_VTK_TO_MESHIO[vtk], np.asarray(topology, np.int64).reshape(-1, n + 1)[:, 1:])]

