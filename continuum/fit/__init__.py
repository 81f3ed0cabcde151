"""Calibrate collision parameters from a measured homogeneous cooling curve (docs/design.md section 5).

    from continuum.fit import ModelSetup, read_cooling_csv, fit
    data = read_cooling_csv("cooling.csv")                 # t_s, theta_t_m2_s2, sigma_..., theta_r_m2_s2
    setup = ModelSetup(Particles.monolayer_spheres(2e-3, 7800.0), "model-ii", "velocity")
    res = fit(data, setup, free=("e0", "mu", "beta0", "theta_t0"), values={"phi": 0.2, "A": 0.4, ...})
    res.parameters["mu"].value, res.parameters["mu"].ci95, res.parameters["mu"].status
    model_error(res)        # its error against the DSMC at the fitted values (intervals widened or flagged)
    refined = refine(res)   # the DSMC as forward model (Model II's collision rule only)

:mod:`.data` reads and checks the CSV; :mod:`.problem` names the parameters, their domains (the
closures' own), search ranges and fit coordinates, checks the data against the physical range of
a granular temperature, and evaluates the model through continuum.homogeneous.cool (the fastest
homogeneous level, each ODE solve bounded); :mod:`.estimate` does the weighted least squares
(bounded in evaluations), covariance, intervals, profile likelihood, the chi^2 test of the model
and the singular-value report of what the data cannot separate;
:mod:`.compare` ranks the models on the same data (AIC/BIC and held-out residuals);
:mod:`.dsmc_forward` runs the homogeneous DSMC as forward model (the model error of an analytic
fit, and the refinement of ``--forward dsmc``); :mod:`.plots` draws fit.png and profile.png.

May import: closures, continuum.errors, continuum.homogeneous, continuum.dsmc, continuum.io, scipy,
matplotlib.
"""

from .data import SERIES, CoolingData, read_cooling_csv, write_cooling_csv
from .dsmc_forward import DSMCForward, model_error, refine
from .estimate import FitResult, fit_problem
from .problem import (CoolingProblem, EvaluationLimit, FitInputError, ModelSetup, model_curves, parameters_of,
                      simulate, temperature_range)


def fit(data, setup, free, values=None, *, bounds=None, series=None, profile="auto", rtol=1e-10,
        atol=1e-12) -> FitResult:
    """Fit ``free`` parameters of ``setup`` to ``data`` (CoolingProblem, then fit_problem)."""
    prob = CoolingProblem(data, setup, free, values, bounds=bounds, series=series, rtol=rtol, atol=atol)
    return fit_problem(prob, profile=profile)


__all__ = ["SERIES", "CoolingData", "read_cooling_csv", "write_cooling_csv", "DSMCForward", "model_error", "refine",
           "FitResult", "fit_problem",
           "CoolingProblem", "EvaluationLimit", "FitInputError", "ModelSetup", "model_curves", "parameters_of",
           "simulate", "temperature_range", "fit"]
