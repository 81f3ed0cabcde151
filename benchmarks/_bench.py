"""Shared timing helper of the benchmarks: interleaved repeats, median wall time.

``measure({"a": f, "b": g}, repeats=5)`` calls every function ``warmup`` times (not
timed: imports, numba compilation, caches), then runs ``repeats`` rounds; each round
calls every function once, in an order rotated from round to round, so that a change in
the load of a shared machine affects all candidates alike instead of biasing whichever
ran last. Each call is timed with :func:`time.perf_counter`; the summary is the median.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping


@dataclass
class Timing:
    """Wall times [s] of one candidate; ``result`` is the return value of its last call."""

    times: list = field(default_factory=list)
    result: Any = None

    @property
    def median(self) -> float:
        return statistics.median(self.times)

    @property
    def min(self) -> float:
        return min(self.times)

    @property
    def spread(self) -> float:
        """(max - min) / median of the timed repeats: how noisy the measurement was."""
        return (max(self.times) - min(self.times)) / self.median if self.median > 0 else 0.0


def time_call(func: Callable[[], Any]) -> tuple[float, Any]:
    """(wall time [s], return value) of one call."""
    t0 = time.perf_counter()
    out = func()
    return time.perf_counter() - t0, out


def measure(funcs: Mapping[str, Callable[[], Any]], repeats: int = 5, warmup: int = 1) -> dict[str, Timing]:
    """Median-of-``repeats`` wall time of each function, interleaved (see the module docstring)."""
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    names = list(funcs)
    out = {n: Timing() for n in names}
    for _ in range(warmup):
        for n in names:
            out[n].result = funcs[n]()
    for r in range(repeats):
        k = r % len(names) if names else 0
        for n in names[k:] + names[:k]:
            dt, out[n].result = time_call(funcs[n])
            out[n].times.append(dt)
    return out
