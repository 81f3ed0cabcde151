"""Granular conductivity kappa of the heat flux q = -kappa grad Theta (docs/design.md section 4).

Every conductivity here factorises as kappa = kappa_hat(phi, e) sqrt(Theta), Theta the
translational temperature per degree of freedom [m^2/s^2]; kappa is in kg/(m s) in 3D and
kg/s in 2D, so kappa_hat is in kg/m^2 (3D) or kg/m (2D). rho is the material density
(3D, kg/m^3) or the mass per particle area (2D, kg/m^2), d the diameter [m].

Common D-dimensional structure (D = 2, 3; alpha = e, eta = (1 + e)/2, g0 = g0(phi)):

    kappa_hat = k0 [ (A(e)/g0) (1 + b1 phi g0) (1 + b2 phi g0) + c phi^2 g0 ]
    k0 = kappa0/sqrt(Theta):   (75/384) sqrt(pi) rho d  (3D),   (sqrt(pi)/2) rho d  (2D)
    A(e) = 16 (D-1) / ((1+e) [8 (D-1) + 3 (D+8) (1-e)])
    b1 = 3 2^{D-2} (1+e)/(D+2),   b2 = 3 2^{D-3} (1+e)^2 (2e-1)/(D+2)
    c  = 2^{2D+1} (D-1) (1+e) / ((D+2)^2 pi)

kappa0 is the first-Sonine Chapman-Enskog conductivity of dilute elastic hard spheres/disks
written for grad Theta (Theta = k_B T/m, so kappa0 = (m/k_B) lambda0 = D (D+2)/(2 (D-1)) eta0,
eta0 the dilute viscosity):
3D (75/64)(m/d^2) sqrt(Theta/pi) with m = rho pi d^3/6, i.e. (75/384) sqrt(pi) rho d sqrt(Theta);
2D (2/d) m sqrt(Theta/pi) with m = rho pi d^2/4, i.e. (sqrt(pi)/2) rho d sqrt(Theta).

At D = 3 these coefficients are exactly Lun et al. (1984) as coded in MFIX ``gt_pde_lun``
(no gas): A = 8/(eta (41 - 33 eta)), b1 = (12/5) eta, b2 = (12/5) eta^2 (4 eta - 3),
c = (512/(25 pi)) eta. They are also the Garzo & Dufty (1999) first-Sonine Enskog result with
the Sonine cumulant c* set to 0 and without the cooling term 2 zeta* in the kinetic
collision frequency: A = ((D-1)/D) / nu_kappa* with
nu_kappa* = ((1+e)/D) [(D-1)/2 + (3/16)(D+8)(1-e)], which at D = 3 is Lun's
8/(eta (41 - 33 eta)). Verified: the D = 3 numbers against MFIX's ``gt_pde_lun`` and
``GD_1999`` code (bc_theta.f), and the D = 2 elastic limits (dilute Chapman-Enskog, dense
Enskog/Jenkins-Richman form). The D = 2 inelastic coefficients A, b1, b2, c are verified
independently of these formulas: tests/test_conductivity_literature.py evaluates the Enskog
collision integrals of inelastic hard disks by quadrature from the collision rule, in the same
approximation (first Sonine, Maxwellian reference, no 2 zeta term), and recovers them to 1e-13
(the same code gives Lun's D = 3 coefficients). That approximation is a choice (Lun's, MFIX's):
with the cooling term the first-Sonine Garzo-Dufty kinetic factor at D = 2 is 8/((1+e)(3+e))
instead of 8/((1+e)(19-15e)), so kappa would be larger for e < 1 (dilute: +41 % at e = 0.9,
x3.3 at e = 0.5; the test holds that difference to the closed form). The papers' own text was
not available; see :class:`EnskogDiskConductivity`.

Restitution: these closures take e explicitly. Model I puts its e_eff in place of e
(docs/design.md section 4); with a velocity-dependent e, e_eff depends on Theta, so the field solver
either passes the high-temperature e_eff (:meth:`from_model` without ``theta_t``) or builds
one conductivity per cell/value with :meth:`with_restitution`.

The family's contract (:mod:`closures.conductivity.base`): a conductivity closure derives from
:class:`Conductivity`, registers by name in :data:`REGISTRY`, returns its kernel record from
``kernel_args()`` and registers a compiled ``kappa_hat(phi, args)`` for it; solvers call the
generic :func:`conductivity_hat`. Every closure here has kappa proportional to sqrt(Theta)
(``theta_power = 0.5``), so the heat flux is the gradient of the flux potential
psi = (2/3) Theta^{3/2} (:func:`flux_potential`), which the field solvers discretise.
"""

from .base import (REGISTRY, Conductivity, NoDensityHeatArgs, conductivity_hat, density_heat_hat,
                   density_heat_present, flux_potential, flux_potential_and_root, register_density_heat)
from .enskog import (DILUTE_PREFACTOR, EnskogConductivityArgs, enskog_coefficients,
                     kappa_hat_kernel, kappa_kernel)
from .lun import LunConductivity
from .enskog_disks import EnskogDiskConductivity
from .garzo_dufty import (GarzoDuftyConductivity, GarzoDuftyDisksConductivity,
                          GarzoDuftySpheresConductivity)
from .select import conductivity_for, conductivity_for_model, default_conductivity_name

__all__ = ["REGISTRY", "Conductivity", "LunConductivity", "EnskogDiskConductivity",
           "conductivity_hat", "density_heat_hat", "density_heat_present", "NoDensityHeatArgs",
           "register_density_heat", "flux_potential", "flux_potential_and_root", "DILUTE_PREFACTOR", "EnskogConductivityArgs",
           "enskog_coefficients", "kappa_hat_kernel", "kappa_kernel", "conductivity_for",
           "conductivity_for_model", "default_conductivity_name", "GarzoDuftyConductivity",
           "GarzoDuftySpheresConductivity", "GarzoDuftyDisksConductivity"]
