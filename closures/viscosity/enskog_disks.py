"""Enskog shear and bulk viscosity of inelastic hard disks (2D): the D = 2 form of the Lun/Enskog result."""

from __future__ import annotations

from .base import BULK_REGISTRY, SHEAR_REGISTRY
from .enskog import EnskogBulkViscosity, EnskogShearViscosity


@SHEAR_REGISTRY.register("enskog-disks")
class EnskogDiskShearViscosity(EnskogShearViscosity):
    """Enskog shear viscosity of inelastic hard disks (2D). With the D = 2 coefficients of
    closures.viscosity.enskog (g0 Henderson by default):

        eta = eta0 [ (8/((1+e)(7-3e) g0)) (1 + (1+e)/2 phi g0)(1 + (1+e)(3e-1)/4 phi g0)
                     + (4/pi)(1+e) phi^2 g0 ],     eta0 = (sqrt(pi)/8) rho d sqrt(Theta)   [kg/s]

    eta0 is the dilute first-Sonine Chapman-Enskog hard-disk viscosity (1/(2d)) sqrt(m k_B T/pi)
    for Theta = k_B T/m and m = rho pi d^2/4 (rho the mass per particle area). e = 1: Gass's (1971)
    Enskog disks eta0 [1/g0 + 2 phi + (1 + 8/pi) phi^2 g0], the elastic form of Jenkins & Richman
    (1985) for smooth disks (papers not available here: checked, not quoted).

    What exactly is implemented, and how it was verified: the D = 2 evaluation of Lun et al.'s
    approximation (first Sonine polynomial, Maxwellian reference state, no zeta*/2 cooling term
    in the kinetic collision frequency), so that 2D and 3D runs use one theory and its D = 3
    evaluation is Lun/MFIX exactly. tests/test_transport_literature.py computes every
    coefficient from the collision rule v1' = v1 - (1+e)/2 (s.g) s by quadrature of the Enskog
    collision integrals (control: D = 3 gives Lun) and recovers these D = 2 values. Including
    the cooling term would replace 8/((1+e)(7-3e)) by 1/(nu_eta* - zeta*/2) (Garzo & Dufty
    1999 structure): the separate law "garzo-dufty-disks" (closures.viscosity.garzo_dufty).
    """

    dim = 2
    name = "Enskog disks (D = 2 Lun-type)"


@BULK_REGISTRY.register("enskog-disks")
class EnskogDiskBulkViscosity(EnskogBulkViscosity):
    """Enskog bulk viscosity of inelastic hard disks (2D):

        zeta_b = (8/pi)(1+e) phi^2 g0 eta0 = (1/sqrt(pi)) (1+e) rho d phi^2 g0 sqrt(Theta)   [kg/s]

    e = 1: Gass's (1971) (16/pi) phi^2 g0 eta0, i.e. (1/2) n^2 d^3 g0 sqrt(pi m k_B T). The (1+e)/2
    of the inelastic collisional transfer is checked by quadrature (tests/test_transport_literature.py).
    """

    dim = 2
    name = "Enskog disks"
