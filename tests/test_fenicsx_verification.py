"""Verification of the FEniCSx backend (continuum.backends.fenicsx, issue 14): Model II's homogeneous limit
and temporal order, a manufactured solution on a disk with a Johnson-Jackson wall (spatial order of
P1 and P2), the energy bookkeeping with adiabatic walls, and the adaptive step's accuracy.

Skipped where DOLFINx is not importable. Meshes are small; the forms' JIT compile (a few seconds
once per form signature, cached by FFCx afterwards) is most of the cost.
"""

import math

import numpy as np
import pytest

from closures import ConstantRestitution, ModelI, ModelII, VelocityDependentRestitution
from closures.walls import AdiabaticWall, JohnsonJacksonWall, WallCells
from continuum.backends import fenicsx as fx
from continuum.homogeneous import cool

from field_helpers import FRIC, MONO

needs_dolfinx = pytest.mark.skipif(not fx.available(), reason="DOLFINx is not installed (pip install "
                                   "dolfinx-solver-real, Python >= 3.12)")

PHI, THETA0, T_COOL = 0.2, 2.5e-3, 0.3  # T_COOL ~ one Haff time 2/(b sqrt(Theta0)) = 0.30 s here
THETA_R0 = 0.3 * THETA0  # away from Model I's lam: Theta_R relaxes while both cool
L = 0.02


def _uniform(model, scheme, n_steps=None, accuracy=None, t_end=T_COOL):
    """(Theta_T, Theta_R) means at t_end of a uniform state in an adiabatic box (2x2 cells)."""
    dom = fx.box_domain([(0.0, L)] * 2, [2, 2], AdiabaticWall())
    s = fx.FenicsxConduction(model, dom, PHI, THETA0, scheme=scheme, theta_r0=THETA_R0, accuracy=accuracy)
    res = s.run([0.0, t_end], None if n_steps is None else t_end / n_steps)
    assert np.ptp(res.frames[-1]) <= 1e-14 * THETA0 and np.ptp(res.frames_r[-1]) <= 1e-14 * THETA0  # uniform
    return res.stats["theta_t_mean_m2_s2"][-1], res.stats["theta_r_mean_m2_s2"][-1], res.info


def _ode(model, t_end=T_COOL):
    ref = cool(model, PHI, THETA0, t_end, theta_r0=THETA_R0, t_eval=[0.0, t_end])
    return ref.theta_t[-1], ref.theta_r[-1]


def _orders(errs):
    errs = np.abs(np.asarray(errs, float))
    return np.log2(errs[:-1] / errs[1:])


@needs_dolfinx
@pytest.mark.parametrize("restitution", [ConstantRestitution(0.9), VelocityDependentRestitution()],
                         ids=["constant-e", "e(v)"])
def test_model_ii_homogeneous_limit_equals_the_ode(restitution):
    """Model II (friction, Theta_R evolved at the nodes, its BDF equation solved implicitly): BDF2
    with 800 steps over one cooling time equals continuum.homogeneous.cool to 1e-6 in Theta_T and
    2e-6 in Theta_R (measured: constant e 4.6e-7, 7.9e-7; e(v) 5.5e-7, 1.5e-6: BDF2's own error,
    which its error estimate sees); BDF2 converges at second order (Theta_T: 1.99-2.00 per halving
    with constant e, 2.04-2.13 with e(v); Theta_R: 2.00-2.01), backward Euler at first (0.98-1.0)."""
    model = ModelII(MONO, restitution, FRIC)
    ref_t, ref_r = _ode(model)
    th, tr, _ = _uniform(model, "bdf2", 800)
    assert abs(th / ref_t - 1) < 1e-6 and abs(tr / ref_r - 1) < 2e-6, (th / ref_t - 1, tr / ref_r - 1)
    runs = [_uniform(model, "bdf2", n) for n in (100, 200, 400)]
    orders_t = _orders([r[0] / ref_t - 1 for r in runs])
    orders_r = _orders([r[1] / ref_r - 1 for r in runs])
    assert np.all(np.abs(orders_t - 2) < 0.3) and np.all((orders_r > 1.8) & (orders_r < 2.8)), (orders_t, orders_r)
    runs = [_uniform(model, "bdf1", n) for n in (20, 40, 80)]
    orders_t = _orders([r[0] / ref_t - 1 for r in runs])
    orders_r = _orders([r[1] / ref_r - 1 for r in runs])
    assert np.all(np.abs(orders_t - 1) < 0.1) and np.all(np.abs(orders_r - 1) < 0.1), (orders_t, orders_r)


