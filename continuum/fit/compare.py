"""Rank the package's models on the same measured curve: information criteria and held-out residuals.

Candidates: every model of closures.models.REGISTRY with every restitution law that declares its
domains (constant e and e(v) of Eq. 1); a pair the closures refuse (the effective-restitution fits
are fits in a constant e) is listed as not applicable, and a model without a rotational
temperature is excluded when Theta_R or the ratio is fitted (it predicts neither).

Each candidate fits the same series with the same noise model. Its free parameters are the main
fit's free parameters that it has; where its restitution law differs, the law's high-speed value
stands in (``e`` <-> ``e0``; A and Va keep their given values). Starting and fixed values are the
main fit's results, else the values the caller gives (``values``).

Criteria (continuum.fit.estimate): AIC, AICc, BIC with k = the determined combinations plus the
estimated noise scales; the ranking is by AICc (equal to AIC for n >> k), with delta_AICc and the
Akaike weights exp(-delta/2)/sum. Held-out residuals: the candidate is refitted to the data before
the last ``holdout`` fraction of the times and predicts the rest; ``holdout_rms`` =
sqrt(mean r_i^2) over the held-out points, with r_i = (y_i - m_i)/sigma_i (a series without given
sigma: the relative error of the training fit), so about 1 means "as good as the noise", and more
means the model does not extrapolate the cooling.

A candidate whose AICc is undefined (n - k - 1 <= 0) is listed as not ranked. The candidates are
fitted within COMPARE_SECONDS of wall time together (each fit within its own bound of
continuum.fit.estimate); those left when it is used up are listed as not fitted.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from closures.errors import ComputationError
from closures.models import REGISTRY as MODELS
from closures.restitution import REGISTRY as RESTITUTIONS

from .estimate import FIT_SECONDS, fit_problem
from .problem import CoolingProblem, ModelSetup, parameters_of

#: the high-speed restitution of each law, which stands in for another law's (``e`` <-> ``e0``)
_HIGH_SPEED = {"constant": "e", "velocity": "e0"}
#: wall-time bound of all candidate fits together [s]
COMPARE_SECONDS = 300.0


def given_parameters_used(main: ModelSetup, setup: ModelSetup) -> set:
    """The parameters whose caller-given values (``values`` of :func:`compare`) the candidate
    ``setup`` uses, compared with the main fit ``main``: those it has and ``main`` has not
    (``main``'s own are taken from its result), except the high-speed restitution that stands in
    for ``main``'s (``e`` <-> ``e0``)."""
    own = set(parameters_of(main))
    used = set(parameters_of(setup)) - own
    if main.restitution != setup.restitution and {main.restitution, setup.restitution} <= set(_HIGH_SPEED):
        used.discard(_HIGH_SPEED[setup.restitution])
    return used


def candidate_setups(particles, radial=None):
    """(applicable setups, {label: reason} of the pairs the closures refuse)."""
    ok, refused = [], {}
    for model in MODELS.names():
        if getattr(MODELS.get(model), "samples_a_table", False):
            continue  # a Monte Carlo table per collision model, i.e. per trial of the fit
        for law in RESTITUTIONS.names():
            if not RESTITUTIONS.get(law).DOMAINS:
                continue
            setup = ModelSetup(particles, model, law, radial=radial)
            try:
                setup.make(_default_values(setup))
            except (ValueError, TypeError) as err:
                refused[setup.label] = str(err).split(":")[0]
                continue
            ok.append(setup)
    return ok, refused


def _default_values(setup):
    from .problem import law_defaults
    vals = {k: 0.5 for k in setup.law_class.DOMAINS} | law_defaults(setup)
    return vals | {"mu": 0.1, "beta0": 0.0}


@dataclass
class CandidateRow:
    """One candidate's outcome (criteria None when it was not fitted; ``status`` says why)."""

    label: str
    model: str
    restitution: str
    status: str
    free: list = field(default_factory=list)
    k: int | None = None
    chi2: float | None = None
    aic: float | None = None
    aicc: float | None = None
    bic: float | None = None
    delta_aicc: float | None = None
    weight: float | None = None
    holdout_rms: float | None = None
    rank: int | None = None
    rank_holdout: int | None = None
    values: dict = field(default_factory=dict)
    result: object = None

    def as_dict(self) -> dict:
        out = {k: v for k, v in self.__dict__.items() if k not in ("result",)}
        return out


@dataclass
class Comparison:
    rows: list
    holdout: float
    t_cut: float | None

    @property
    def ranked(self):
        return sorted((r for r in self.rows if r.rank is not None), key=lambda r: r.rank)

    def as_dict(self) -> dict:
        return {"holdout_fraction": self.holdout, "holdout_from_t_s": self.t_cut,
                "ranking": [r.as_dict() for r in self.ranked],
                "not_ranked": [r.as_dict() for r in self.rows if r.rank is None]}

    def table(self) -> list[str]:
        lines = [f"{'rank':>4s}  {'model':32s} {'k':>2s} {'chi2':>9s} {'AICc':>10s} {'dAICc':>8s} "
                 f"{'weight':>7s} {'held-out rms':>12s}"]
        for r in self.ranked:
            ho = "-" if r.holdout_rms is None or not math.isfinite(r.holdout_rms) else \
                f"{r.holdout_rms:.3g} (#{r.rank_holdout})"
            lines.append(f"{r.rank:4d}  {r.label:32s} {r.k:2d} {r.chi2:9.2f} {r.aicc:10.2f} {r.delta_aicc:8.2f} "
                         f"{r.weight:7.3f} {ho:>12s}")
        for r in self.rows:
            if r.rank is None:
                lines.append(f"   -  {r.label:32s} {r.status}")
        return lines


def candidate_problem(main: CoolingProblem, main_values: dict, setup: ModelSetup, values=None):
    """The candidate ``setup``'s problem on the main problem's data (mapping of the module docstring)."""
    params = parameters_of(setup, main.theta_ref)
    given = dict(values or {})
    vals = {k: v for k, v in given.items() if k in params}
    vals.update({k: v for k, v in main_values.items() if k in params})
    free = [n for n in main.free if n in params]
    main_law, law = main.setup.restitution, setup.restitution
    if main_law != law and law in _HIGH_SPEED and main_law in _HIGH_SPEED:
        src, dst = _HIGH_SPEED[main_law], _HIGH_SPEED[law]
        vals[dst] = main_values.get(src, given.get(dst))
        if set(main.free) & set(main.setup.law_class.DOMAINS):
            free.append(dst)
    if "theta_r0" in params and "theta_r0" not in vals:
        vals["theta_r0"] = "equilibrium"
    bounds = {k: v for k, v in main.bounds.items() if k in free}
    return CoolingProblem(main.data, setup, free, vals, bounds=bounds, series=main.series,
                          rtol=main.rtol, atol=main.atol)


def holdout_rms(prob: CoolingProblem, result, fraction: float, max_seconds=None):
    """(sqrt(mean r^2) of the held-out points, the first held-out time [s]) of ``prob`` refitted to
    the times before the last ``fraction`` of them; (None, None) if too few points remain."""
    if not 0 < fraction < 1:
        return None, None
    t = prob.data.t
    n_hold = max(1, int(math.ceil(fraction * t.size)))
    t_cut = float(t[t.size - n_hold])
    train = t < t_cut
    try:
        sub = prob.restricted(train, values=result.values)
        fit_sub = fit_problem(sub, profile="none", max_seconds=max_seconds)
        curves = prob.curves(fit_sub.values)
    except (ValueError, ComputationError):  # too few points before t_cut, or the refit fails
        return None, t_cut
    sq = []
    for name in prob.series:
        y = prob.data.values[name]
        held = (~train) & prob.data.measured(name)
        s = prob.data.sigma.get(name)
        sigma = s[held] if s is not None else sub.noise_scale[name] * np.abs(y[held])
        sq.append(((y[held] - curves[name][held]) / sigma) ** 2)
    sq = np.concatenate(sq)
    prob.n_solves += sub.n_solves
    return (float(math.sqrt(np.mean(sq))) if sq.size else None), t_cut


def compare(main: CoolingProblem, main_result, *, values=None, candidates=None, holdout=0.25) -> Comparison:
    """Fit every candidate (``candidates``: a list of ModelSetup, default all of
    :func:`candidate_setups`) to the main problem's data and rank them (module docstring).

    ``values``: the caller's values of parameters the main model does not have (e.g. A, Va, mu,
    beta0 for a candidate with e(v) or friction). A candidate whose fit fails is reported as failed,
    not raised.
    """
    setups, refused = candidate_setups(main.setup.particles, main.setup.radial)
    if candidates is not None:
        setups = list(candidates)
        refused = {}
    elif main.setup not in setups:  # a cumulant model (not among the default candidates) ranks beside them
        setups.insert(0, main.setup)
    rows = [CandidateRow(label, *label.split("/"), status=f"not applicable: {why}") for label, why in refused.items()]
    t_cut = None
    deadline = time.monotonic() + COMPARE_SECONDS
    for setup in setups:
        row = CandidateRow(setup.label, setup.model, setup.restitution, status="ok")
        rows.append(row)
        if not setup.rotating and set(main.series) - {"theta_t"}:
            row.status = "excluded: no rotational temperature (Theta_R is fitted)"
            continue
        left = deadline - time.monotonic()
        if left <= 0:
            row.status = f"not fitted: the comparison's bound of {COMPARE_SECONDS:g} s was used up"
            continue
        try:
            if setup == main.setup:
                prob, res = main, main_result
            else:
                prob = candidate_problem(main, main_result.values, setup, values)
                res = fit_problem(prob, profile="none", max_seconds=min(FIT_SECONDS, left))
            row.holdout_rms, t_cut = holdout_rms(prob, res, holdout,
                                                 max_seconds=max(1.0, min(FIT_SECONDS, deadline - time.monotonic())))
        except ValueError as err:
            row.status = f"excluded: {err}"
            continue
        except ComputationError as err:
            row.status = f"failed: {err}"
            continue
        row.free = list(prob.free)
        row.k, row.chi2, row.aic, row.aicc, row.bic = res.k, res.chi2, res.aic, res.aicc, res.bic
        row.values = {n: res.values[n] for n in prob.free}
        row.result = res
        if not res.converged:
            row.status = "ok, not converged (the optimizer stopped at its bound)"
        if not math.isfinite(res.aicc):
            row.status = f"not ranked: AICc undefined ({res.n} points, k = {res.k}: n - k - 1 <= 0)"
            row.aicc = None
    fitted = [r for r in rows if r.aicc is not None]
    if fitted:
        best = min(r.aicc for r in fitted)
        total = sum(math.exp(-0.5 * (r.aicc - best)) for r in fitted)
        for i, r in enumerate(sorted(fitted, key=lambda r: (r.aicc, r.bic)), start=1):
            r.rank = i
            r.delta_aicc = r.aicc - best
            r.weight = math.exp(-0.5 * r.delta_aicc) / total
        with_ho = sorted((r for r in fitted if r.holdout_rms is not None), key=lambda r: r.holdout_rms)
        for i, r in enumerate(with_ho, start=1):
            r.rank_holdout = i
    return Comparison(rows, holdout, t_cut)
