"""The spatial DSMC (continuum/dsmc/spatial.py) against exact invariants, the homogeneous DSMC,
its walls, and bad input."""

import math

import numpy as np
import pytest

from closures import ConstantRestitution, CoulombFriction, Particles
from closures.kinetic.dsmc_formulas import enskog_collision_frequency
from closures.walls import JohnsonJacksonWall, NoSlipWall, PeriodicBoundary, SpecularWall, ThermalWall
from continuum.dsmc import simulate as homogeneous
from continuum.dsmc.spatial import ensemble, initial_state, simulate

TH0 = 1e-2
D = 1e-3


def particles(dim):
    return Particles(dim=dim, diameter=D, density=2500.0)


BOXES = [(3, [0.01]), (3, [0.006, 0.004]), (3, [0.004, 0.004, 0.004]), (2, [0.01]), (2, [0.006, 0.005])]


@pytest.mark.parametrize("dim,box", BOXES)
@pytest.mark.parametrize("rough", [False, True])
def test_periodic_elastic_conserves_momentum_and_energy(dim, box, rough):
    """e = 1 (smooth, or perfectly rough with beta0 = 1): every collision conserves momentum and
    energy, and periodic streaming changes neither; Enskog partners in other cells included."""
    p = particles(dim)
    fric = CoulombFriction(1e6, 1.0) if rough else None
    om = enskog_collision_frequency(p, 0.2, TH0)
    cells = [max(2, int(b / D)) for b in box]  # cells of about d: many partners in other cells
    r = simulate(p, ConstantRestitution(1.0), fric, phi=0.2, box=box, cells=cells,
                 t_eval=[0, 3 / om], n_particles=3000, theta_t0=TH0, theta_r0=TH0 if rough else 0.0,
                 seed=2)
    assert r.info["collisions"] > 3000
    np.testing.assert_allclose(r.energy[-1], r.energy[0], rtol=1e-12)
    scale = math.sqrt(TH0) * math.sqrt(r.n_particles)
    assert np.all(np.abs(r.momentum[-1] - r.momentum[0]) < 1e-12 * scale)
    if rough:  # spin and translation exchange energy
        assert abs(np.nanmean(r.theta_r[-1]) / TH0 - 1) > 1e-3


def _cooling(sim_kwargs, t, seeds, n):
    """Theta_T(t) of the spatial DSMC (mean, s.e. over seeds) of a uniform gas, mass-weighted."""
    out = []
    for s in seeds:
        r = simulate(t_eval=t, n_particles=n, seed=s, **sim_kwargs)
        w = r.samples.reshape(len(t), -1)
        out.append(np.nansum(r.theta_t.reshape(len(t), -1) * w, axis=1) / w.sum(axis=1))
    out = np.array(out)
    return out.mean(axis=0), out.std(axis=0, ddof=1) / math.sqrt(len(seeds))


@pytest.mark.parametrize("dim", [2, 3])
def test_one_cell_cools_as_the_homogeneous_dsmc(dim):
    """One periodic cell is the homogeneous DSMC (same pair rate, same collision map): Theta_T
    after a tenfold cooling agrees within the seeds' statistical error, for any time step; four
    cells of 2.5 mean free paths (Enskog partners across cells) cool the same."""
    p = particles(dim)
    rest = ConstantRestitution(0.7)
    om = enskog_collision_frequency(p, 0.1, TH0)
    t = np.array([0.0, 10 / om, 40 / om])
    n, seeds = 20_000, range(4)
    hom = np.array([homogeneous(p, rest, None, phi=0.1, theta_t0=TH0, t_eval=t, n_particles=n,
                                seed=s).theta_t for s in seeds])
    hm, hs = hom.mean(axis=0), hom.std(axis=0, ddof=1) / 2
    assert hm[-1] < 0.2 * TH0
    lam = D / (6 * math.sqrt(2) * 0.1 * 1.33) if dim == 3 else math.pi * D / (8 * math.sqrt(2) * 0.1 * 1.13)
    for cells, box, dt in (([1], [0.01], 0.5 / om), ([1], [0.01], 2.5 / om), ([4], [10 * lam], 0.2 / om)):
        kw = dict(particles=p, restitution=rest, phi=0.1, box=box, cells=cells, theta_t0=TH0, dt=dt)
        sm, ss = _cooling(kw, t, seeds, n)
        assert abs(sm[-1] - hm[-1]) < 4 * math.hypot(ss[-1], hs[-1]), (cells, dt * om, sm, hm)
        assert abs(sm[-1] / hm[-1] - 1) < 0.02


@pytest.mark.parametrize("dim,box", [(3, [0.006, 0.005]), (2, [0.01]), (2, [0.006, 0.006])])
def test_specular_walls_conserve_energy(dim, box):
    p = particles(dim)
    om = enskog_collision_frequency(p, 0.1, TH0)
    walls = [SpecularWall()] * len(box)
    r = simulate(p, ConstantRestitution(1.0), None, phi=0.1, box=box, cells=[4] * len(box),
                 walls=walls, t_eval=[0, 5 / om, 10 / om], n_particles=3000, theta_t0=TH0, seed=4)
    np.testing.assert_allclose(r.energy, r.energy[0], rtol=1e-12)
    x = r.state[:, :len(box)]
    assert np.all(x >= 0) and np.all(x <= np.array(box))
    assert np.all(r.wall_energy == 0.0)


