"""Garzo & Dufty (1999) pressure: p* = 1 + 2^{D-2} (1+e) phi chi, the package's Enskog pressure.

Registered under the Garzo-Dufty names so that the whole transport set selects by one name
(closures.transport); the formula is closures.pressure.enskog's (MFIX ``gt_pde_gd``:
press_star = 1 + 2 (1 + C_E) EP_SM Chi, P_s_v = ROP_sM Theta_m press_star). The pressure has no
kinetic collision frequency, so the modified-Sonine names ("-msa") register the same law.
"""

from __future__ import annotations

from .base import REGISTRY
from .enskog import EnskogPressure


@REGISTRY.register("garzo-dufty")
class GarzoDuftySpheresPressure(EnskogPressure):
    """p = rho phi Theta (1 + 2 (1+e) phi g0) [Pa] (3D), Garzo & Dufty's p*."""

    dim = 3
    name = "Garzo & Dufty (1999)"


@REGISTRY.register("garzo-dufty-disks")
class GarzoDuftyDisksPressure(EnskogPressure):
    """p = rho phi Theta (1 + (1+e) phi g0) [N/m] (2D), Garzo & Dufty's p*."""

    dim = 2
    name = "Garzo & Dufty (1999), disks"


@REGISTRY.register("garzo-dufty-msa")
class GarzoDuftyMsaSpheresPressure(GarzoDuftySpheresPressure):
    """Garzo & Dufty's p* (3D) under the modified-Sonine name (Garzo, Santos & Montanero 2007)."""

    name = "Garzo & Dufty, modified Sonine (Garzo, Santos & Montanero 2007)"


@REGISTRY.register("garzo-dufty-msa-disks")
class GarzoDuftyMsaDisksPressure(GarzoDuftyDisksPressure):
    """Garzo & Dufty's p* (2D) under the modified-Sonine name (Garzo, Santos & Montanero 2007)."""

    name = "Garzo & Dufty, modified Sonine (Garzo, Santos & Montanero 2007), disks"
