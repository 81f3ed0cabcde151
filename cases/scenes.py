"""The inhomogeneous scenes of the continuum extension, each a short declaration.

Every scene is a function returning a :class:`continuum.scene.Scene`; ``granular-cooling
run NAME`` runs it (see :mod:`cases.cli`). Parameters the scene needs but no paper gives
(box size, hot-spot amplitude, wall restitution, ...) are keyword arguments with documented
defaults, each declared with its unit, valid range and help (cases._scene_params): the
``@scene`` decorator checks them on every call, and each becomes a command-line flag
(``theta_bg`` -> ``--theta-bg``, listed with its unit by ``granular-cooling run NAME --help``).
SI units.
"""

import math

import numpy as np

from cases._common import (DEFAULT_PHI, DEFAULT_THETA_T0, STEEL_A, STEEL_BETA0, STEEL_DENSITY_KG_M3,
                           STEEL_DIAMETER_M, STEEL_E0, STEEL_MU, STEEL_VA2_M2_S2)
from closures import ConstantRestitution, CoulombFriction, Particles, VelocityDependentRestitution
from closures.kinetic.exact import CLOSURES
from closures.models import REGISTRY as MODELS
from closures.conductivity import REGISTRY as _CONDUCTIVITY
from closures.transport import THEORIES as _THEORIES
from closures.radial_distribution import REGISTRY as _RADIAL
from closures.restitution import REGISTRY as _RESTITUTION
from closures.scales import haff_time, mean_free_path
from closures.walls import AdiabaticWall, JohnsonJacksonWall, PeriodicBoundary, ThermalWall
from continuum.scene import LEVELS, Scene, SceneParameterError

from ._scene_params import choice, duration, fraction, length, number, scene, temperature, whole

#: the restitution laws by name (closures.restitution's registry): "constant" and "velocity" with
#: the paper's steel values, any other registered law with its defaults
RESTITUTIONS = tuple(_RESTITUTION.names())

# -- the parameters every scene has ------------------------------------------------------------
Model = choice("kinetic-theory model", MODELS.names())
Restitution = choice("restitution law: constant (e = 0.9), velocity (e(v) of Eq. (1) with the paper's "
                     "steel values) or another registered law with its defaults", RESTITUTIONS)
Closure = choice("paper: e0 in theta_c and beta_f (the paper); exact: the per-collision e(v) there too "
                 "(Model I/II)", CLOSURES)
Radial = choice("radial distribution g0 at contact (closures.radial_distribution): torquato diverges at random "
                "close packing, carnahan-starling (3D) / henderson (2D) at phi = 1", tuple(_RADIAL.names()))
Conductivity = choice("conductivity closure (closures.conductivity), in place of the transport theory's",
                      tuple(_CONDUCTIVITY.names()), optional=True,
                      none_means="the transport theory's")
Transport = choice("transport theory (closures.theories): garzo-dufty (Garzo & Dufty "
                   "1999) or lun (Lun et al. 1984 in 3D, Enskog disks in 2D)", tuple(_THEORIES), optional=True,
                   none_means="garzo-dufty, or lun where its first Sonine fails (e_eff below about 0.4)")
Level = choice("model level", LEVELS, optional=True,
               none_means="the lowest that represents the scene: homogeneous, else hydrodynamic")
Cells = whole("cells per axis", lo=4)
Specularity = number("specularity coefficient of the Johnson-Jackson walls' partial slip (hydrodynamic level; "
                     "0: specular, 1: diffuse)", lo=0.0, hi=1.0, optional=True,
                     none_means="specular walls, no wall friction")
TEnd = duration("end time")
Phi2 = fraction("area fraction of the monolayer", 2)
Phi3 = fraction("volume fraction", 3)
#: phi passed to the Scene as it is: a number, or from Python a function of the cell coordinates
Phi2Field = fraction("area fraction of the monolayer", 2, field=True)
Phi3Field = fraction("volume fraction", 3, field=True)


