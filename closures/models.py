"""Kinetic-theory models of homogeneous cooling with one interface.

Every model maps (phi, Theta_T, Theta_R) to (dTheta_T/dt, dTheta_R/dt) in SI via
    dTheta_T/dt = 2 Gamma_T / (N rho phi),   dTheta_R/dt = 2 Gamma_R / (N_r rho phi)
(docs/design.md section 3), with Gamma_T = -c_n X K and X = 1 - e_eff^2 (the "dissipation
coefficient" of the model), c_n = 12 (3D) or 4 (2D):

* :class:`ClassicalKT`: X = [1 - e^2]_M, no friction (Eqs. 17, 26/27 normal part).
* :class:`ModelI`: lam fixed by Gamma_R(lam) = 0, X = [1 - e^2]_M + (c_t/c_n) B_T(lam).
* :class:`ModelII`: Theta_T and Theta_R evolve together (Herbst-Huthmann-Zippelius, Eqs. 19/20
  in 3D, 22/23 in 2D; normal part with e(v) from Eqs. 26/27).
* :class:`JenkinsZhang`, :class:`YoonJenkins`, :class:`ChialvoSundaresan`: e_eff(e, mu) fits
  used in place of e (Sec. III A).

With a velocity-dependent e, theta_c and beta_f use e0 (the paper's approximation, Sec. II)
by default (``closure="paper"``). ``ModelI(..., closure="exact")`` and
``ModelII(..., closure="exact")`` use the per-collision e(v) there too, through the tabulated
quadrature of :mod:`closures.kinetic.exact`; then the friction brackets depend on Theta_T as well as
lam, and Model I's lam (the root of the exact Gamma_R = 0) depends on Theta_T. With a
constant e the two closures coincide.

Every model is registered by name in :data:`REGISTRY` ("classical", "model-i", "model-ii",
"jenkins-zhang", "yoon-jenkins", "chialvo-sundaresan"); ``kernel_args()`` returns the typed record
of the compiled sink (:class:`closures.kernels.SinkArgs`). ``radial`` selects g0 (a name of
closures.radial_distribution.REGISTRY or a closure; default Carnahan-Starling 3D, Henderson 2D).
"""

from __future__ import annotations

import math

import numpy as np

from ._roots import positive_root
from ._validate import temperature
from .dissipation import PREFACTORS, brackets, collision_scale
from .friction import CoulombFriction
from .kinetic.exact import CLOSURES, DEFAULT_CLOSURE, check_closure, no_table
from .particles import Particles
from .radial_distribution import as_radial, check_phi
from .registry import family
from .restitution import ConstantRestitution, RestitutionLaw

_SMOOTH = CoulombFriction(0.0, -1.0)

#: The models, by name.
REGISTRY = family("model")


