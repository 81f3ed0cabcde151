"""The rkl2 solver (continuum.steppers.rkl2): RKL2 coefficients, second order in time, positivity, the
homogeneous limit, the fixed-step guard, resume and the accuracy setting."""

import math

import numpy as np
import pytest

from closures import ModelI, ModelII
from closures.walls import AdiabaticWall, JohnsonJacksonWall, PeriodicBoundary, ThermalWall
from continuum.errors import ParameterError
from continuum.errors import SolverFailure
from continuum.run.loop import FieldRun
from continuum.steppers import solver_names, traits
from continuum.errors import RunInterrupted
from continuum.homogeneous import cool
from continuum.steppers.rkl2 import DP5_STABILITY, DP_A, DP_E, rkl2_coefficients, stability_bound, stages_for

from field_helpers import FRIC, MONO, SPHERES, build, restitution

HOT = lambda x, y: 1e-3 * (1 + 5 * np.exp(-((x - 0.025) ** 2 + (y - 0.025) ** 2) / 1e-4))  # noqa: E731


def _amplification(z, s):
    """The s-stage RKL2 step of y' = z y from y = 1 (the recursion of the module, on a scalar)."""
    w1 = 4.0 / (s * s + s - 2.0)
    y2, y1 = 1.0, 1.0 + w1 / 3.0 * z
    for j in range(2, s + 1):
        mu, nu, mut, gt = rkl2_coefficients(j, s)
        y2, y1 = y1, mu * y1 + nu * y2 + (1 - mu - nu) + mut * z * y1 + gt * z
    return y1


@pytest.mark.parametrize("s", [2, 3, 8, 41])
def test_rkl2_coefficients_are_second_order_and_stable_on_their_interval(s):
    zs = -np.linspace(0.0, stability_bound(s), 801)
    assert max(abs(_amplification(z, s)) for z in zs) <= 1 + 1e-12
    err = [abs(_amplification(z, s) - math.exp(z)) for z in (-1e-2, -2e-2)]
    assert abs(math.log2(err[1] / err[0]) - 3) < 0.05  # local error O(z^3): second order
    assert stages_for(stability_bound(s) * 0.9, 0.9, 500) == s
    assert stages_for(stability_bound(s) * 0.9 * 1.001, 0.9, 500) == s + 1


def _hot_spot(model):
    return build(model, [16, 16], 0.05, PeriodicBoundary(), 0.2, HOT)


def _reference(model, times):
    eq, st = _hot_spot(model)
    return FieldRun(eq, st, times, solver="scipy",
                    solver_options={"method": "DOP853", "rtol": 1e-12, "backend": "numpy"}).run().final.data


def test_second_order_in_time_on_a_hot_spot():
    """Fixed steps 0.05, 0.025, 0.0125 s (10, 5 and 2.6 times forward Euler's limit at the start):
    observed order 1.8-2.2 against DOP853 at rtol 1e-12."""
    model = ModelI(MONO, restitution("vdep"), FRIC)
    times = [0.0, 1.0]
    ref = _reference(model, times)
    errs = []
    for dt in (0.05, 0.025, 0.0125):
        eq, st = _hot_spot(model)
        out = FieldRun(eq, st, times, solver="rkl2", solver_options={"adaptive": False, "dt": dt}).run()
        if dt == 0.05:
            assert out.info["solver_info"]["stages"] > 3 * 1.0 / dt  # super-steps: several stages each
        errs.append(np.max(np.abs(out.final.data / ref - 1)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 1.8) & (orders < 2.2)), (errs, orders)


def test_haff_conduction_time_is_the_mean_conductivity_of_a_haff_interval():
    """closures.kernels.haff_conduction_time(y) = (1/h) int_0^h sqrt(Theta) dt / sqrt(Theta(h/2)) for
    Haff's law Theta = Theta_0/(1 + c0 t)^2, y = h c0/(1 + c0 h/2) (the midpoint's rate c times h):
    against quadrature from a tenth of a cooling time to 100 per interval, and its series below 1e-3."""
    from scipy.integrate import quad

    from closures.kernels import haff_conduction_time
    for x in (1e-4, 1e-3, 0.1, 1.0, 3.0, 100.0):  # x = c0 h
        h, c0 = 1.0, x
        sq = lambda t: 1.0 / (1.0 + c0 * t)  # noqa: E731  (sqrt(Theta/Theta_0))
        want = quad(sq, 0.0, h, epsabs=0, epsrel=1e-13)[0] / h / sq(0.5 * h)
        y = h * c0 / (1.0 + 0.5 * c0 * h)
        assert haff_conduction_time(y) == pytest.approx(want, rel=1e-12), x
    assert haff_conduction_time(0.0) == 1.0 and haff_conduction_time(5.0) == haff_conduction_time(1.99) < 3.1