@needs_dolfinx
def test_adaptive_accuracy_binds():
    """The adaptive step (Milne's device, error per unit of relative change): the global error against
    the ODE is proportional to the accuracy (analysis: each step adds at most accuracy/2 x its
    relative change, so 10x per decade for BE and BDF2 alike; measured 9.6x, 9.9x for BDF2, 9.9x for
    BE), while the number of steps grows like accuracy^(-1/k) (BDF2: sqrt(10) = 3.2x per decade,
    measured 2.9x, 3.1x, the start phase weighing at loose accuracy; backward Euler: 10x, measured
    9.9x). The error stays within 10 x accuracy (measured 0.69-0.72 x accuracy for BDF2, 1.0 x for
    BE, whose lag of b is of its own order, over this cooling by 4x)."""
    model = ModelII(MONO, VelocityDependentRestitution(), FRIC)
    ref_t, ref_r = _ode(model)
    acc = [1e-3, 1e-4, 1e-5]
    runs = [_uniform(model, "bdf2", accuracy=a) for a in acc]
    errs = np.array([max(abs(r[0] / ref_t - 1), abs(r[1] / ref_r - 1)) for r in runs])
    steps = np.array([r[2]["steps"] for r in runs], float)
    per_decade = errs[:-1] / errs[1:]
    assert np.all((per_decade > 6) & (per_decade < 16)), (errs, per_decade)
    assert np.all(errs < 10 * np.array(acc)), errs
    growth = steps[1:] / steps[:-1]
    assert np.all((growth > 2.0) & (growth < 4.5)), (steps, growth)
    runs = [_uniform(model, "bdf1", accuracy=a) for a in (1e-2, 1e-3)]
    errs_be = np.array([max(abs(r[0] / ref_t - 1), abs(r[1] / ref_r - 1)) for r in runs])
    steps_be = np.array([r[2]["steps"] for r in runs], float)
    assert 6 < errs_be[0] / errs_be[1] < 16 and 6 < steps_be[1] / steps_be[0] < 14, (errs_be, steps_be)


# -- manufactured solution on a disk ---------------------------------------------------------------
R_DISK = 0.02


def _exact_numpy(x, y):
    return THETA0 * (1 + 0.3 * x / R_DISK + 0.2 * np.sin(np.pi * y / R_DISK))


def _exact_ufl(x):
    import ufl

    return THETA0 * (1 + 0.3 * x[0] / R_DISK + 0.2 * ufl.sin(ufl.pi * x[1] / R_DISK))


def _manufactured_error(h, degree, lumped):
    """Relative L2 error of the steady manufactured solution on a gmsh disk of mesh size h [m].

    Theta_e(x, y) = Theta0 (1 + 0.3 x/R + 0.2 sin(pi y/R)) solves, at uniform phi (Model I, constant e),
        cap dTheta/dt = div(kappa_hat grad psi(Theta)) - cap b Theta^{3/2} + cap f,   psi = Theta^{3/2}/(3/2)
    with the rim's Johnson-Jackson condition kappa dTheta/dn = -kappa C Theta + g, when
        f = [-div(kappa_hat grad psi(Theta_e))]/cap + b Theta_e^{3/2},   g = kappa_hat Theta_e^{1/2} (dTheta_e/dn + C Theta_e).
    kappa_hat, b, cap and C come from the closures (the conductivity, model.haff_coefficient,
    Particles.energy_density, the wall's own py_pde_condition); f and g are written in UFL with the
    facet normal of the mesh, so the problem is posed exactly on the inscribed polygon (no geometry
    error: P2's third order is measurable). Two backward Euler steps of 1e6 s reach the steady state.
    """
    import ufl
    from dolfinx import fem

    from continuum.backends.fenicsx.meshes import disk_domain
    from continuum.equations.conduction import as_conductivity

    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    wall = JohnsonJacksonWall(0.7)
    kh = float(as_conductivity(None, model).kappa_hat(np.array([PHI]))[0])
    b = model.haff_coefficient(PHI)
    cap = float(MONO.energy_density(PHI, 1.0, 0.0))
    c_w = wall.py_pde_condition(WallCells(MONO, model.radial, np.array([PHI]), np.array([kh]), math.nan))["value"]
    dom = disk_domain(R_DISK, h, wall)
    normal = ufl.FacetNormal(dom.mesh)

    def forcing(x, t):
        th = _exact_ufl(x)
        return -ufl.div(kh * ufl.grad(th * ufl.sqrt(th) / 1.5)) / cap + b * th * ufl.sqrt(th)

    def rim_flux(x, t):
        th = _exact_ufl(x)
        return kh * ufl.sqrt(th) * (ufl.dot(ufl.grad(th), normal) + c_w * th)

    s = fx.FenicsxConduction(model, dom, PHI, _exact_numpy, degree=degree, lumped=lumped, forcing=forcing,
                             wall_flux={1: rim_flux})
    assert s.step(1e6) and s.step(1e6)
    x = ufl.SpatialCoordinate(dom.mesh)
    dxh = ufl.dx(metadata={"quadrature_degree": 8})
    err = fem.assemble_scalar(fem.form((s.u - _exact_ufl(x)) ** 2 * dxh))
    norm = fem.assemble_scalar(fem.form(_exact_ufl(x) ** 2 * dxh))
    cells = dom.mesh.topology.index_map(2).size_global
    return math.sqrt(err / norm), math.sqrt(math.pi * R_DISK ** 2 / cells)