class _Model:
    """Shared machinery; subclasses define the dissipation coefficient X = 1 - e_eff^2."""

    name = "model"
    carries_rotation = False  # True when Theta_R is an evolved state (Model II)
    uses_friction = True
    #: the parameters of closures.CoulombFriction that the model's rates depend on
    friction_parameters = ("mu", "beta0")
    closure = "paper"
    _exact = None  # closures.kinetic.exact.ExactClosure when closure="exact" changes anything

    def __init__(self, particles: Particles, restitution, friction: CoulombFriction | None = None,
                 *, radial=None):
        if not isinstance(particles, Particles):
            raise TypeError("particles must be a closures.Particles")
        if not isinstance(restitution, RestitutionLaw):
            raise TypeError("restitution must be a restitution law of closures.restitution "
                            f"(one of: {', '.join(_restitution_names())}), got {restitution!r}")
        if friction is not None and not isinstance(friction, CoulombFriction):
            raise TypeError("friction must be a closures.CoulombFriction or None")
        self.particles = particles
        self.restitution = restitution
        self.friction = friction if (friction is not None and self.uses_friction) else _SMOOTH
        self.radial = as_radial(radial, particles.dim)
        self.c_n, self.c_t = PREFACTORS[particles.dim]
        self._eta0, self._cot_c = self.friction.kernel_params(restitution.e_ref, particles.q)

    def _setup_closure(self, closure):
        """Validate ``closure`` and build the exact closure when it differs from the paper's."""
        self.closure = check_closure(closure)
        if closure == "exact" and not self.restitution.is_constant:
            from .kinetic.exact import ExactClosure
            ex = ExactClosure(self.particles, self.restitution, self.friction)
            # smooth particles: no tangential term, the exact closure is the paper's
            self._exact = None if ex.trivial else ex

    def brackets_at(self, theta_t, lam):
        """(B_T, B_R) at Theta_T [m^2/s^2] and lam: the paper's closed forms (independent of
        Theta_T), or with ``closure="exact"`` and e(v) the exact closure of :mod:`closures.kinetic.exact`."""
        if self._exact is None:
            return self.brackets(lam)
        return self._exact.brackets(theta_t, lam)

    def _normal(self, theta_t):
        """[1 - e^2]_M at theta_t (Eq. A5), without input checks (inner loops)."""
        return self.restitution.factor_unchecked(theta_t)

    # -- friction brackets ------------------------------------------------------------
    def brackets(self, lam):
        """(B_T, B_R) at lam = Theta_R/(q Theta_T), dimensionless (Eqs. 19/20 or 22/23)."""
        return brackets(self.particles.dim, self._eta0, self._cot_c, np.asarray(lam, float),
                        self.particles.q)

    def lam_gamma_r_zero(self, theta_t=None):
        """The root lam of Gamma_R(lam) = 0 (Model I, Sec. III A); 0 for smooth particles.

        B_R(0) = -(eta0^2/q)(...) < 0 and B_R grows like sqrt(lam), so the physical root is
        bracketed by doubling and found by Brent's method to machine precision.
        With the exact closure and e(v) the root depends on Theta_T: ``theta_t``
        [m^2/s^2] is then required (tabulated root, array in, array out).
        """
        if self._exact is not None:
            if theta_t is None:
                raise ValueError("theta_t (m^2/s^2, > 0) is required: with closure='exact' "
                                 "and e(v) lam depends on Theta_T")
            return self._exact.lam_gamma_r_zero(temperature("theta_t", theta_t))
        if self._eta0 == 0.0:
            return 0.0
        def f(lam):
            return float(self.brackets(lam)[1])
        return positive_root(f, "Gamma_R(lam) = 0")

    def equilibrium_theta_r(self, theta_t):
        """Theta_R = q lam Theta_T with Gamma_R(lam) = 0 [m^2/s^2] (the paper's 'equilibrium' start)."""
        th = temperature("theta_t", theta_t)
        lam = self.lam_gamma_r_zero() if self._exact is None else self.lam_gamma_r_zero(th)
        return self.particles.q * lam * th

    # -- the model's dissipation ------------------------------------------------------
    def _lam(self, theta_t, theta_r):
        return np.zeros_like(theta_t)

    def dissipation_coefficient(self, theta_t, theta_r=None):
        """X = 1 - e_eff^2 = -Gamma_T / (c_n K), dimensionless (Sec. III A)."""
        raise NotImplementedError

    def effective_restitution(self, theta_t, theta_r=None):
        """e_eff = sqrt(1 - X): the constant e that gives the same Gamma_T in the classical form.

        e_eff > 1 means net heating of translation (a fit outside its range, or Model II
        with rotation feeding translation); NaN where X > 1 (no real e_eff exists).
        """
        x = np.asarray(self.dissipation_coefficient(theta_t, theta_r), dtype=float)
        with np.errstate(invalid="ignore"):
            out = np.sqrt(1.0 - x)
        return float(out) if out.ndim == 0 else out

    def rates(self, phi, theta_t, theta_r=None):
        """(dTheta_T/dt, dTheta_R/dt) [m^2/s^3] for solid (area) fraction ``phi`` and temperatures [m^2/s^2].

        dTheta_T/dt = -(2/N) c_n X phi g0 Theta_T^{3/2}/(d sqrt(pi)) and
        dTheta_R/dt = -(2/N_r) c_t B_R phi g0 Theta_T^{3/2}/(d sqrt(pi)) (Model II),
        i.e. 2 Gamma/(N rho phi) with Gamma from Eqs. (19)-(27). Vectorised over numpy
        arrays (broadcast). dTheta_R/dt is zero for models that carry no rotational state.
        """
        th_t = temperature("theta_t", theta_t)
        th_r = self._theta_r_or_default(th_t, theta_r)
        phi = self.check_phi(phi)
        return self._rates_core(phi, th_t, th_r)

    def check_phi(self, phi):
        """``phi`` validated: finite, in (0, packing of the model's radial distribution)."""
        return check_phi(phi, self.particles.dim, self.radial.packing)

    def collision_coefficient(self, phi):
        """coef = phi g0(phi)/(d sqrt(pi)) [1/m] of the kernels (closures.kernels), checked phi."""
        phi = self.check_phi(phi)
        return collision_scale(phi, self.radial.g0_unchecked(phi), self.particles.diameter, 1.0) / phi

    def _rates_core(self, phi, th_t, th_r):
        p = self.particles
        scale = collision_scale(phi, self.radial.g0_unchecked(phi), p.diameter, th_t) / phi
        dth_t = -(2.0 / p.dim) * self.c_n * self.dissipation_coefficient(th_t, th_r) * scale
        return dth_t, self._rotational_rate(th_t, th_r, scale)

    def rate_function(self, phi):
        """The rates at a fixed, validated ``phi`` as a fast function (theta_t, theta_r) -> rates.

        For the ODE's inner loop: no input checks, float arguments (a solver that keeps
        temperatures positive by construction).
        """
        phi = float(self.check_phi(phi))
        core = self._rates_core
        return lambda theta_t, theta_r=0.0: core(phi, theta_t, theta_r)

    def _theta_r_or_default(self, th_t, theta_r):
        return None if theta_r is None else temperature("theta_r", theta_r)

    def _rotational_rate(self, th_t, th_r, scale):
        return np.zeros(np.broadcast(th_t, scale).shape)

    def kernel_args(self):
        """The typed record of the compiled sink (:class:`closures.kernels.SinkArgs`).

        With the exact closure (and e(v)) it carries the tables of
        :meth:`closures.kinetic.exact.ExactClosure.kernel_table`.
        """
        from .kernels import SinkArgs
        p = self.particles
        table = (self._exact.kernel_table(self.carries_rotation) if self._exact is not None
                 else no_table(p, self.restitution, self.friction))
        normal, x_add = self._kernel_x()
        constant = self._exact is None and not self.carries_rotation and (self.restitution.is_constant or not normal)
        return SinkArgs(p.dim, int(table.kind), p.n_rot, self.carries_rotation, normal, constant, self.c_n, self.c_t,
                        p.q, p.diameter, x_add, self._eta0, self._cot_c,
                        self.restitution.kernel_args(), self.radial.kernel_args(), table)

    def _kernel_x(self):
        """(include [1 - e^2]_M, constant addition to X) of the kernel's X."""
        return True, 0.0

    def haff_coefficient(self, phi):
        """B of dTheta_T/dt = -B Theta_T^{3/2} [1/m] when that form is exact (level 0), else None."""
        if self.carries_rotation or not self.restitution.is_constant:
            return None
        one = np.ones(())
        return float(-self.rates(phi, one)[0])

    def __repr__(self):
        extra = ", closure='exact'" if self.closure == "exact" else ""
        from .radial_distribution import default_radial
        if self.radial != default_radial(self.particles.dim):
            extra += f", radial={self.radial!r}"
        return (f"{type(self).__name__}({self.particles!r}, {self.restitution!r}, "
                f"{self.friction!r}{extra})")