def test_thermal_walls_relax_an_elastic_gas_to_the_wall_temperature():
    """Two walls at Theta_w = 2 Theta_0 (1D box of 4 mean free paths, elastic smooth spheres): the
    gas ends at Theta_T = Theta_R = Theta_w (spins only through the walls) and the energy the
    walls gave is the gas's gain."""
    p = particles(3)
    tw = 2 * TH0
    om = enskog_collision_frequency(p, 0.05, TH0)
    lam = D / (6 * math.sqrt(2) * 0.05 * 1.14)
    r = simulate(p, ConstantRestitution(1.0), None, phi=0.05, box=[4 * lam], cells=[8],
                 walls=[ThermalWall(tw)], t_eval=[0, 150 / om, 300 / om], window=100 / om,
                 n_particles=4000, theta_t0=TH0, seed=5)
    w = r.samples[-1]
    assert abs(np.sum(r.theta_t[-1] * w) / w.sum() / tw - 1) < 0.01
    assert abs(np.sum(r.theta_r[-1] * w) / w.sum() / tw - 1) < 0.02
    np.testing.assert_allclose(r.energy[-1] - r.energy[0], r.wall_energy[-1], rtol=1e-9)


def test_fields_of_a_uniform_gas_and_the_ensemble():
    p = particles(3)
    om = enskog_collision_frequency(p, 0.1, TH0)
    ens = ensemble(range(3), particles=p, restitution=ConstantRestitution(1.0), phi=0.1,
                   box=[0.01, 0.01], cells=[4, 2], t_eval=[0, 2 / om], window=1 / om,
                   n_particles=8000, theta_t0=TH0)
    assert ens.mean["phi"].shape == (2, 4, 2) and ens.mean["u"].shape == (2, 4, 2, 3)
    # the cells' counts add up to the particles: mean phi is phi0 exactly
    np.testing.assert_allclose(ens.mean["phi"].mean(axis=(1, 2)), 0.1, rtol=1e-12)
    # one snapshot of N_c = 1000 particles: s.e. of Theta_T is Theta sqrt(2/(3 N_c)) per run (the
    # window's steps are correlated, so at most that), of phi phi0/sqrt(N_c)
    for name, value, rel in (("theta_t", TH0, math.sqrt(2 / 3000)), ("phi", 0.1, math.sqrt(1 / 1000))):
        m, s = ens.mean[name][-1], ens.sem[name][-1]
        assert np.all(np.abs(m - value) < 4 * rel * value / math.sqrt(3)), name
        assert 0.05 < np.median(s) / (rel * value / math.sqrt(3)) < 2, name
    run = ens.runs[0]  # the window averages its steps: 1/omega is 2 default steps of 0.5/omega
    assert run.info["dt"] * om == pytest.approx(0.5)
    assert run.samples[-1].sum() == 8000 * 2 and run.samples[0].sum() == 8000


def test_initial_profiles():
    p = particles(3)
    k = 2 * math.pi / 0.01
    rows = initial_state(p, [0.01], 50_000, TH0, seed=1,
                         density=lambda x: 0.5 * (1 + np.cos(k * x[:, 0])),
                         velocity=lambda x: np.stack([0 * x[:, 0], 0.1 * np.sin(k * x[:, 0]),
                                                      0 * x[:, 0]], axis=1))
    x = rows[:, 0]
    assert abs(np.mean(np.cos(k * x)) - 0.5) < 0.01  # density 1 + cos: <cos> = 1/2
    assert abs(2 * np.mean(rows[:, 4] * np.sin(k * x)) / 0.1 - 1) < 0.03  # <sin^2> = 1/2 also with 1 + cos


def test_seeded_reproducible():
    p = particles(2)
    kw = dict(phi=0.2, box=[0.01], cells=[5], t_eval=[0, 0.05], n_particles=2000, theta_t0=TH0)
    a = simulate(p, ConstantRestitution(0.9), None, seed=3, **kw)
    b = simulate(p, ConstantRestitution(0.9), None, seed=3, **kw)
    np.testing.assert_array_equal(a.theta_t, b.theta_t)
    np.testing.assert_array_equal(a.state, b.state)


@pytest.mark.parametrize("kw,name", [
    (dict(box=[0.01, 0.01, 0.01, 0.01]), "box"), (dict(box=[-1.0]), "box"),
    (dict(box=[(0.01, 0.0)]), "box"), (dict(cells=[0]), "cells"), (dict(cells=[2, 2]), "cells"),
    (dict(cells=[2.5]), "cells"), (dict(walls=[(PeriodicBoundary(), SpecularWall())]), "walls"),
    (dict(walls=[NoSlipWall()]), "walls"), (dict(walls=[JohnsonJacksonWall(0.9)]), "walls"),
    (dict(walls=[SpecularWall(), SpecularWall()]), "walls"), (dict(phi=0.7), "phi"),
    (dict(phi=0.0), "phi"), (dict(t_eval=[0.1, 0.0]), "t_eval"), (dict(t_eval=[-1.0]), "t_eval"),
    (dict(window=-1.0), "window"), (dict(dt=0.0), "dt"), (dict(dt_factor=-1.0), "dt_factor"),
    (dict(n_particles=1), "n_particles"), (dict(seed=-1), "seed"), (dict(closure="approx"), "closure"),
    (dict(theta_t0=-1.0), "theta_t0"), (dict(theta_t0=None), "theta_t0"),
    (dict(theta_t0=None, state=np.zeros((5, 4))), "state"),
    (dict(theta_t0=None, state=np.full((5, 9), 1.0)), "state"),
])
def test_bad_input_is_one_line_naming_the_parameter(kw, name):
    from continuum.errors import ParameterError

    args = dict(phi=0.1, box=[0.01], cells=[2], t_eval=[0.0, 0.01], n_particles=100, theta_t0=TH0)
    args.update(kw)
    with pytest.raises(ParameterError, match=name) as err:
        simulate(particles(3), ConstantRestitution(0.9), None, **args)
    assert "\n" not in str(err.value) and err.value.parameter == name