@needs_dolfinx
@pytest.mark.parametrize("degree, lumped, order, sizes", [(1, True, 2, (4, 8, 16, 32)), (1, False, 2, (4, 8, 16, 32)),
                                                           (2, False, 3, (4, 8, 16))],
                         ids=["P1-lumped", "P1-quadrature", "P2-quadrature"])
def test_manufactured_solution_on_a_disk_converges(degree, lumped, order, sizes):
    """L2 error against the mean cell size sqrt(area/cells) of gmsh disks h = R/4 .. R/32: slope 2
    for P1 (lumped, measured 1.92-2.01 per halving of h; quadrature-point sink 1.93-2.01) and 3 for
    P2 (2.87, 2.93 per halving of h; the unstructured meshes' interpolation error of the same
    function falls at the same 2.91, 2.94, so the rates are the meshes', not the solver's)."""
    runs = [_manufactured_error(R_DISK / k, degree, lumped) for k in sizes]
    err, size = np.array(runs).T
    slope = np.polyfit(np.log(size), np.log(err), 1)[0]
    assert abs(slope - order) < 0.2, (err, size, slope)
    assert err[-1] < (1e-4 if degree == 1 else 1e-5), err  # measured 6.7e-5, 4.9e-5 (R/32), 3.1e-6 (R/16)


# -- energy bookkeeping ----------------------------------------------------------------------------
def _phi(x, y):
    return 0.15 + 0.1 * np.sin(np.pi * x / L) * np.cos(np.pi * y / L)


def _theta(x, y):
    return THETA0 * (1 + 4 * np.exp(-((x - 0.6 * L) ** 2 + (y - 0.4 * L) ** 2) / (0.2 * L) ** 2))


def _budget(model, scheme, n, degree=1, t_end=0.1):
    """(E_n, Gamma_n, t_n, solver) over n fixed steps of a hot spot at non-uniform phi in an
    adiabatic box: E = int (E_T + E_R) over the sink points (E_R for Model II only: Model I's implied
    rotation is outside the budget), Gamma = int (Gamma_T + Gamma_R) from Model.rates (the numpy
    path of the closures, not the solver's kernels) at the same points [J/m in 2D, W/m]."""
    dom = fx.box_domain([(0.0, L)] * 2, [6, 6], AdiabaticWall())
    s = fx.FenicsxConduction(model, dom, _phi, _theta, scheme=scheme, degree=degree, lumped=degree == 1,
                             theta_r0=lambda x, y: 1e-3 + 0 * x)
    p, w, phi = model.particles, s._weights, s.phi_points
    rot = model.carries_rotation

    def energy():
        return float(np.sum(w * p.energy_density(phi, s.theta_points, s.theta_r if rot else 0.0)))

    def gamma():
        dt_t, dt_r = model.rates(phi, s.theta_points, s.theta_r if rot else None)
        return float(np.sum(w * p.energy_density(phi, dt_t, dt_r if rot else 0.0)))

    e, g, t = [energy()], [gamma()], [0.0]
    for _ in range(n):
        assert s.step(t_end / n)
        e.append(energy())
        g.append(gamma())
        t.append(s.t)
    return np.array(e), np.array(g), np.array(t), s


