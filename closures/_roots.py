"""The positive root of a function that is negative at 0 and grows without bound (lam roots)."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq


def positive_root(f, what: str, limit: float = 1e12) -> float:
    """Root of ``f`` on (0, inf) with f(0) < 0: bracket by doubling, then Brent to machine precision."""
    hi = 1.0
    while f(hi) < 0.0:
        hi *= 2.0
        if hi > limit:
            raise RuntimeError(f"no root of {what} below {limit:g}")
    return brentq(f, 0.0, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