def test_haff_conduction_removes_the_splitting_error_of_a_slow_mode():
    """A large-scale mode (5 %, k = 2 pi/0.2 m) on a gas cooling by Haff's law (constant e): Strang's
    conduction step at the midpoint state misses how the conductivity falls during the step; taking
    it over dt x haff_conduction_time (haff_conduction=True, the default) removes the splitting
    error of the linearised mode. Fixed steps of 1, 1/2 and 1/4 local cooling times 1/(b sqrt
    Theta): L2 error against DOP853 8.5x smaller than with haff_conduction=False (asserted: 5x),
    second order in both, the same stages."""
    model = ModelI(MONO, restitution("const"), FRIC)
    mode = lambda x, y: 1e-3 * (1 + 0.05 * np.cos(2 * np.pi * x / 0.2))  # noqa: E731
    times = [0.0, 0.5]
    eq, st = build(model, [32, 4], 0.2, PeriodicBoundary(), 0.2, mode)
    ref = FieldRun(eq, st, times, solver="scipy",
                   solver_options={"method": "DOP853", "rtol": 1e-12, "backend": "numpy"}).run().final.data
    errs = {}
    for haff_conduction in (False, True):
        for n in (2, 4, 8):
            eq, st = build(model, [32, 4], 0.2, PeriodicBoundary(), 0.2, mode)
            opts = {"adaptive": False, "dt": 0.5 / n, "haff_conduction": haff_conduction}
            out = FieldRun(eq, st, times, solver="rkl2", solver_options=opts).run()
            errs[haff_conduction, n] = (np.linalg.norm(out.final.data - ref) / np.linalg.norm(ref),
                                        out.info["solver_info"]["stages"])
    for n in (2, 4, 8):
        assert errs[False, n][0] > 5 * errs[True, n][0], errs
        assert errs[False, n][1] == errs[True, n][1], errs
    for ht in (False, True):
        orders = [math.log2(errs[ht, n][0] / errs[ht, 2 * n][0]) for n in (2, 4)]
        assert all(1.8 < o < 2.2 for o in orders), (ht, orders, errs)


def test_accuracy_binds_by_the_expected_factor():
    """The error per cooling time is the setting: 10x tighter gives ~10x smaller errors (mean and
    L2), and the error stays below accuracy x the cooling times elapsed (the RKL2 steps' rkc estimate)."""
    model = ModelI(MONO, restitution("vdep"), FRIC)
    times = [0.0, 2.0]
    ref = _reference(model, times)
    errs = []
    for acc in (1e-4, 1e-5, 1e-6):
        eq, st = _hot_spot(model)
        # the RKL2 steps alone (high_order=False): with DP5 steps allowed, the tight settings here
        # are taken by DP5 at its stability limit, far below the setting (test_dp5_steps_...)
        out = FieldRun(eq, st, times, solver="rkl2",
                       solver_options={"accuracy": acc, "high_order": False}).run().final.data
        errs.append((abs(out.mean() / ref.mean() - 1), np.linalg.norm(out - ref) / np.linalg.norm(ref)))
    errs = np.array(errs)
    ratios = errs[:-1] / errs[1:]
    assert np.all((ratios > 5) & (ratios < 20)), (errs, ratios)
    # ~ ln(10) cooling times of the hottest cell by t = 2 s: the error stays within accuracy x 2 ln 10
    assert np.all(errs[:, 1] < np.array([1e-4, 1e-5, 1e-6]) * 2 * math.log(10)), errs