def make_model(particles, model="model-i", restitution="constant", closure="paper", e=STEEL_E0,
               radial="torquato"):
    """A model of ``MODELS`` for steel-like collisions (e0 = 0.9, mu = 0.6, beta0 = 0.1).

    ``radial``: the g0 closure, by default Torquato's, which equals Carnahan-Starling (3D) or
    Henderson (2D) below freezing (phi < 0.49 / 0.69) and diverges at random close packing, so
    that a gas the flow compresses meets a diverging pressure instead of passing packing.

    ``closure``: "paper" (e0 in theta_c and beta_f, the paper) or "exact" (the per-collision
    e(v) there too, closures.kinetic.exact; Model I and Model II only).
    """
    if model not in MODELS:
        raise SceneParameterError("model", f"model must be one of {', '.join(MODELS.names())}, got {model!r}")
    if restitution not in _RESTITUTION:
        raise SceneParameterError("restitution", f"restitution must be one of {', '.join(_RESTITUTION.names())}, "
                                  f"got {restitution!r}")
    if closure not in CLOSURES:
        raise SceneParameterError("closure", f"closure must be one of {', '.join(CLOSURES)}, got {closure!r}")
    if restitution == "constant":
        r = ConstantRestitution(e)
    elif restitution == "velocity":
        r = VelocityDependentRestitution(STEEL_E0, STEEL_A, STEEL_VA2_M2_S2 ** 0.5)
    else:
        r = _RESTITUTION.create(restitution)
    friction = CoulombFriction(STEEL_MU, STEEL_BETA0)
    if model in ("model-i", "model-ii", "model-ii-sonine-qs"):
        return MODELS[model](particles, r, friction, closure=closure, radial=radial)
    if closure != "paper":
        raise SceneParameterError("closure", f"closure='exact' needs model 'model-i' or 'model-ii', got {model!r}")
    try:
        return MODELS[model](particles, r, friction, radial=radial)
    except ValueError as err:  # e.g. a fit of constant e with e(v)
        raise SceneParameterError("restitution", f"model {model!r} with restitution {restitution!r}: {err}") from None


def monolayer():
    return Particles.monolayer_spheres(STEEL_DIAMETER_M, STEEL_DENSITY_KG_M3)


def steel_spheres():
    return Particles(3, STEEL_DIAMETER_M, STEEL_DENSITY_KG_M3)


@scene
def hot_spot(model: Model = "model-i", restitution: Restitution = "constant", closure: Closure = "paper",
             radial: Radial = "torquato", conductivity: Conductivity = None, transport: Transport = None,
             cells: Cells = 64, t_end: TEnd = 10.0, length: length("side of the square box") = 0.1,
             theta_bg: temperature("background Theta_T0") = 2.5e-4,
             amplitude: number("excess of the spot: its centre starts at theta_bg (1 + amplitude)", lo=0.0) = 9.0,
             width: length("Gaussian width of the spot") = 0.01, phi: Phi2Field = DEFAULT_PHI, level: Level = None):
    """(a) A hot spot relaxing in a periodic 2D box of the steel monolayer.

    Theta_T0 = theta_bg (1 + amplitude exp(-r^2 / (2 width^2))) around the box centre. With the
    defaults (Model I, constant e, 64^2 cells) t_end = 10 s cools the background (the box corner)
    about 460-fold at the hydrodynamic level (130-fold at the conduction level, where the gas
    cannot move) and the mean Theta_T about 200-fold at both.
    """
    c = length / 2
    return Scene(
        conductivity=conductivity, transport=transport,
        name="hot_spot", description=__doc_line(hot_spot), model=make_model(monolayer(), model, restitution, closure, radial=radial),
        box=[(0.0, length)] * 2, cells=[cells] * 2, walls=PeriodicBoundary(), phi=phi,
        theta_t0=lambda x, y: theta_bg * (1 + amplitude * np.exp(-((x - c) ** 2 + (y - c) ** 2) / (2 * width ** 2))),
        t_end=t_end, min_feature=width, level=level)