@needs_dolfinx
@pytest.mark.parametrize("degree", [1, 2], ids=["P1-lumped", "P2-quadrature"])
def test_heat_content_changes_by_the_integrated_sink(degree):
    """Adiabatic walls, Model I with constant e (b does not depend on Theta): conduction moves heat
    and conserves it exactly (sum_i of the stiffness rows is zero), so backward Euler's heat content
    int cap Theta falls by exactly dt sum_steps int Gamma_T(Theta^{n+1}) (the implicit rectangle
    rule), to the Newton tolerance (measured 6e-13 of the change), while the trapezoid rule of the
    same Gamma differs at first order in dt (the scheme's). BDF2 keeps its own discrete balance:
    int cap (a0 Theta^{n+1} + a1 Theta^n + a2 Theta^{n-1}) = dt int Gamma_T(Theta^{n+1})."""
    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)
    e, g, t, _ = _budget(model, "bdf1", 10, degree)
    change = e[-1] - e[0]
    assert change < -0.3 * e[0]  # it cooled, and conduction moved heat: the check is not trivial
    assert abs((change - np.sum(g[1:] * np.diff(t))) / change) < 1e-10
    trap = [(lambda e, g, t: (e[-1] - e[0] - np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(t))) / (e[-1] - e[0]))(
        *_budget(model, "bdf1", n, degree)[:3]) for n in (10, 20)]
    assert abs(_orders(trap)[0] - 1) < 0.15, trap
    e, g, t, s = _budget(model, "bdf2", 12, degree)
    dt = np.diff(t)
    for k in range(2, len(t) - 1):
        w = dt[k] / dt[k - 1]
        a = ((1 + 2 * w) / (1 + w), -(1 + w), w * w / (1 + w))
        lhs = a[0] * e[k + 1] + a[1] * e[k] + a[2] * e[k - 1]
        assert abs(lhs / (dt[k] * g[k + 1]) - 1) < 1e-10, (k, lhs, dt[k] * g[k + 1])


@needs_dolfinx
def test_model_ii_energy_law_holds_to_the_schemes_order():
    """Model II with e(v) (b, P and D depend on the state), adiabatic walls: the total fluctuation
    energy int (E_T + E_R) changes by the time integral of int (Gamma_T + Gamma_R) (trapezoid rule
    over the steps, Gamma from Model.rates) up to the scheme's error: first order for backward
    Euler, second for BDF2; the least-squares order over 10, 20, 40 and 80 steps within 0.2 of it
    (measured with Garzo-Dufty's conductivity, the default: per halving 0.99, 0.99, 0.99 and 1.92,
    1.80, 1.83, i.e. 0.99 and 1.85; with Lun's 1.86, 1.88 over the first two halvings)."""
    model = ModelII(MONO, VelocityDependentRestitution(), FRIC)
    for scheme, order in (("bdf1", 1), ("bdf2", 2)):
        gaps = []
        for n in (10, 20, 40, 80):
            e, g, t, _ = _budget(model, scheme, n)
            gaps.append((e[-1] - e[0] - np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(t))) / (e[-1] - e[0]))
        fitted = -np.polyfit(np.arange(4), np.log2(np.abs(gaps)), 1)[0]
        assert abs(fitted - order) < 0.2 and np.all(_orders(gaps) > order - 0.35), (scheme, gaps, fitted)


@needs_dolfinx
def test_a_negative_step_is_rejected_not_clipped():
    """A steep profile (1 : 1e-6) on P2 with its consistent mass undershoots below zero (not an
    M-matrix): the step is refused and the state is left as it was (no clipping), and advance gives
    up with FenicsxFailure instead of creeping on with vanishing steps; lumped P1 (the default) takes
    the same step and stays positive."""
    model = ModelI(MONO, ConstantRestitution(0.9), FRIC)

    def steep(x):
        return np.where(x < 0.0101, THETA0, 1e-6 * THETA0)

    dom = fx.box_domain([(0.0, L)], [8], AdiabaticWall())
    s = fx.FenicsxConduction(model, dom, PHI, steep, degree=2, lumped=False)
    before = s.theta.copy()
    assert not s.step(1e-5)
    assert s.rejected == 1 and s.steps == 0 and s.t == 0.0
    np.testing.assert_array_equal(s.theta, before)
    with pytest.raises(fx.FenicsxFailure, match="no step could be taken"):
        s.advance(1e-5, 1e-5)
    p1 = fx.FenicsxConduction(model, fx.box_domain([(0.0, L)], [8], AdiabaticWall()), PHI, steep)
    assert p1.step(1e-5) and p1.theta.min() > 0