@pytest.mark.parametrize("high_order", [True, False], ids=["dp5", "rkl2-only"])
@pytest.mark.parametrize("dims", [1, 3])
def test_walls_in_1d_and_3d_agree_with_the_reference(dims, high_order):
    """The flat, ghost-padded loop on 1D and 3D grids with thermal, Johnson-Jackson and adiabatic
    walls, a varying phi: the RKL2 steps alone, and with DP5 steps allowed (which take all of
    them here: 43 of 43 in 1D, 55 of 55 in 3D)."""
    particles = SPHERES
    model = ModelI(particles, restitution("const"), FRIC)
    walls = [(ThermalWall(2e-3), JohnsonJacksonWall(0.7)), PeriodicBoundary(), (AdiabaticWall(), AdiabaticWall())][:dims]
    make = lambda: build(model, [12, 5, 4][:dims], 0.02, walls, lambda *x: 0.15 + 0.1 * np.sin(40 * x[0]),  # noqa: E731
                         # varying along y and z too, so that the 3D run conducts across every axis
                         lambda *x: 1e-3 * (1 + 0.5 * np.cos(150 * x[0]))
                         * np.prod([1 + 0.3 * np.cos(200 * xi) for xi in x[1:]] or [1.0], axis=0))
    times = [0.0, 0.5]
    eq, st = make()
    ref = FieldRun(eq, st, times, solver="scipy",
                   solver_options={"method": "DOP853", "rtol": 1e-11, "backend": "numpy"}).run().final.data
    eq, st = make()
    out = FieldRun(eq, st, times, solver="rkl2", solver_options={"accuracy": 1e-5, "high_order": high_order}).run()
    err = np.linalg.norm(out.final.data - ref) / np.linalg.norm(ref)
    assert err < 3e-6, err
    dp5 = out.info["solver_info"]["dp5_steps"]
    assert (dp5 > 0.5 * out.info["solver_info"]["steps"]) if high_order else dp5 == 0


def test_positive_over_six_decades_of_cooling():
    """Model II with e(v): adaptive steps from a hot spot down six decades, every frame positive."""
    model = ModelII(MONO, restitution("vdep"), FRIC)
    eq, st = build(model, [8, 8], 0.05, PeriodicBoundary(), 0.2, HOT, theta_r=2e-4)
    times = np.concatenate(([0.0], np.geomspace(1e-2, 3e7, 12)))
    res = FieldRun(eq, st, times, solver="rkl2", solver_options={"accuracy": 1e-3}, keep_snapshots=True).run()
    mean = res.stats["theta_t_mean_m2_s2"]
    assert mean[-1] < 1e-6 * mean[0], mean
    for snap in res.snapshots.values():
        assert np.all(snap[0] > 0) and np.all(snap[1] > 0)
    assert np.all(res.stats["theta_r_mean_m2_s2"] > 0)


@pytest.mark.parametrize("high_order", [True, False], ids=["dp5", "rkl2-only"])
def test_homogeneous_limit_equals_the_ode(high_order):
    """Uniform Model II with e(v) on a periodic box: the field run is the homogeneous ODE to 1e-6,
    with DP5 steps allowed (they take all 114 steps here; measured 1e-10) and with RKL2 alone."""
    model = ModelII(MONO, restitution("vdep"), FRIC)
    phi, theta0 = 0.25, 1e-3
    ref = cool(model, phi, theta0, 1e3, theta_r0="equilibrium", t_eval=np.geomspace(1e-3, 1e3, 200))
    t_end = float(ref.t[np.argmax(ref.theta_t < 1e-3 * theta0)])
    times = np.concatenate(([0.0], np.geomspace(1e-3 * t_end, t_end, 8)))
    hom = cool(model, phi, theta0, t_end, theta_r0="equilibrium", t_eval=times)
    eq, st = build(model, [4, 4], 0.02, PeriodicBoundary(), phi, theta0, theta_r=hom.theta_r[0])
    res = FieldRun(eq, st, times, solver="rkl2", solver_options={"accuracy": 1e-8, "high_order": high_order}).run()
    np.testing.assert_allclose(res.stats["theta_t_mean_m2_s2"], hom.theta_t, rtol=1e-6)
    np.testing.assert_allclose(res.stats["theta_t_max_m2_s2"], hom.theta_t, rtol=1e-6)
    np.testing.assert_allclose(res.stats["theta_r_mean_m2_s2"], hom.theta_r, rtol=1e-6)


