"""Enskog conductivity of inelastic hard disks (2D): the D = 2 form of the Lun/Enskog result."""

from __future__ import annotations

from .base import REGISTRY
from .enskog import EnskogConductivity


@REGISTRY.register("enskog-disks")
class EnskogDiskConductivity(EnskogConductivity):
    """Enskog conductivity of inelastic hard disks (2D), the D = 2 form of the Lun/Enskog result.

    With the module formula at D = 2 (g0 Henderson):
        kappa = k0 sqrt(Theta) [ (A/g0)(1 + (3/4)(1+e) phi g0)(1 + (3/8)(1+e)^2 (2e-1) phi g0)
                                 + (2/pi)(1+e) phi^2 g0 ],
        k0 = (sqrt(pi)/2) rho d,   A = 8 / ((1+e)(19 - 15 e))                      [kg/s]
    Elastic limits: dilute (sqrt(pi)/2) rho d sqrt(Theta) = lambda0 m/k_B with the first-Sonine
    hard-disk lambda0 = (2/d) k_B sqrt(k_B T/(pi m)), m = rho pi d^2/4 (docs/design.md section 4); dense
    kappa0 [1/g0 + 3 phi + (9/4 + 4/pi) phi^2 g0], i.e. with y = 2 phi g0 (b n g0, b = pi d^2/2)
    kappa0 (1/g0)[1 + (3/2) y + (9/16)(1 + 16/(9 pi)) y^2] -- the disk analogue of the 3D
    (1/g0)[1 + (6/5) y + (9/25)(1 + 32/(9 pi)) y^2] with y = 4 phi g0 (Enskog; Gass 1971 for
    disks); equivalently (2/sqrt(pi)) rho d phi^2 g0 sqrt(Theta) [1 + (9 pi/16)(1 + 2/(3 phi g0))^2],
    the elastic form of Jenkins & Richman (1985) for disks.

    e-dependence: the same approximation as Lun et al. in 3D (first Sonine, Maxwellian
    reference state, c* = 0, no 2 zeta* cooling term), so that 2D and 3D runs use one theory;
    at D = 3 the same coefficient formulas give Lun's numbers exactly. Garzo & Dufty (1999)
    keep the 2 zeta* term, which makes kappa grow with inelasticity instead of decreasing
    (in 3D the kinetic factor 32/((1+e)(49-33e)) becomes 32/((1+e)(9+7e)) at c* = 0): that theory is
    the separate law "garzo-dufty-disks" (closures.conductivity.garzo_dufty). kappa_hat > 0 for
    all e in (0, 1] and phi in (0, packing).
    """

    dim = 2
    name = "Enskog disks (D = 2 Lun-type)"
