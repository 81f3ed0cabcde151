"""The package's errors: bad input is a ValueError naming the parameter; a computation that
cannot be completed (no root, an integrator that fails, a solver that meets garbage) raises a
:class:`ComputationError`, which the command line reports as one line (exit status 1)."""


class ComputationError(RuntimeError):
    """A computation of the package could not be completed (the message says what and where)."""


class RootNotFound(ComputationError):
    """A root finder found no root (e.g. Model I's Gamma_R(lam) = 0)."""


class TheoryRangeError(ValueError):
    """A closure's theory does not hold at the given parameters (e.g. Garzo-Dufty's first-Sonine
    transport coefficients turn <= 0 below packing at a strong inelasticity): valid input outside
    the theory's range, which a default may answer with another theory (closures.transport)."""