def test_fixed_step_guard_refuses_an_impossible_step():
    model = ModelI(MONO, restitution("const"), FRIC)
    rng = np.random.default_rng(0)
    eq, st = build(model, [16, 16], 0.01, PeriodicBoundary(), 0.2, lambda x, y: 1e-2 * (1 + 1e-3 * rng.random(x.shape)))
    bound = eq.explicit_rate_bound(1e-2, sink=False)
    dt = 1.01 * traits("rkl2").stability / bound  # beyond the most stages
    with pytest.raises(ParameterError, match="cannot be stable for the fixed-step 'rkl2' solver"):
        FieldRun(eq, st, [0.0, 10 * dt], solver="rkl2", solver_options={"adaptive": False, "dt": dt}).run()
    # the solver itself refuses a step beyond its max_stages (the guard bypassed)
    run = FieldRun(eq, st, [0.0, 1.0], solver="rkl2",
                   solver_options={"adaptive": False, "dt": 0.9 * stability_bound(10) / bound * 1.5, "max_stages": 10})
    run.driver.check = lambda *a: None
    with pytest.raises(SolverFailure, match="max_stages"):
        run.run()
    # a long fixed step within the stages is stable (40 stages at the start, fewer as the gas cools)
    dt = 0.9 * stability_bound(40) / bound
    out = FieldRun(eq, st, [0.0, 20 * dt], solver="rkl2", solver_options={"adaptive": False, "dt": dt}).run()
    assert np.all(out.final.data > 0) and 20 * 10 < out.info["solver_info"]["stages"] <= 20 * 40


def test_resume_is_bit_identical(tmp_path):
    model = ModelII(MONO, restitution("vdep"), FRIC)
    times = np.linspace(0.0, 2.0, 6)

    def run(out, **kw):
        out.mkdir(exist_ok=True)
        eq, st = build(model, [8, 8], 0.05, PeriodicBoundary(), 0.2, HOT, theta_r=2e-4)
        return FieldRun(eq, st, times, solver="rkl2", solver_options={"accuracy": 1e-4}, out_dir=out,
                        keep_snapshots=False, **kw)

    full = run(tmp_path / "a").run()
    with pytest.raises(RunInterrupted):
        run(tmp_path / "b", stop_after=3).run()
    resumed = run(tmp_path / "b").run(resume=True)
    np.testing.assert_array_equal(resumed.final.data, full.final.data)
    for k in full.stats:
        np.testing.assert_array_equal(resumed.stats[k], full.stats[k])


@pytest.mark.parametrize("uniform", [True, False], ids=["uniform", "varying-phi"])
@pytest.mark.parametrize("dims", [1, 2, 3])
def test_row_path_equals_the_flat_loop(dims, uniform):
    """The row kernels (psi written with each stage; the scalar conductances of uniform coefficients,
    or the faces' own with a varying phi) give the flat generic loop's RKL2 step to round-off, with
    thermal, Johnson-Jackson, periodic and adiabatic walls."""
    from continuum.steppers.rkl2.loop import grid_record, row_record
    from continuum.steppers.rkl2.stages import rkl2, rkl2_rows
    model = ModelI(MONO if dims == 2 else SPHERES, restitution("const"), FRIC)
    walls = [(ThermalWall(2e-3), JohnsonJacksonWall(0.7)), PeriodicBoundary(), (AdiabaticWall(), AdiabaticWall())][:dims]
    phi = 0.2 if uniform else (lambda *x: 0.15 + 0.1 * np.prod([np.sin(90 * xi + i) ** 2 for i, xi in enumerate(x)], axis=0))
    eq, st = build(model, [12, 7, 5][:dims], 0.02, walls, phi,
                   lambda *x: 1e-3 * np.prod([1 + 0.4 * np.cos(150 * xi + i) for i, xi in enumerate(x)], axis=0))
    G, vidx = grid_record(eq.problem, st.grid)
    assert G[10] == uniform  # the kernels under test
    rows, k, KR = row_record(st.grid, G)
    Y0 = np.zeros(int(np.prod([m + 2 for m in st.grid.shape])))
    Y0[vidx] = st.data.ravel()
    W = tuple(np.zeros(Y0.size) for _ in range(6))
    dt = 0.9 * stability_bound(9) / eq.explicit_rate_bound(float(st.data.max()), sink=False)
    for s in (2, 3, 9):
        flat = rkl2(Y0.copy(), dt, s, W, G)[vidx].copy()
        row = rkl2_rows(Y0.copy(), dt, s, W, G, rows, k, KR)[vidx].copy()
        assert np.max(np.abs(row - flat)) < 1e-13 * np.max(flat)
        assert np.max(np.abs(flat - st.data.ravel())) > 1e-3 * np.max(flat)  # the step changed the field



