"""The models' compiled sink: the homogeneous rates at one point, for solvers' inner loops.

One kernel serves every model. The model supplies its kernel arguments, a typed record
(:class:`SinkArgs`, from ``model.kernel_args()``) that nests the records of its restitution law,
its radial distribution and, with ``closure="exact"``, its exact-closure tables; the solver
supplies, per cell, the collision coefficient ``coef = phi g0(phi) / (d sqrt(pi))`` [1/m]
(:func:`collision_coefficient_kernel`). Then
    dTheta_T/dt = -(2/N) c_n X coef Theta_T^{3/2},  dTheta_R/dt = -(2/N_r) c_t B_R coef Theta_T^{3/2}
with X = [1 - e^2]_M(Theta_T) + x_add (+ (c_t/c_n) B_T for Model II or Model I's exact closure),
the equations of ``Model.rates`` (closures.models, Eqs. 19-27) written with the compiled formulas
of closures.restitution (the law's own kernel), closures.dissipation and closures.kinetic.exact.
:func:`rotational_step` is the positive time step of Theta_R that a solver uses instead of forward
Euler (no clipping anywhere).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ._compile import kernel
from .dissipation import closed_brackets, rotational_split
from .kinetic.exact import (TABLE_MODEL_I, TABLE_MODEL_II, table_brackets,
                            table_model_i)
from .radial_distribution import radial_g0
from .restitution import restitution_factor

_INV_SQRT_PI = 1.0 / math.sqrt(math.pi)


class SinkArgs(NamedTuple):
    """Kernel arguments of a model's sink (built by ``model.kernel_args()``).

    ``rotating``: Theta_R is an evolved state (Model II). ``normal``: X includes the restitution
    law's [1 - e^2]_M (False for the effective-restitution fits, whose whole X is ``x_add``).
    ``constant_x``: X does not depend on the state (then a solver may use
    :func:`constant_sink_coefficient`). (eta0, cot_c): the paper's closure friction parameters.
    ``table`` is the exact closure's :class:`ExactTable` or, for the paper's closure, a
    ``NoTable`` without arrays (reading a record that holds arrays takes references to them,
    atomic reference counting in every cell); ``table_kind`` says which.
    """

    dim: int
    table_kind: int
    n_rot: int
    rotating: bool
    normal: bool
    constant_x: bool
    c_n: float
    c_t: float
    q: float
    diameter: float
    x_add: float
    eta0: float
    cot_c: float
    restitution: tuple
    radial: tuple
    table: tuple


@kernel(inline="always")
def collision_coefficient_kernel(phi, a):
    """coef = phi g0(phi) / (d sqrt(pi)) [1/m], so that K/(rho phi) = coef Theta^{3/2} (Eq. 21)."""
    return phi * radial_g0(phi, a.radial) * _INV_SQRT_PI / a.diameter


@kernel(inline="always")
def _brackets(theta_t, lam, a):
    if a.table_kind == TABLE_MODEL_II:
        return table_brackets(theta_t, lam, a.table)
    return closed_brackets(a.dim, a.eta0, a.cot_c, lam, a.q)


@kernel(inline="always")
def _x_normal(theta_t, a):
    x = a.x_add
    if a.normal:
        x += restitution_factor(theta_t, a.restitution)
    if a.table_kind == TABLE_MODEL_I:
        x += (a.c_t / a.c_n) * table_model_i(theta_t, 0, a.table)
    return x


@kernel(inline="always")
def sink_coefficients(theta_t, theta_r, coef, a):
    """(b, dTheta_R/dt) with dTheta_T/dt = -b Theta_T^{3/2} [b in 1/m, rate in m^2/s^3].

    b = (2/N) c_n X coef; the same equations as ``Model.rates`` (Eqs. 19-27, docs/design.md
    section 3). For physical states (Theta >= 0) the rates equal ``Model.rates``. A negative
    trial value (a rejected stage of an adaptive integrator, never a state this package keeps)
    is evaluated at |Theta_T| and, for Theta_R < 0, at lam = 0, so that the caller's rates stay
    finite and push back towards 0 instead of meeting a NaN.
    """
    a_t = abs(theta_t)
    x = _x_normal(a_t, a)
    dr = 0.0
    if a.rotating:
        lam = theta_r / (a.q * a_t) if (a_t > 0.0 and theta_r > 0.0) else 0.0
        b_t, b_r = _brackets(a_t, lam, a)
        x += (a.c_t / a.c_n) * b_t
        dr = -(2.0 / a.n_rot) * a.c_t * b_r * coef * theta_t * math.sqrt(a_t)
    return _b_of_x(x, coef, a), dr


@kernel(inline="always")
def _b_of_x(x, coef, a):
    """b = (2/N) c_n X coef [1/m] (Eq. 19/22 with K/(rho phi) = coef Theta^{3/2})."""
    return (2.0 / a.dim) * a.c_n * x * coef


@kernel
def rotational_step(theta_t, theta_r, coef, a, dt):
    """Theta_R after a step dt of dTheta_R/dt = k (G - L lam) at frozen Theta_T [m^2/s^2].

    k = (2/N_r) c_t coef Theta_T^{3/2}, B_R = L lam - G with G, L >= 0 (closures.dissipation;
    for the exact tables G = -B_R(lam = 0) and L = (B_R + G)/lam). The loss is taken implicitly,
    the gain explicitly (a Patankar step):
        Theta_R' = (Theta_R + dt k G) / (1 + dt k L / (q Theta_T)),
    which is first order, exact at the fixed point G = L lam, and > 0 for every dt > 0 and
    Theta_R >= 0: the rotational temperature cannot go negative, whatever the step.
    Returns (Theta_R', loss rate k L/(q Theta_T) [1/s], gain rate k G [m^2/s^3]).
    """
    if not a.rotating or theta_t <= 0.0:
        return theta_r, 0.0, 0.0
    k = _spin_k(theta_t, coef, a)
    _, loss, gain = _spin_terms(theta_t, theta_r / (a.q * theta_t), a)
    rate_loss = k * loss / (a.q * theta_t)
    return (theta_r + dt * k * gain) / (1.0 + dt * rate_loss), rate_loss, k * gain


@kernel(inline="always")
def sink_step(theta_t, theta_r, coef, a, dt):
    """(b, Theta_R', rate) for one cell: the Theta_T sink coefficient b of
    :func:`sink_coefficients`, Theta_R after the positive step :func:`rotational_step` and the
    fastest local relaxation rate max(b sqrt(Theta_T), spin loss rate) [1/s] (for step control).
    One bracket evaluation serves both (B_T = L - q G with the closed forms)."""
    if not a.rotating:
        b = sink_coefficients(theta_t, 0.0, coef, a)[0]
        return b, theta_r, b * math.sqrt(abs(theta_t))
    b = sink_coefficients(theta_t, theta_r, coef, a)[0]
    tr, rate_loss, _ = rotational_step(theta_t, theta_r, coef, a, dt)
    return b, tr, max(b * math.sqrt(abs(theta_t)), rate_loss)


@kernel(inline="always")
def _spin_terms(theta_t, lam, a):
    """(B_T, L, G) at Theta_T > 0 and lam: the translational bracket of :func:`_brackets` and the
    spin balance's loss and gain L, G >= 0 (B_R = L lam - G; closures.dissipation.rotational_split,
    or from the exact tables G = -B_R(lam = 0), L = (B_R + G)/lam), from one bracket evaluation
    at lam (the same values as :func:`_brackets` and :func:`_spin_coefficients`)."""
    if a.table_kind == TABLE_MODEL_II:
        b_t, b_r = table_brackets(theta_t, lam, a.table)
        gain = -table_brackets(theta_t, 0.0, a.table)[1]
        loss = (b_r + gain) / lam if lam > 0.0 else 0.0
        if loss < 0.0:  # the lam-dependent part adds spin: it belongs to the gain
            gain -= loss * lam
            loss = 0.0
        return b_t, loss, gain
    loss, gain = rotational_split(a.dim, a.eta0, a.cot_c, lam, a.q)
    return loss - a.q * gain, loss, gain


@kernel(inline="always")
def _spin_k(theta_t, coef, a):
    """k = (2/N_r) c_t coef Theta_T^{3/2} [m^2/s^3], dTheta_R/dt = -k B_R (Eq. 20/23; Theta_T > 0)."""
    return (2.0 / a.n_rot) * a.c_t * coef * theta_t * math.sqrt(theta_t)


@kernel(inline="always")
def _spin_coefficients(theta_t, theta_r, coef, a):
    """(P, D) >= 0 of dTheta_R/dt = P - D Theta_R at frozen Theta_T (closures.dissipation
    rotational_split: P = k G, D = k L/(q Theta_T), k = (2/N_r) c_t coef Theta_T^{3/2})."""
    if not a.rotating or theta_t <= 0.0:
        return 0.0, 0.0
    _, loss, gain = _spin_terms(theta_t, theta_r / (a.q * theta_t), a)
    k = _spin_k(theta_t, coef, a)
    return k * gain, k * loss / (a.q * theta_t)


@kernel(inline="always")
def _sink_and_spin(theta_t, theta_r, coef, a):
    """(b, P, D) = (:func:`sink_coefficients`' b, :func:`_spin_coefficients`) at one point, with one
    bracket evaluation where Theta_T > 0 and Theta_R >= 0 (there both take the same lam; the same
    values bit for bit), else the two functions."""
    if not (a.rotating and theta_t > 0.0 and theta_r >= 0.0):
        p, d = _spin_coefficients(theta_t, theta_r, coef, a)
        return sink_coefficients(theta_t, theta_r, coef, a)[0], p, d
    lam = theta_r / (a.q * theta_t) if theta_r > 0.0 else 0.0
    b_t, loss, gain = _spin_terms(theta_t, lam, a)
    k = _spin_k(theta_t, coef, a)
    x = _x_normal(theta_t, a) + (a.c_t / a.c_n) * b_t
    return _b_of_x(x, coef, a), k * gain, k * loss / (a.q * theta_t)


@kernel(inline="always", error_model="numpy")
def _spin_exponential(theta_r, p, d, dt):
    """Theta_R after dt of dTheta_R/dt = P - D Theta_R with P, D >= 0 frozen: exact, >= 0."""
    x = d * dt
    if x < 1e-8:
        return theta_r + dt * (p - d * theta_r)
    ex = math.exp(-x)
    return theta_r * ex + (p / d) * (1.0 - ex)


@kernel
def local_sink_step(theta_t, theta_r, coef, a, dt):
    """(Theta_T', Theta_R', rate) after dt of the local sink alone (no transport), second order
    and positive for any dt: the exact Haff step with the sink coefficient b taken at the
    midpoint (1/sqrt(Theta) moves by (1/2) int b dt, the midpoint rule), and the exact solution of
    dTheta_R/dt = P - D Theta_R with P, D >= 0 at the midpoint (:func:`_spin_coefficients`).
    The midpoint comes from a first-order half step of the same kind. ``rate`` is the fastest
    local relaxation rate at the start [1/s] (for step control). Temperatures in m^2/s^2.
    """
    s0 = math.sqrt(theta_t)
    b0, p0, d0 = _sink_and_spin(theta_t, theta_r, coef, a)
    rate = max(abs(b0) * s0, d0)
    th_h = haff_step(theta_t, s0, b0, 0.5 * dt)
    tr_h = _spin_exponential(theta_r, p0, d0, 0.5 * dt) if a.rotating else theta_r
    b_m, p_m, d_m = _sink_and_spin(th_h, tr_h, coef, a)
    th_1 = haff_step(theta_t, s0, b_m, dt)
    if not a.rotating:
        return th_1, theta_r, rate
    return th_1, _spin_exponential(theta_r, p_m, d_m, dt), rate


@kernel
def relaxation_on_arrays(theta_t, theta_r, coef, a, out):
    """The third output of :func:`sink_step` per cell (the fastest local relaxation rate, 1/s)."""
    for i in range(theta_t.size):
        out[i] = sink_step(theta_t[i], theta_r[i], coef[i], a, 0.0)[2]


@kernel(inline="always", error_model="numpy")
def haff_step(theta_star, sqrt_theta, b, dt):
    """Theta after the exact local dissipation step of dTheta/dt = -b sqrt(Theta_0) Theta
    (docs/design.md section 4) applied to Theta* (the state after the other terms of the step):
        Theta* / (1 + b sqrt(Theta_0) dt / 2)^2,
    with sqrt(Theta_0) frozen at the start of the step. For a uniform state this is Haff's law
    exactly; it is positive for any dt (NaN if b < 0 made the denominator vanish)."""
    d = 1.0 + 0.5 * b * sqrt_theta * dt
    return theta_star / (d * d) if d > 0.0 else np.nan


@kernel(inline="always")
def haff_conduction_time(y):
    """The time integral of sqrt(Theta) over an interval h of Haff cooling, in units of h times its
    value at the interval's midpoint (dimensionless):
        (1/h) int_0^h sqrt(Theta(t)) dt / sqrt(Theta(h/2)) = 2 artanh(y/2)/y = 1 + y^2/12 + y^4/80 + ...,
    y = c h, c = b sqrt(Theta(h/2))/2 [1/s] (Haff's law, docs/design.md section 4: sqrt(Theta(t)) =
    sqrt(Theta(h/2))/(1 + c (t - h/2)); y < 2 for any h, since y = x/(1 + x/2) with x = h b
    sqrt(Theta(0))/2). Used by continuum.steppers.rkl2's conduction step (haff_conduction).
    The conductivity kappa_hat sqrt(Theta) of a gas that cools by Haff's law transports this factor
    more heat over h than at its midpoint value. y is capped at 1.99 (factor 3.0, a step of about
    400 cooling times) so that an over-estimated c cannot reach the pole at y = 2."""
    if y < 1e-3:
        return 1.0 + y * y / 12.0
    y = min(y, 1.99)
    return 2.0 * math.atanh(0.5 * y) / y


@kernel(inline="always")
def haff_rate(theta, sqrt_theta, b):
    """dTheta/dt = -b Theta^{3/2} [m^2/s^3] of the constant-X sink that :func:`haff_step` integrates
    (docs/design.md section 4; b [1/m], sqrt_theta = sqrt(Theta))."""
    return -b * theta * sqrt_theta


@kernel
def stiffness_on_arrays(theta_t, theta_r, coef, a, out):
    """Largest decay rate [1/s] of the local sink's Jacobian per cell: (3/2) b sqrt(Theta_T),
    plus for Model II the spin relaxation rate k L/(q Theta_T) (closures.kernels.rotational_step)."""
    for i in range(theta_t.size):
        b = sink_coefficients(theta_t[i], theta_r[i], coef[i], a)[0]
        r = 1.5 * abs(b) * math.sqrt(abs(theta_t[i]))
        if a.rotating:
            r += rotational_step(theta_t[i], theta_r[i], coef[i], a, 0.0)[1]
        out[i] = r


@kernel(inline="always")
def homogeneous_rates(theta_t, theta_r, coef, a):
    """(dTheta_T/dt, dTheta_R/dt) [m^2/s^3] at one point; ``a`` from ``model.kernel_args()``.

    Same equations as ``Model.rates``; no input checks (see :func:`sink_coefficients`
    for negative trial values: the odd extension sign(theta) x rates(|theta|)).
    """
    b, dr = sink_coefficients(theta_t, theta_r, coef, a)
    return -b * theta_t * math.sqrt(abs(theta_t)), dr


@kernel
def rates_on_arrays(theta_t, theta_r, coef, a, out_t, out_r):
    """Apply :func:`homogeneous_rates` elementwise over flat arrays (a test and the numpy-free path)."""
    for i in range(theta_t.size):
        out_t[i], out_r[i] = homogeneous_rates(theta_t[i], theta_r[i], coef[i], a)


@kernel
def sink_b_on_arrays(theta_t, theta_r, coef, a, out):
    """The sink coefficient b [1/m] of :func:`sink_coefficients` per point (dTheta_T/dt = -b Theta_T^{3/2});
    the FEniCSx backend evaluates it at the mesh's nodes."""
    for i in range(theta_t.size):
        out[i] = sink_coefficients(theta_t[i], theta_r[i], coef[i], a)[0]


@kernel
def spin_coefficients_on_arrays(theta_t, theta_r, coef, a, out_p, out_d):
    """(P [m^2/s^3], D [1/s]) >= 0 of dTheta_R/dt = P - D Theta_R at frozen Theta_T per point
    (the spin gain and loss of :func:`_spin_coefficients`, closures.dissipation.rotational_split);
    zero for models without an evolved Theta_R. The FEniCSx backend's Model II step takes them."""
    for i in range(theta_t.size):
        out_p[i], out_d[i] = _spin_coefficients(theta_t[i], theta_r[i], coef[i], a)


@kernel
def sink_and_spin_on_arrays(theta_t, theta_r, coef, a, out_b, out_p, out_d):
    """:func:`_sink_and_spin` (b [1/m], P [m^2/s^3], D [1/s]) per point (tests)."""
    for i in range(theta_t.size):
        out_b[i], out_p[i], out_d[i] = _sink_and_spin(theta_t[i], theta_r[i], coef[i], a)


@kernel
def rotational_step_on_arrays(theta_t, theta_r, coef, a, dt, out):
    """:func:`rotational_step` over flat arrays (tests)."""
    for i in range(theta_t.size):
        out[i] = rotational_step(theta_t[i], theta_r[i], coef[i], a, dt)[0]


@kernel
def _sink_b(coef, a):
    return sink_coefficients(1.0, 0.0, coef, a)[0]


def constant_sink_coefficient(a: SinkArgs) -> float:
    """b / coef when X is constant (constant e, no rotational state), else -1.

    Then dTheta_T/dt = -(b/coef) coef Theta^{3/2} with b/coef = (2/N) c_n X, and a solver can
    skip :func:`sink_coefficients` per cell. Same X as :func:`sink_coefficients`.
    """
    if not a.constant_x:
        return -1.0
    return float(_sink_b(1.0, a))


def collision_coefficient(phi, g0, d):
    """coef = phi g0 / (d sqrt(pi)) [1/m] on numpy arrays, given g0 (Eq. 21)."""
    return phi * g0 * _INV_SQRT_PI / d