@REGISTRY.register("classical")
class ClassicalKT(_Model):
    """Classical kinetic theory of smooth spheres/disks: X = [1 - e^2]_M (Eq. 17, 26/27 normal part).

    ``friction`` is accepted for a uniform constructor and ignored.
    """

    name = "classical KT"
    uses_friction = False
    friction_parameters = ()

    def dissipation_coefficient(self, theta_t, theta_r=None):
        return self._normal(theta_t)


@REGISTRY.register("model-i")
class ModelI(_Model):
    """Model I: rotation absorbed into e_eff, lam fixed by Gamma_R(lam) = 0 (Sec. III A).

    1 - e_eff^2 = [1 - e^2]_M + (c_t/c_n) B_T(lam); depends on Theta_T only through e(v).

    ``closure``: ``"paper"`` (e0 in theta_c and beta_f, the paper) or ``"exact"``
    (per-collision e(v) there, :mod:`closures.kinetic.exact`). With the exact closure and e(v),
    lam = lam(Theta_T) is the root of the exact Gamma_R(Theta_T, lam) = 0 at each
    temperature (use :meth:`lam_at`); the attribute ``lam`` is then NaN (there is no single
    value), and B_T is evaluated at (Theta_T, lam(Theta_T)).
    """

    name = "Model I"

    def __init__(self, particles, restitution, friction=None, *, closure=DEFAULT_CLOSURE, radial=None):
        super().__init__(particles, restitution, friction, radial=radial)
        self._setup_closure(closure)
        if self._exact is None:
            self.lam = self.lam_gamma_r_zero()
            self._b_t = float(self.brackets(self.lam)[0])
        else:
            self.lam = math.nan
            self._b_t = math.nan

    def lam_at(self, theta_t):
        """lam = Theta_R/(q Theta_T) of Model I at Theta_T [m^2/s^2] (constant unless exact + e(v))."""
        th = temperature("theta_t", theta_t)
        if self._exact is None:
            return np.full_like(th, self.lam)
        return self._exact.lam_gamma_r_zero(th)

    def _lam(self, theta_t, theta_r):
        if self._exact is None:
            return np.full_like(theta_t, self.lam)
        return self._exact.lam_gamma_r_zero(theta_t)

    def _kernel_x(self):
        # with the exact closure the kernel adds B_T(Theta_T) from the table instead
        return True, (0.0 if self._exact is not None else (self.c_t / self.c_n) * self._b_t)

    def dissipation_coefficient(self, theta_t, theta_r=None):
        if self._exact is not None:
            return self._normal(theta_t) + (self.c_t / self.c_n) * self._exact.model_i_bracket_t(theta_t)
        return self._normal(theta_t) + (self.c_t / self.c_n) * self._b_t