def _row_scene(dims):
    """A uniform-coefficient, constant-X scene with walls (the row sink's domain) and its records."""
    model = ModelI(MONO if dims == 2 else SPHERES, restitution("const"), FRIC)
    walls = [(ThermalWall(2e-3), JohnsonJacksonWall(0.7)), PeriodicBoundary(), (AdiabaticWall(), AdiabaticWall())][:dims]
    eq, st = build(model, [12, 7, 5][:dims], 0.02, walls, 0.2,
                   lambda *x: 1e-3 * np.prod([1 + 0.4 * np.cos(150 * xi + i) for i, xi in enumerate(x)], axis=0))
    G, vidx, S, F, _, _ = _rkc_records(eq, st)
    assert G[10] and eq.problem.b_const >= 0.0  # uniform coefficients, constant X: the row sink applies
    return eq, st, G, vidx, S[9], F, S[1], S


@pytest.mark.parametrize("dims", [1, 2, 3])
def test_row_sink_equals_the_indexed_sink(dims):
    """The vectorised constant-X sink (sink_rows) gives the indexed sink's values to round-off and
    the same (ok, max Theta', fastest rate); a zero, negative, infinite or NaN temperature on entry
    is flagged by both, wherever it sits."""
    from continuum.steppers.rkl2.sink import sink, sink_rows
    eq, st, G, vidx, rows, F, coef, S = _row_scene(dims)
    b, h, R = float(eq.problem.b_const), 0.3, np.zeros(vidx.size)
    out_rows, out_idx = np.zeros(F.size), np.zeros(F.size)
    ok_r, tmax_r, rate_r = sink_rows(F, out_rows, coef, b, h, rows)
    ok_i, tmax_i, rate_i = sink(F, R, out_idx, R.copy(), vidx, coef, eq.problem.sink, b, False, h)
    assert ok_r and ok_i
    assert np.max(np.abs(out_rows[vidx] / out_idx[vidx] - 1)) < 1e-15
    assert np.min(out_idx[vidx] / F[vidx]) < 0.9  # the step cooled the gas
    assert tmax_r == pytest.approx(tmax_i, rel=1e-15) and rate_r == pytest.approx(rate_i, rel=1e-15)
    for bad in (0.0, -1e-3, np.inf, np.nan):
        for pos in (vidx[0], vidx[vidx.size // 2], vidx[-1]):
            G2 = F.copy()
            G2[pos] = bad
            assert not sink_rows(G2, out_rows, coef, b, h, rows)[0], (bad, pos)
            assert not sink(G2, R, out_idx, R.copy(), vidx, coef, eq.problem.sink, b, False, h)[0], (bad, pos)


@pytest.mark.parametrize("dims", [1, 2])
def test_merged_half_steps_equal_two_strang_steps(dims):
    """With constant X the sink is the exact Haff flow, so the doubled step's two halves with the
    sinks where they meet merged (S(h/4) D S(h/2) D S(h/4)) equal two Strang half steps to round-off,
    with the same stages; a merged pair with a varying X would not (it is not used there)."""
    from continuum.steppers.rkl2.sink import strang
    eq, st, G, vidx, rows, F, coef, S = _row_scene(dims)
    n, m = F.size, vidx.size
    h = 0.9 * stability_bound(12) / eq.explicit_rate_bound(float(st.data.max()), sink=False)
    W = tuple(np.zeros(n) for _ in range(6))
    Y0, Rh, R, D = np.zeros(n), np.zeros(m), np.zeros(m), np.zeros(0)
    A, B = np.zeros(n), np.zeros(n)
    st1, s1, _, _ = strang(F.copy(), R, A, R.copy(), 0.5 * h, 0.25 * h, 0.25 * h, 0.0, Y0, Rh, W, G, S, D)
    st2, s2, _, _ = strang(A, R, B, R.copy(), 0.5 * h, 0.25 * h, 0.25 * h, 0.0, Y0, Rh, W, G, S, D)
    two = B[vidx].copy()
    A[:], B[:] = 0.0, 0.0
    st3, s3, _, tm = strang(F.copy(), R, A, R.copy(), 0.5 * h, 0.25 * h, 0.5 * h, 0.0, Y0, Rh, W, G, S, D)
    st4, s4, _, _ = strang(A, R, B, R.copy(), 0.5 * h, 0.0, 0.25 * h, tm, Y0, Rh, W, G, S, D)
    assert (st1, st2, st3, st4) == (0, 0, 0, 0) and (s1, s2) == (s3, s4) and s1 > 2
    assert np.max(np.abs(B[vidx] / two - 1)) < 1e-13
    assert np.max(np.abs(two / st.data.ravel() - 1)) > 1e-2  # the steps changed the field


def test_extrapolated_steps_are_more_accurate_and_positive():
    """estimator='extrapolated' keeps (4 F_half - F_full)/3 of each doubled step (Richardson's local
    extrapolation): the same steps, an error at least 10x smaller than the plain halves' (against
    DOP853 at rtol 1e-12), and a positive field."""
    model = ModelI(MONO, restitution("vdep"), FRIC)
    times = [0.0, 2.0]
    ref = _reference(model, times)
    out = {}
    for est in ("doubling", "extrapolated"):
        eq, st = _hot_spot(model)
        out[est] = FieldRun(eq, st, times, solver="rkl2", solver_options={"accuracy": 1e-5, "estimator": est}).run()
    err = {k: np.linalg.norm(v.final.data - ref) / np.linalg.norm(ref) for k, v in out.items()}
    assert err["extrapolated"] < 0.1 * err["doubling"], err
    assert np.all(out["extrapolated"].final.data > 0)


def _rkc_records(eq, st):
    """(G, vidx, S, F, R, W) of the solver's compiled loop for the state st (as make_stepper)."""
    from continuum.steppers.rkl2.loop import loop_record
    p = eq.problem
    G, vidx, S = loop_record(p, st.grid)
    F = np.zeros(int(np.prod([m + 2 for m in st.grid.shape])))
    F[vidx] = (st.data[0] if p.rotating else st.data).ravel()
    R = np.array(st.data[1], float).ravel() if p.rotating else np.zeros(vidx.size)
    return G, vidx, S, F, R, tuple(np.zeros(F.size) for _ in range(6))


@pytest.mark.parametrize("case", ["uniform", "varying-phi", "model-II"])
@pytest.mark.parametrize("dims", [1, 2, 3])
def test_rkc_rate_equals_the_numpy_rate(dims, case):
    """The rkc estimate's compiled rate (full_rate: U = Theta^{-1/2}, V = dU/dt, and dTheta_R/dt)
    equals the PDE's numpy evolution_rate (an independent implementation of the same equations) to
    round-off: the vectorised uniform, constant-X row path, the faces' own conductances with a
    varying phi, and Model II with e(v) (the closures' local rates, Theta_R), with walls."""
    from continuum.steppers.rkl2.rate import full_rate
    particles = MONO if dims == 2 else SPHERES
    model = (ModelII(particles, restitution("vdep"), FRIC) if case == "model-II"
             else ModelI(particles, restitution("const"), FRIC))
    walls = [(ThermalWall(2e-3), JohnsonJacksonWall(0.7)), PeriodicBoundary(), (AdiabaticWall(), AdiabaticWall())][:dims]
    phi = (0.2 if case != "varying-phi" else
           (lambda *x: 0.15 + 0.1 * np.prod([np.sin(90 * xi + i) ** 2 for i, xi in enumerate(x)], axis=0)))
    eq, st = build(model, [12, 7, 5][:dims], 0.02, walls, phi,
                   lambda *x: 1e-3 * np.prod([1 + 0.4 * np.cos(150 * xi + i) for i, xi in enumerate(x)], axis=0),
                   **({"theta_r": 3e-4} if case == "model-II" else {}))
    G, vidx, S, F, R, W = _rkc_records(eq, st)
    assert G[10] == (case != "varying-phi") and (S[3] >= 0.0) == (case != "model-II")  # the paths under test
    U, V, FR = np.zeros(F.size), np.zeros(F.size), np.zeros(R.size)
    full_rate(F, R, U, V, FR, W, G, S)
    rate = eq.evolution_rate(st)
    rt = (rate.data[0] if case == "model-II" else rate.data).ravel()
    theta = F[vidx]
    np.testing.assert_allclose(U[vidx], theta ** -0.5, rtol=1e-14)
    got = -2.0 * V[vidx] / U[vidx] ** 3
    assert np.max(np.abs(got - rt)) < 1e-11 * np.max(np.abs(rt)), np.max(np.abs(got - rt)) / np.max(np.abs(rt))
    assert np.max(np.abs(rt)) > 0  # a nonzero rate
    if case == "model-II":
        rr = rate.data[1].ravel()
        assert np.max(np.abs(FR - rr)) < 1e-11 * np.max(np.abs(rr))


def test_rkc_estimate_does_not_count_the_exact_haff_step():
    """On a uniform constant-X gas the Strang step is Haff's law exactly: the rkc estimate, taken in
    Theta^{-1/2} where that flow is linear, is round-off, while the same estimate in Theta itself
    (the plain RKC form) reads the flow's curvature as an error of ~(r dt)^3; a uniform run of the
    solver then grows its steps by the cap (4x) and meets Haff's law to round-off."""
    from continuum.steppers.rkl2.estimators import rkc_estimate
    from continuum.steppers.rkl2.rate import full_rate
    from continuum.steppers.rkl2.sink import strang
    model = ModelI(MONO, restitution("const"), FRIC)
    eq, st = build(model, [6, 6], 0.02, PeriodicBoundary(), 0.2, 1e-3)
    G, vidx, S, F, R, W = _rkc_records(eq, st)
    m = vidx.size
    b = float(eq.problem.b_const) * float(np.asarray(eq.problem.coef).flat[0])
    h = 1.0 / (b * math.sqrt(1e-3))  # one cooling time
    F1, R1, Y0, Rh = np.zeros(F.size), np.zeros(m), np.zeros(F.size), np.zeros(m)
    assert strang(F, R, F1, R1, h, 0.5 * h, 0.5 * h, 0.0, Y0, Rh, W, G, S, np.zeros(0))[0] == 0
    np.testing.assert_allclose(F1[vidx], 1e-3 / (1 + 0.5 * b * math.sqrt(1e-3) * h) ** 2, rtol=1e-13)
    U, V, U1, V1, FR = (np.zeros(F.size) for _ in range(5))
    full_rate(F, R, U, V, FR, W, G, S)
    full_rate(F1, R1, U1, V1, FR, W, G, S)
    est = rkc_estimate(F1, U, U1, V, V1, R, R1, FR, FR, h, S[9], False)
    assert est < 1e-13, est
    f0, f1 = -2 * V[vidx] / U[vidx] ** 3, -2 * V1[vidx] / U1[vidx] ** 3
    plain = np.abs((12 * (F[vidx] - F1[vidx]) + 6 * h * (f0 + f1)) / 15).max() / F1[vidx].max()
    assert plain > 1e-2, plain
    times = [0.0, 1e3 * h]
    out = FieldRun(eq, st, times, solver="rkl2").run()
    steps = out.info["solver_info"]["steps"]
    assert steps <= 12, steps  # 0.5 sqrt(1e-4) cooling times, then 4x per step, to 1000
    np.testing.assert_allclose(out.final.data, 1e-3 / (1 + 0.5 * b * math.sqrt(1e-3) * times[1]) ** 2, rtol=1e-12)


def _dp5_amplification(z, weights):
    """DP5's step of y' = z y from y = 1 with the given weights (row 6 of DP_A: fifth order)."""
    k = np.zeros(7, complex)
    for i in range(7):
        k[i] = z * (1.0 + (DP_A[i, :i] @ k[:i] if i else 0.0))
    return 1.0 + np.asarray(weights) @ k


def test_dp5_coefficients_are_fifth_order_with_a_fourth_order_estimate():
    """The Dormand-Prince tableau as written: local error O(z^6) of the fifth-order weights,
    O(z^5) of the embedded difference (DP_E), and |R(z)| <= 1 on [-DP5_STABILITY, 0] but not
    beyond (the stability limit that caps its steps)."""
    b = np.append(DP_A[6], 0.0)
    err = [abs(_dp5_amplification(z, b) - np.exp(z)) for z in (-0.1, -0.2)]
    assert abs(math.log2(err[1] / err[0]) - 6) < 0.1
    est = [abs(_dp5_amplification(z, DP_E) - 1.0) for z in (-0.05, -0.1)]  # the weights sum to 0
    assert abs(math.log2(est[1] / est[0]) - 5) < 0.1
    zs = -np.linspace(0.0, DP5_STABILITY, 2001)
    assert max(abs(_dp5_amplification(z, b)) for z in zs) <= 1 + 1e-9
    assert abs(_dp5_amplification(-1.002 * DP5_STABILITY, b)) > 1


def test_dp5_steps_where_they_are_cheaper_and_stay_within_the_setting():
    """With high_order (the default) each step is the cheaper per unit time of the RKL2 step and a
    DP5 step (at most its stability limit). At a loose setting the RKL2 super-steps are long and
    take most of the time (measured: 1 DP5 step of 12 at 1e-2, the error that of RKL2 alone); at a
    tight one on the 16^2 hot spot DP5 takes the steps (47 of 47 at 1e-6), for 5x less work and a
    1000x smaller error than RKL2 alone, within the setting's bound (accuracy x the cooling times
    elapsed), positive."""
    model = ModelI(MONO, restitution("vdep"), FRIC)
    times = [0.0, 2.0]
    ref = _reference(model, times)
    runs = {}
    for acc in (1e-2, 1e-6):
        for ho in (True, False):
            eq, st = _hot_spot(model)
            runs[acc, ho] = FieldRun(eq, st, times, solver="rkl2",
                                     solver_options={"accuracy": acc, "high_order": ho}).run()
    info = {k: v.info["solver_info"] for k, v in runs.items()}
    err = {k: np.linalg.norm(v.final.data - ref) / np.linalg.norm(ref) for k, v in runs.items()}
    assert info[1e-2, True]["dp5_steps"] <= 0.25 * info[1e-2, True]["steps"], info[1e-2, True]
    assert abs(err[1e-2, True] / err[1e-2, False] - 1) < 0.2, err
    assert info[1e-6, False]["dp5_steps"] == 0 == info[1e-2, False]["dp5_steps"]
    assert info[1e-6, True]["dp5_steps"] > 0.5 * info[1e-6, True]["steps"], info[1e-6, True]
    assert info[1e-6, True]["stages"] < info[1e-6, False]["stages"], info
    assert err[1e-6, True] < err[1e-6, False] and err[1e-6, True] < 1e-6 * 2 * math.log(10), err
    assert np.all(runs[1e-6, True].final.data > 0)


@pytest.mark.parametrize("dims", [1, 2, 3])
def test_dp5_step_is_fifth_order_on_the_hot_spot_and_exact_for_haff(dims):
    """One DP5 step of the compiled loop (dp5, in U = Theta^{-1/2}) on a field with walls in 1D, 2D
    and 3D: halving h divides its error against 64 substeps by ~2^6 (local error O(h^6)), and its
    embedded estimate is O(h^5); on a uniform constant-X gas it is Haff's law to round-off (the
    flow is linear in U)."""
    from continuum.steppers.rkl2.dp5 import dp5
    from continuum.steppers.rkl2.rate import full_rate
    model = ModelI(MONO if dims == 2 else SPHERES, restitution("const"), FRIC)
    walls = [(ThermalWall(2e-3), JohnsonJacksonWall(0.7)), PeriodicBoundary(), (AdiabaticWall(), AdiabaticWall())][:dims]

    def step(eq, st, h, n=1):
        G, vidx, S, F, R, W = _rkc_records(eq, st)
        z = lambda: np.zeros(F.size)  # noqa: E731
        U, V, U1, V1, Fst, Ust = z(), z(), z(), z(), z(), z()
        FR, FR1, Rst, R1 = (np.zeros(R.size) for _ in range(4))
        K2, KD = np.zeros((5, F.size)), np.zeros((5, R.size))
        F1, est = np.zeros(F.size), 0.0
        for _ in range(n):
            full_rate(F, R, U, V, FR, W, G, S)
            ok, est = dp5(F, R, U, V, FR, F1, R1, U1, V1, FR1, K2, KD, Fst, Rst, Ust, h / n, W, G, S)
            assert ok
            F, F1 = F1.copy(), F
        return F[vidx], est

    eq, st = build(model, [12, 8, 5][:dims], 0.02, walls, 0.2,
                   lambda *x: 1e-3 * (1 + 0.5 * np.cos(150 * x[0])
                                      * np.prod([1 + 0.3 * np.cos(200 * xi) for xi in x[1:]] or [1.0], axis=0)))
    rho = eq.explicit_rate_bound(1.5e-3, sink=False)
    errs, ests = [], []
    for h in (0.3 / rho, 0.15 / rho):
        one, est = step(eq, st, h)
        many, _ = step(eq, st, h, 64)
        errs.append(np.max(np.abs(one / many - 1)))
        ests.append(est)
    assert abs(math.log2(errs[0] / errs[1]) - 6) < 0.7, errs
    assert abs(math.log2(ests[0] / ests[1]) - 5) < 0.7, ests
    eq, st = build(model, [6, 6, 4][:dims], 0.02, PeriodicBoundary(), 0.2, 1e-3)
    b = float(eq.problem.b_const) * float(np.asarray(eq.problem.coef).flat[0])
    h = 3.0 / (b * math.sqrt(1e-3))
    one, est = step(eq, st, h)
    np.testing.assert_allclose(one, 1e-3 / (1 + 0.5 * b * math.sqrt(1e-3) * h) ** 2, rtol=1e-13)
    assert est < 1e-13
