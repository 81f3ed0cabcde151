"""Particle properties: dimension, diameter, density and the moment-of-inertia factor q."""

from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np

from ._validate import positive, scalar_in_range

#: Solid (area) fraction of random close packing, the upper bound of ``phi`` that the
#: closures accept: 0.64 for spheres (3D), 0.82 for disks (2D). The radial distribution
#: functions used here (Carnahan-Starling, Henderson) describe the fluid below these.
PACKING = {2: 0.82, 3: 0.64}

#: q = 4 I / (m d^2) of a uniform solid sphere and of a uniform disk.
Q_SPHERE = 0.4
Q_DISK = 0.5

#: Largest q of a physical body of revolution about its centre: a thin spherical shell
#: (2/3) in 3D, a thin ring (1) in 2D.
Q_MAX = {2: 1.0, 3: 2.0 / 3.0}


@dataclass(frozen=True)
class Particles:
    """Identical particles of diameter ``d`` [m] in ``dim`` = 2 or 3 translational dimensions.

    ``density`` is the rho of docs/design.md section 3 (the one in K, Eq. 21): the material
    density in kg/m^3 in 3D, the mass per unit particle area in kg/m^2 in 2D. Use
    :meth:`monolayer_spheres` for a monolayer of spheres given their material density.
    ``q = 4 I / (m d^2)`` defaults to 0.4 (solid sphere, 3D) or 0.5 (uniform disk, 2D).
    """

    dim: int
    diameter: float
    density: float
    q: float | None = None

    def __post_init__(self):
        if self.dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {self.dim!r}")
        object.__setattr__(self, "diameter", positive("diameter", self.diameter, "m"))
        unit = "kg/m^3" if self.dim == 3 else "kg/m^2 (mass per particle area)"
        object.__setattr__(self, "density", positive("density", self.density, unit))
        q = (Q_SPHERE if self.dim == 3 else Q_DISK) if self.q is None else self.q
        shape = "spheres (3D)" if self.dim == 3 else "disks (2D)"
        q = scalar_in_range(f"q for {shape}", q, 0.0, Q_MAX[self.dim], lo_open=True, hi_open=False)
        object.__setattr__(self, "q", q)

    @classmethod
    def monolayer_spheres(cls, diameter: float, material_density: float) -> "Particles":
        """A monolayer of solid spheres treated as 2D (the experiment of Figs. 8-9).

        The areal density is the sphere's mass over its projected area,
        (pi d^3 rho_s / 6) / (pi d^2 / 4) = 2 rho_s d / 3 [kg/m^2]; q = 0.4.
        """
        d = positive("diameter", diameter, "m")
        rho_s = positive("material_density", material_density, "kg/m^3")
        return cls(dim=2, diameter=d, density=2.0 * rho_s * d / 3.0, q=Q_SPHERE)

    @property
    def n_rot(self) -> int:
        """Rotational degrees of freedom N_r: 1 (spin about the normal) in 2D, 3 in 3D."""
        return 1 if self.dim == 2 else 3

    def energy_density(self, phi, theta_t, theta_r=0.0):
        """Fluctuation kinetic energy per unit volume (3D, J/m^3) or area (2D, J/m^2).

        E = rho phi (N/2 Theta_T + (N_r/2) Theta_R), the E_T + E_R of docs/design.md section 3
        (closures.dissipation: dE_T/dt = Gamma_T); temperatures in m^2/s^2, arrays broadcast.
        """
        return self.density * np.asarray(phi) * (0.5 * self.dim * np.asarray(theta_t)
                                                 + 0.5 * self.n_rot * np.asarray(theta_r))

    @property
    def mass(self) -> float:
        """The mass of one grain [kg]: density pi d^3/6 in 3D, the areal density times pi d^2/4 in 2D."""
        d = self.diameter
        return self.density * (math.pi * d ** 3 / 6.0 if self.dim == 3 else math.pi * d ** 2 / 4.0)

    @property
    def packing(self) -> float:
        """Upper bound of the solid (area) fraction accepted, see :data:`PACKING`."""
        return PACKING[self.dim]