@REGISTRY.register("model-ii")
class ModelII(_Model):
    """Model II: coupled Theta_T, Theta_R (Herbst-Huthmann-Zippelius; Eqs. 19/20, 22/23, 26/27).

    dTheta_R/dt = 2 Gamma_R/(N_r rho phi) with N_r = 3 (3D) or 1 (2D), Theta_R per
    rotational degree of freedom. ``theta_r`` is required by :meth:`rates`.
    ``closure``: ``"paper"`` or ``"exact"`` (per-collision e(v) in theta_c and beta_f,
    brackets B(Theta_T, lam) from :mod:`closures.kinetic.exact`; only differs for e(v)).
    """

    name = "Model II"
    carries_rotation = True

    def __init__(self, particles, restitution, friction=None, *, closure=DEFAULT_CLOSURE, radial=None):
        super().__init__(particles, restitution, friction, radial=radial)
        self._setup_closure(closure)

    def _theta_r_or_default(self, th_t, theta_r):
        if theta_r is None:
            raise ValueError("theta_r is required for ModelII (m^2/s^2, >= 0)")
        return temperature("theta_r", theta_r)

    def _lam(self, theta_t, theta_r):
        q = self.particles.q
        if np.ndim(theta_t) == 0 and np.ndim(theta_r) == 0:
            return theta_r / (q * theta_t) if theta_t > 0 else 0.0
        th_t, th_r = np.broadcast_arrays(np.asarray(theta_t, float), np.asarray(theta_r, float))
        safe = np.where(th_t > 0, th_t, 1.0)
        return np.where(th_t > 0, th_r / (q * safe), 0.0)

    def dissipation_coefficient(self, theta_t, theta_r=None):
        if theta_r is None:
            raise ValueError("theta_r is required for ModelII (m^2/s^2, >= 0)")
        b_t, _ = self.brackets_at(theta_t, self._lam(theta_t, theta_r))
        return self._normal(theta_t) + (self.c_t / self.c_n) * b_t

    def _rotational_rate(self, th_t, th_r, scale):
        _, b_r = self.brackets_at(th_t, self._lam(th_t, th_r))
        return -(2.0 / self.particles.n_rot) * self.c_t * b_r * scale

    def asymptotic_lam(self) -> float:
        """Long-time lam of homogeneous cooling with constant e (the fixed point of dlam/dt = 0).

        With Theta_R = q lam Theta_T, dlam/dt = 0 when
        (2/N_r) c_t B_R(lam) = q lam (2/N) (c_n F_n + c_t B_T(lam)).
        Not Model I's lam (docs/design.md section 3). Uses the high-temperature F_n (1 - e0^2).
        """
        if self._eta0 == 0.0:
            return 0.0
        p = self.particles
        fn = 1.0 - self.restitution.e_high ** 2
        def f(lam):
            b_t, b_r = self.brackets(lam)
            return float((2.0 / p.n_rot) * self.c_t * b_r - p.q * lam * (2.0 / p.dim) * (self.c_n * fn + self.c_t * b_t))
        return positive_root(f, "the fixed point of lam")