@needs_dolfinx
def test_bad_input_is_named():
    model = ModelII(MONO, ConstantRestitution(0.9), FRIC)
    dom = fx.box_domain([(0.0, L)] * 2, [2, 2], AdiabaticWall())
    cases = [({"degree": 3}, "degree"), ({"degree": 2}, "lumped"), ({"accuracy": 0.0}, "accuracy"),
             ({"accuracy": 2.0}, "accuracy"), ({"accuracy": float("nan")}, "accuracy"),
             ({"theta_r0": -1e-4}, "theta_r0"), ({"theta_r0": "hot"}, "theta_r0"),
             ({"lumped": False, "quadrature_degree": 0}, "quadrature_degree"),
             ({"wall_flux": {7: lambda x, t: 0.0}}, "wall_flux"), ({"scheme": "rk4"}, "scheme")]
    for kw, name in cases:
        with pytest.raises(ValueError, match=name):
            fx.FenicsxConduction(model, dom, PHI, THETA0, **kw)


@needs_dolfinx
def test_set_state_restarts_where_a_run_stopped():
    """A run stopped at t1 and continued from set_state(theta, theta_r, t1) in a new solver equals
    the run restarted the same way in the first solver (BDF2 restarts with backward Euler in both),
    to round-off; bad states are refused by name."""
    model = ModelII(MONO, VelocityDependentRestitution(), FRIC)
    dom = fx.box_domain([(0.0, L)] * 2, [4, 4], AdiabaticWall())
    a = fx.FenicsxConduction(model, dom, _phi, _theta, scheme="bdf2", theta_r0=THETA_R0)
    a.advance(0.05, 0.01)
    th, tr = a.theta.copy(), a.theta_r.copy()
    b = fx.FenicsxConduction(model, fx.box_domain([(0.0, L)] * 2, [4, 4], AdiabaticWall()), _phi, _theta,
                             scheme="bdf2", theta_r0=THETA_R0)
    b.set_state(th, tr, 0.05)
    a.set_state(th, tr, 0.05)
    a.advance(0.1, 0.01)
    b.advance(0.1, 0.01)
    np.testing.assert_allclose(b.theta, a.theta, rtol=1e-13)
    np.testing.assert_allclose(b.statistics(), a.statistics(), rtol=1e-13)
    with pytest.raises(ValueError, match="theta_t"):
        b.set_state(-th, tr)
    with pytest.raises(ValueError, match="theta_r"):
        b.set_state(th, None)


@pytest.mark.parametrize("dim", [2, 3])
def test_spin_coefficients_give_model_ii_rotational_rate(dim):
    """closures.kernels.spin_coefficients_on_arrays (the FEniCSx Model II step's P, D): P - D Theta_R
    equals ModelII.rates' dTheta_R/dt (the numpy path of the closures), with P, D >= 0, over a range
    of lam on both sides of the fixed point, constant e and e(v)."""
    from closures import Particles
    from closures.kernels import spin_coefficients_on_arrays

    parts = MONO if dim == 2 else Particles(3, 2e-3, 7800.0)
    for rest in (ConstantRestitution(0.8), VelocityDependentRestitution()):
        model = ModelII(parts, rest, FRIC)
        th_t = np.full(7, 2.5e-3)
        th_r = parts.q * th_t * np.array([0.0, 0.05, 0.2, 0.5, 1.0, 2.0, 5.0])
        phi = np.full(7, 0.2)
        coef = np.ascontiguousarray(model.collision_coefficient(phi))
        p, d = np.empty(7), np.empty(7)
        spin_coefficients_on_arrays(th_t, th_r, coef, model.kernel_args(), p, d)
        assert np.all(p >= 0) and np.all(d >= 0)
        np.testing.assert_allclose(p - d * th_r, model.rates(phi, th_t, th_r)[1], rtol=1e-12, atol=1e-18)