@scene
def steel_cell(model: Model = "model-ii", restitution: Restitution = "velocity", closure: Closure = "paper",
             radial: Radial = "torquato", conductivity: Conductivity = None, transport: Transport = None,
               cells: whole("cells along x (along y: cells/4, at least 4)", lo=4) = 48, t_end: TEnd = 5.0,
               lx: length("width of the cell between the walls") = 0.1, ly: length("height of the cell (periodic)") = 0.025,
               theta_core: temperature("Theta_T0 in the middle of the cell") = 1e-3,
               wall_excess: number("excess at the walls: Theta_T0 there is about theta_core (1 + wall_excess)",
                                   lo=0.0) = 3.0,
               wall_width: length("decay length of the hot layer at the walls") = 0.01,
               e_w: number("restitution of the Johnson-Jackson walls", lo=0.0, hi=1.0, lo_open=True) = 0.9,
               specularity: Specularity = None, phi: Phi2Field = DEFAULT_PHI, level: Level = None):
    """(b) The steel-bead monolayer cell of Figs. 8-9 cooling between dissipative side walls.

    Hot near the vibrated side walls: Theta_T0 = theta_core (1 + wall_excess (exp(-x/w) +
    exp(-(lx-x)/w))); Johnson-Jackson walls (e_w; partial slip with ``specularity`` at the
    hydrodynamic level, specular without) at x = 0 and lx, periodic in y.
    """
    ny = max(4, cells // 4)
    return Scene(
        conductivity=conductivity, transport=transport,
        name="steel_cell", description=__doc_line(steel_cell), model=make_model(monolayer(), model, restitution, closure, radial=radial),
        box=[(0.0, lx), (0.0, ly)], cells=[cells, ny],
        walls=[JohnsonJacksonWall(e_w, specularity=specularity), PeriodicBoundary()], phi=phi,
        theta_t0=lambda x, y: theta_core * (1 + wall_excess * (np.exp(-x / wall_width) + np.exp(-(lx - x) / wall_width))),
        t_end=t_end, min_feature=wall_width, level=level)


@scene
def column(model: Model = "model-i", restitution: Restitution = "constant", closure: Closure = "paper",
             radial: Radial = "torquato", conductivity: Conductivity = None, transport: Transport = None,
           cells: Cells = 200, t_end: TEnd = 0.8, height: length("height of the column") = 0.05,
           theta_wall: temperature("temperature of the thermal wall at x = 0") = 1e-2,
           theta0: temperature("initial Theta_T0 of the gas", field=True) = 1e-3, phi: Phi3Field = 0.1,
           level: Level = None):
    """(c) A 1D column of steel spheres between a thermal wall (x = 0) and an adiabatic one.

    The wall at theta_wall heats the gas next to it. At the hydrodynamic level the heated layer
    expands and pushes the rest of the gas against the adiabatic wall, where it cools faster and
    compacts (the frozen-phi conduction level misses all of this). With the defaults the densest
    cell reaches phi = 0.38 at t_end = 0.8 s (0.36 with --transport lun); with Lun's transport it
    reached random close packing (0.64) at about 1.4 s, where kinetic theory no longer holds and
    the step falls with the diverging g0 (from phi = 0.3 the plug packed within 0.5 s; measured at
    100 cells). The default 200 cells: Garzo-Dufty's density-gradient heat flux needs them where the
    plug steepens (mean Theta_T at 100 cells 6.6e-3 from 400, at 200 cells 1.4e-3).
    """
    return Scene(
        conductivity=conductivity, transport=transport,
        name="column", description=__doc_line(column), model=make_model(steel_spheres(), model, restitution, closure, radial=radial),
        box=[(0.0, height)], cells=[cells], walls=[(ThermalWall(theta_wall), AdiabaticWall())],
        phi=phi, theta_t0=theta0, t_end=t_end, frame_spacing="linear", level=level)


@scene
def box_3d(model: Model = "model-ii", restitution: Restitution = "constant", closure: Closure = "paper",
             radial: Radial = "torquato", conductivity: Conductivity = None, transport: Transport = None,
           cells: Cells = 16, t_end: TEnd = 5.0, length: length("side of the cube") = 0.04,
           phi_bottom: fraction("volume fraction at z = 0", 3) = 0.4,
           phi_top: fraction("volume fraction at z = length", 3) = 0.1,
           theta0: temperature("initial Theta_T0", field=True) = 2.5e-3, level: Level = None):
    """(d) A closed 3D box of steel spheres with a density gradient along z.

    phi falls linearly from phi_bottom to phi_top; the dense bottom cools faster, and heat
    flows down from the dilute top.
    """
    return Scene(
        conductivity=conductivity, transport=transport,
        name="box_3d", description=__doc_line(box_3d), model=make_model(steel_spheres(), model, restitution, closure, radial=radial),
        box=[(0.0, length)] * 3, cells=[cells] * 3, walls=AdiabaticWall(),
        phi=lambda x, y, z: phi_bottom + (phi_top - phi_bottom) * z / length, theta_t0=theta0, t_end=t_end,
        level=level)


@scene
def uniform_box(model: Model = "model-ii", restitution: Restitution = "velocity", closure: Closure = "paper",
             radial: Radial = "torquato", conductivity: Conductivity = None, transport: Transport = None,
                cells: Cells = 16, t_end: TEnd = 5.0, length: length("side of the square box") = 0.05,
                theta0: temperature("initial Theta_T0", field=True) = 2.5e-3, phi: Phi2Field = DEFAULT_PHI,
                level: Level = None):
    """A uniform periodic monolayer: homogeneous, so it runs the homogeneous solver unless forced."""
    return Scene(
        conductivity=conductivity, transport=transport,
        name="uniform_box", description=__doc_line(uniform_box), model=make_model(monolayer(), model, restitution, closure, radial=radial),
        box=[(0.0, length)] * 2, cells=[cells] * 2, walls=PeriodicBoundary(), phi=phi, theta_t0=theta0,
        t_end=t_end, level=level)


@scene
def hot_slab(model: Model = "classical", restitution: Restitution = "constant", closure: Closure = "paper",
             radial: Radial = "torquato", conductivity: Conductivity = None, transport: Transport = None,
             cells: Cells = 128, t_end: duration("end time", optional=True,
                                                 none_means="1.5 Haff times of the cold gas") = None,
             phi: Phi3 = 0.05, theta_cold: temperature("Theta_T0 of the cold gas") = DEFAULT_THETA_T0,
             hot_factor: number("Theta_T0 of the slab over theta_cold", lo=0.0, lo_open=True) = 4.0,
             slab_fraction: number("width of the slab over the box", lo=0.0, hi=1.0, lo_open=True, hi_open=True) = 0.25,
             mean_free_paths: number("box length in Enskog mean free paths", lo=0.0, lo_open=True) = 70.0,
             e: number("constant normal restitution", lo=0.0, hi=1.0, lo_open=True) = 0.9, level: Level = None):
    """A hot slab in a cold gas at uniform density (1D periodic, 3D steel spheres, e = 0.9).

    The slab (``slab_fraction`` of the box, ``hot_factor`` times hotter) starts at the pressure of
    its temperature: it expands, compresses the cold gas, which then cools faster. The box is
    ``mean_free_paths`` Enskog mean free paths long (70: the particle simulation of docs/design.md
    section 2); ``t_end`` defaults to 1.5 Haff times t0 of the cold gas.
    """
    particles = steel_spheres()
    m = make_model(particles, model, restitution, closure, e=e, radial=radial)
    length = mean_free_paths * mean_free_path(m, phi)
    if t_end is None:
        t_end = 1.5 * haff_time(m, phi, theta_cold)
        if not math.isfinite(t_end) and e == 1.0:
            raise SceneParameterError("e", f"hot_slab: e = {e:g} makes the grains elastic: the gas does not cool, "
                                      "and the default t_end (1.5 Haff times) is infinite; give {t_end=...} [s]")
    lo, hi = 0.5 * length * (1.0 - slab_fraction), 0.5 * length * (1.0 + slab_fraction)
    return Scene(
        conductivity=conductivity, transport=transport,
        name="hot_slab", description=__doc_line(hot_slab), model=m, box=[(0.0, length)], cells=[cells],
        walls=PeriodicBoundary(), phi=phi,
        theta_t0=lambda x: theta_cold * np.where((x > lo) & (x < hi), hot_factor, 1.0),
        t_end=t_end, frame_spacing="linear", min_feature=min(slab_fraction, 1.0 - slab_fraction) * length,
        level=level)


#: the time accuracy of the mesh scenes (round_cell, cylinder_3d) on the FEniCSx backend: a step
#: error well below their mesh's (1.1e-3 and 1.5 % in the mean Theta_T) at a third of the steps of
#: the backend's default 1e-4 (docs/fenicsx.md, "Defaults")
MESH_SCENE_ACCURACY = 1e-3


@scene
def round_cell(model: Model = "model-i", restitution: Restitution = "velocity", closure: Closure = "paper",
               radial: Radial = "torquato", conductivity: Conductivity = None, transport: Transport = None,
               radius: length("radius of the round cell") = 0.02,
               h: length("mesh size (the triangles' edge, gmsh)") = 0.002,
               t_end: TEnd = 0.2, theta0: temperature("initial Theta_T0 (uniform)", field=True) = DEFAULT_THETA_T0,
               e_w: number("restitution of the bead-rim collisions (Johnson-Jackson rim)", lo=0.0, hi=1.0,
                           lo_open=True) = 0.9,
               specularity: Specularity = None, phi: Phi2Field = DEFAULT_PHI, level: Level = None):
    """The steel monolayer of the main case (Figs. 8-9) cooling in a round cell with a dissipative rim.

    The particles and model of cases/steel_monolayer.py's Fig. 9 run (2 mm steel beads, phi = 0.2,
    Theta_T0 = 2.5e-3 m^2/s^2, e(v) of Eq. (1), Model I) in a disk of ``radius`` R, starting
    uniform. The rim is a Johnson-Jackson wall (``e_w``; with ``specularity`` its partial slip, without
    it specular): in the experiment the cell stops being
    vibrated when the free cooling starts, so its rim is a passive wall that the beads hit
    inelastically and that takes energy out of the gas (a sink proportional to (1 - e_w^2)
    Theta^{3/2}); a thermal wall would hold the rim at a fixed temperature and feed a gas colder
    than it, which is a still-vibrated cell, not free cooling. So the gas cools everywhere (Haff)
    and faster next to the rim, and heat flows outwards from the centre.

    Hydrodynamic level by default (the rim's cooling is a pressure difference that moves the gas
    to the rim, where it densifies), on the FEniCSx backend: cell-centred finite volumes on gmsh's
    triangles of size ``h`` (continuum.backends.fenicsx.hydro). With the defaults (R = 2 cm, h = 2 mm,
    about 760 triangles, t_end = 0.2 s, about one Haff time) the mean Theta_T at t_end is
    4.1029e-4 m^2/s^2 against 4.0961e-4 and 4.0918e-4 at h = 1 and 0.5 mm (observed order 0.7,
    about 0.45 % above the extrapolated value) and the coldest value (at the rim) about 2.6 % above
    its extrapolation (the time step's share: 1.5e-7 in the mean against a 4x shorter step); the
    hydrodynamic level's mean is 1.2 % below the conduction level's
    (``level="conduction"``: phi frozen, P1, BDF2; its time-step accuracy MESH_SCENE_ACCURACY, 1e-3,
    keeps its mean within 3.5e-4 of the backend's default 1e-4, below its mesh error 1.1e-3).
    """
    from continuum.backends.fenicsx.meshes import DiskMesh

    return Scene(
        conductivity=conductivity, transport=transport, name="round_cell", description=__doc_line(round_cell),
        model=make_model(monolayer(), model, restitution, closure, radial=radial), box=None, cells=None,
        walls={"rim": JohnsonJacksonWall(e_w, specularity=specularity)}, phi=phi, theta_t0=theta0, t_end=t_end, n_frames=21,
        frame_spacing="linear", level=level, mesh=DiskMesh(radius, h),
        solver_options=_mesh_scene_options(level))


@scene
def cylinder_3d(model: Model = "model-i", restitution: Restitution = "constant", closure: Closure = "paper",
                radial: Radial = "torquato", conductivity: Conductivity = None, transport: Transport = None,
                radius: length("radius of the cylinder") = 0.02, height: length("height of the cylinder") = 0.04,
                h: length("mesh size (the tetrahedra's edge, gmsh)") = 0.0025,
                t_end: TEnd = 0.2, theta0: temperature("initial Theta_T0 (uniform)", field=True) = DEFAULT_THETA_T0,
                theta_bottom: temperature("temperature of the vibrated bottom (a thermal wall)") = DEFAULT_THETA_T0,
                e_w: number("restitution of the side and top walls (Johnson-Jackson)", lo=0.0, hi=1.0,
                            lo_open=True) = 0.9,
                specularity: Specularity = None, phi: Phi3Field = 0.1, level: Level = None):
    """3D steel spheres in a cylinder with a vibrated bottom and dissipative side and top walls.

    2 mm steel spheres (phi = 0.1, e = 0.9, Model I) in a cylinder of ``radius`` and ``height``
    (axis z), starting uniform at theta0. The bottom is vibrated: a thermal wall at theta_bottom
    (a vibrating wall feeds the gas next to it at about the temperature its motion sets, here
    that of the start); the side and top walls are passive Johnson-Jackson walls (``e_w``;
    ``specularity`` as in round_cell). The
    bulk cools, the bottom keeps its layer warm and heat flows up from it.

    Hydrodynamic level by default (the warm bottom layer expands, the cold top densifies), on the
    FEniCSx backend: cell-centred finite volumes on tetrahedra of size ``h``. At the default h = R/8 =
    2.5 mm (about 15 500 tetrahedra) the mean Theta_T at t_end is 7.1206e-4 m^2/s^2
    against 7.1339e-4 at h = 5 mm (0.19 % apart); the coldest cell (7 % of the mean state's
    temperature difference to the bottom) is 3.25e-4 against 3.69e-4, so the coldest value is not
    converged at the default mesh (12 % between the two). ``level="conduction"`` (phi frozen, P1
    tetrahedra, BDF2) puts its mean within about 1.5 % of its converged value at h = 2.5 mm
    (h = 5, 2.5, 1.25 mm: 7.664, 7.435, 7.360e-4 m^2/s^2), its time step at MESH_SCENE_ACCURACY
    (1e-3) 1.4e-4 from the backend's default in the mean; on the axis as a 1D scene it differs from
    the hydrodynamic level by 1.8 % in the mean and 2.6 % in the coldest value.
    """
    from continuum.backends.fenicsx.meshes import CylinderMesh

    return Scene(
        conductivity=conductivity, transport=transport, name="cylinder_3d", description=__doc_line(cylinder_3d),
        model=make_model(steel_spheres(), model, restitution, closure, radial=radial), box=None, cells=None,
        walls={"side": JohnsonJacksonWall(e_w, specularity=specularity), "bottom": ThermalWall(theta_bottom),
               "top": JohnsonJacksonWall(e_w, specularity=specularity)},
        phi=phi, theta_t0=theta0, t_end=t_end, n_frames=21, frame_spacing="linear", level=level,
        mesh=CylinderMesh(radius, height, h), solver_options=_mesh_scene_options(level))


def _mesh_scene_options(level):
    """The mesh scenes' solver options: the conduction level's time-step accuracy
    (MESH_SCENE_ACCURACY, a global relative error), none at the hydrodynamic level (its adaptive
    step is set by the acoustic CFL)."""
    return {"accuracy": MESH_SCENE_ACCURACY} if level == "conduction" else {}


#: the parameters that set each scene's box (the command line names them when the box is refused)
for _f, _names in ((hot_spot, ("length",)), (steel_cell, ("lx", "ly")), (column, ("height",)),
                   (box_3d, ("length",)), (uniform_box, ("length",)), (hot_slab, ("mean_free_paths",)),
                   (round_cell, ("radius",)), (cylinder_3d, ("radius", "height"))):
    _f.box_parameters = _names


def _random_velocity(shape_axes, length, amplitude, seed, k_max=6):
    """A smooth random velocity field [m/s]: Fourier modes up to |k| = k_max 2 pi/L with random
    phases and amplitudes, scaled to an rms of ``amplitude`` per component. Every evaluation
    draws the same modes (the generator starts from ``seed`` at each call): the scene's initial
    state does not depend on how often it was evaluated before the run."""
    nd = len(shape_axes)

    def field(*x):
        rng = np.random.default_rng(seed)
        out = np.zeros((nd,) + x[0].shape)
        for c in range(nd):
            for _ in range(24):
                kv = rng.integers(-k_max, k_max + 1, nd)
                if not kv.any():
                    continue
                arg = sum(2 * np.pi * kv[a] * x[a] / length for a in range(nd))
                out[c] += rng.normal() * np.cos(arg + rng.uniform(0, 2 * np.pi))
            out[c] -= out[c].mean()
            rms = np.sqrt(np.mean(out[c] ** 2))
            out[c] *= amplitude / rms if rms > 0 else 0.0
        return out
    return field


#: the clustering scenes' default end time in Haff times of the initial state (clustering_2d's docstring)
CLUSTER_HAFF_TIMES = 400.0


@scene
def clustering_2d(model: Model = "model-i", restitution: Restitution = "constant", closure: Closure = "paper",
             radial: Radial = "torquato", conductivity: Conductivity = None, transport: Transport = None,
                  cells: Cells = 128,
                  t_end: duration("end time", optional=True, none_means="400 Haff times") = None,
                  phi: Phi2 = DEFAULT_PHI, theta0: temperature("initial Theta_T0") = DEFAULT_THETA_T0,
                  length: length("side of the box", optional=True,
                                 none_means="4 times the larger critical length") = None,
                  noise: number("rms initial velocity over sqrt(theta0)", lo=0.0) = 0.05,
                  seed: whole("seed of the random initial velocity") = 1, level: Level = None):
    """The steel monolayer in a periodic box larger than its critical size, from small random
    velocities: the homogeneous cooling state is unstable, clusters and vortices form.

    ``length`` defaults to 4 times the larger critical length (shear and heat modes,
    closures.stability); ``noise``: rms initial velocity over sqrt(Theta0); ``t_end``: 400 Haff times
    (CLUSTER_HAFF_TIMES), long enough for clusters: the homogeneous cooling state's instability grows
    in the gas's own clock, ln(1 + t/t0), so clusters need decades of cooling, not a few Haff
    times (at 128^2 the variance of phi ends about 1000 times its level after the acoustic
    transient, max/min phi about 15; at 40 Haff times only tenfold, max/min 1.7).
    """
    particles = monolayer()
    m = make_model(particles, model, restitution, closure, radial=radial)
    if length is None:
        length = 4.0 * _critical_length(m, phi, conductivity, transport)
    if t_end is None:
        t_end = CLUSTER_HAFF_TIMES * haff_time(m, phi, theta0)
    return Scene(
        conductivity=conductivity, transport=transport,
        name="clustering_2d", description=__doc_line(clustering_2d), model=m, box=[(0.0, length)] * 2,
        cells=[cells] * 2, walls=PeriodicBoundary(), phi=phi, theta_t0=theta0, t_end=t_end,
        velocity0=_random_velocity((0, 1), length, noise * theta0 ** 0.5, seed), level=level)


@scene
def clustering_3d(model: Model = "model-i", restitution: Restitution = "constant", closure: Closure = "paper",
             radial: Radial = "torquato", conductivity: Conductivity = None, transport: Transport = None,
                  cells: Cells = 48,
                  t_end: duration("end time", optional=True, none_means="400 Haff times") = None,
                  phi: Phi3 = 0.1, theta0: temperature("initial Theta_T0") = DEFAULT_THETA_T0,
                  length: length("side of the cube", optional=True,
                                 none_means="4 times the larger critical length") = None,
                  noise: number("rms initial velocity over sqrt(theta0)", lo=0.0) = 0.05,
                  seed: whole("seed of the random initial velocity") = 1, level: Level = None):
    """3D steel spheres in a periodic cube larger than its critical size, from small random
    velocities: clustering in three dimensions (defaults as clustering_2d; phi = 0.1; the default
    48^3 cells, two mean free paths each, end at max/min phi about 19, the variance of phi about
    700 times its level after the acoustic transient, the statistics within 0.9 % (mean Theta_T),
    4 % (var phi; 9 % at worst over the run) and 5 % (the time to tenfold var phi) of 64^3:
    benchmarks/clustering_default_accuracy.py)."""
    particles = steel_spheres()
    m = make_model(particles, model, restitution, closure, radial=radial)
    if length is None:
        length = 4.0 * _critical_length(m, phi, conductivity, transport)
    if t_end is None:
        t_end = CLUSTER_HAFF_TIMES * haff_time(m, phi, theta0)
    return Scene(
        conductivity=conductivity, transport=transport,
        name="clustering_3d", description=__doc_line(clustering_3d), model=m, box=[(0.0, length)] * 3,
        cells=[cells] * 3, walls=PeriodicBoundary(), phi=phi, theta_t0=theta0, t_end=t_end,
        velocity0=_random_velocity((0, 1, 2), length, noise * theta0 ** 0.5, seed), level=level)


clustering_2d.box_parameters = clustering_3d.box_parameters = ("length",)


def _critical_length(model, phi, conductivity, theory):
    """The larger of the critical lengths of the shear and heat modes (closures.stability) [m] with
    the scene's transport (a theory name or None: closures.transport's default)."""
    try:
        from closures.stability import critical_lengths
        from closures.transport import transport_for_model
    except ImportError:  # pragma: no cover
        return 200.0 * model.particles.diameter
    return max(critical_lengths(model, transport_for_model(model, conductivity, theory=theory), phi))


def __doc_line(f):
    return " ".join(f.__doc__.split("\n\n")[0].split())


SCENES = {"hot_spot": hot_spot, "steel_cell": steel_cell, "column": column, "box_3d": box_3d,
          "uniform_box": uniform_box, "hot_slab": hot_slab, "clustering_2d": clustering_2d,
          "clustering_3d": clustering_3d, "round_cell": round_cell, "cylinder_3d": cylinder_3d}