class _EffectiveRestitutionFit(_Model):
    """A literature fit e_eff(e, mu) used in place of e in the classical form; constant e only."""

    friction_parameters = ("mu",)  # beta0 does not enter the fits

    def __init__(self, particles, restitution, friction=None, *, radial=None):
        if not isinstance(restitution, ConstantRestitution):
            raise ValueError(f"{self.name} is a fit in a constant e: restitution must be "
                             "ConstantRestitution (use ModelI/ModelII for e(v))")
        super().__init__(particles, restitution, friction, radial=radial)
        self.e_eff = float(self._fit(restitution.e0, self.friction.mu))

    @staticmethod
    def _fit(e, mu):
        raise NotImplementedError

    def _kernel_x(self):
        # X = 1 - e_eff^2 as a whole (e_eff > 1 gives X < 0: heating, refused by cool())
        return False, 1.0 - self.e_eff ** 2

    def dissipation_coefficient(self, theta_t, theta_r=None):
        th = temperature("theta_t", theta_t)
        return np.full_like(th, 1.0 - self.e_eff ** 2)


@REGISTRY.register("jenkins-zhang")
class JenkinsZhang(_EffectiveRestitutionFit):
    """Jenkins & Zhang (2002): e_eff = e - (pi/2) mu + (9/2) mu^2 (Sec. III A), for small mu."""

    name = "Jenkins-Zhang"

    @staticmethod
    def _fit(e, mu):
        return e - 0.5 * math.pi * mu + 4.5 * mu * mu


@REGISTRY.register("yoon-jenkins")
class YoonJenkins(_EffectiveRestitutionFit):
    """Yoon & Jenkins (2005): e_eff = e - mu + 2 mu^2 (1 + e) (Sec. III A), for small mu."""

    name = "Yoon-Jenkins"

    @staticmethod
    def _fit(e, mu):
        return e - mu + 2.0 * mu * mu * (1.0 + e)


@REGISTRY.register("chialvo-sundaresan")
class ChialvoSundaresan(_EffectiveRestitutionFit):
    """Chialvo & Sundaresan (2013), DEM fit: e_eff = e - (3/2) mu exp(-3 mu) (Sec. III A)."""

    name = "Chialvo-Sundaresan"

    @staticmethod
    def _fit(e, mu):
        return e - 1.5 * mu * math.exp(-3.0 * mu)


def _restitution_names():
    from .restitution import REGISTRY as R
    return R.names()
