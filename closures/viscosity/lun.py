"""Lun, Savage, Jeffrey & Chepurniy (1984) shear and bulk viscosity of inelastic spheres (3D), as MFIX."""

from __future__ import annotations

from .._validate import scalar_in_range
from .base import BULK_REGISTRY, SHEAR_REGISTRY
from .enskog import EnskogBulkViscosity, EnskogShearViscosity

#: MFIX's compiled-in value of Lun's adjustable alpha (model/constant_mod.f: ALPHA = 1.6d0).
MFIX_ALPHA = 1.6


@SHEAR_REGISTRY.register("lun")
class LunShearViscosity(EnskogShearViscosity):
    """Lun et al. (1984) shear viscosity of inelastic spheres (3D), as MFIX's Lun option without gas.

    With eta_e = (1+e)/2, mu = (5/96) rho d sqrt(pi Theta), mu_b = (256/(5 pi)) mu phi^2 g0:
        eta = ((2+alpha)/3) [ (mu/(eta_e (2-eta_e) g0)) (1 + (8/5) eta_e phi g0)
                              (1 + (8/5) eta_e (3 eta_e - 2) phi g0) + (3/5) eta_e mu_b ]     [Pa s]
    MFIX: model/calc_mu_s.f, SUBROUTINE gt_pde_lun (github.com/truongd8593/mfix at 15c6363a), with
    no gas (SWITCH = 0 or RO_G = 0: Mu_star = Mu_s_v) and one solids phase (SUM_EpsGo = phi g0):
    ``Mu_s_v = ((2+ALPHA)/3)*((Mu_star/(Eta*(2-Eta)*G_0))*(1+1.6 Eta SUM_EpsGo)*(1+1.6 Eta
    (3 Eta-2) SUM_EpsGo) + 0.6 Mu_b_v Eta)``. This is the module formula of
    closures.viscosity.enskog at D = 3 times (2+alpha)/3 (tests hold the two equal).

    ``alpha``: MFIX's comment (model/constant_mod.f) says the factor (2+alpha)/3 was eliminated
    in the complete analysis of Lun et al. and "to recover the original theory alpha should be
    set to 1"; MFIX compiles in ALPHA = 1.6 (law ``lun-mfix``, :class:`LunMfixShearViscosity`),
    which multiplies eta by 1.2. The default here is the original theory, alpha = 1, whose
    dilute elastic limit is the Chapman-Enskog (5/96) rho d sqrt(pi Theta) of docs/design.md.
    Limits (tested): e = 1, phi -> 0: (5/96) rho d sqrt(pi Theta); e = 1: the first-Sonine Enskog
    eta0 [1/g0 + (16/5) phi + (64/25)(1 + 12/pi) phi^2 g0].
    """

    dim = 3
    name = "Lun et al. (1984)"

    def __init__(self, particles, e: float, radial=None, alpha: float = 1.0):
        self.alpha = scalar_in_range("alpha (Lun's viscosity factor (2+alpha)/3)", alpha,
                                     -2.0, float("inf"), lo_open=True, hi_open=True)
        self.prefactor = (2.0 + self.alpha) / 3.0
        super().__init__(particles, e, radial)

    def options(self) -> dict:
        return {"alpha": self.alpha}


@SHEAR_REGISTRY.register("lun-mfix")
class LunMfixShearViscosity(LunShearViscosity):
    """:class:`LunShearViscosity` with MFIX's compiled-in alpha = 1.6 ((2+alpha)/3 = 1.2):
    MFIX's Lun shear viscosity to the letter; 1.2 times the Chapman-Enskog value when dilute."""

    def __init__(self, particles, e: float, radial=None):
        super().__init__(particles, e, radial, alpha=MFIX_ALPHA)

    def options(self) -> dict:
        return {}


@BULK_REGISTRY.register("lun")
class LunBulkViscosity(EnskogBulkViscosity):
    """Lun et al. (1984) bulk viscosity of inelastic spheres (3D), as MFIX's Lun option without gas.

        zeta_b = eta_e mu_b = (256/(5 pi)) eta_e phi^2 g0 (5/96) rho d sqrt(pi Theta)
               = (4/(3 sqrt(pi))) (1+e) rho d phi^2 g0 sqrt(Theta)          [Pa s]
    MFIX (gt_pde_lun): ``Mu_b_v = 256 Mu_s_v EP_s SUM_EpsGo/(5 Pi)`` with the dilute
    Mu_s_v = (5/96) sqrt(pi Theta) d rho, and the second viscosity
    ``LAMBDA_S_V = Eta Mu_b_v - (2/3) Mu_s_v``; MFIX's stress 2 mu_s D + lambda_s tr(D) I is
    docs/design.md's tau with zeta_b = lambda_s + (2/3) mu_s = Eta Mu_b_v (independent of alpha).
    e = 1: Enskog's (4/9) n^2 d^4 g0 sqrt(pi m k_B T) = (8/(3 sqrt(pi))) rho d phi^2 g0 sqrt(Theta).
    """

    dim = 3
    name = "Lun et al. (1984)"
