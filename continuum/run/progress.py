"""The progress line of a run: one line on stderr, rewritten at each frame and ended once."""

from __future__ import annotations

import sys
import time

from pde.trackers.base import TrackerBase
from pde.trackers.interrupts import FixedInterrupts


class ProgressLine(TrackerBase):
    """One progress line on stderr, rewritten (``\\r``) at each frame and whenever a stepper reports
    between frames (continuum.run.loop.FieldRun.partial), and ended once."""

    def __init__(self, times, stream=None):
        super().__init__(interrupts=FixedInterrupts(times))
        self.t_end = float(times[-1]) if len(times) else 0.0
        self.n = len(times)
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.count = 0
        self.width = 0
        self.shown = False

    def handle(self, state, t):
        self.count += 1
        done = 100.0 * t / self.t_end if self.t_end > 0 else 100.0
        line = f"  t = {t:.4g} s of {self.t_end:.4g} s ({done:5.1f} %), {time.perf_counter() - self.start:.1f} s"
        self.stream.write("\r" + line.ljust(self.width))  # blanks over a longer line before
        self.width = len(line)
        self.stream.flush()
        self.shown = True

    def finalize(self, info=None):
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
            self.shown = False
