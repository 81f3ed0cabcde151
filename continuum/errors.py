"""Errors of the continuum layer: a bad parameter (reported by its flag on the command line or
its argument in Python), a failed or an interrupted run."""

from __future__ import annotations

import re

from closures.errors import ComputationError


#: a parameter named in a message: ``{name}`` or ``{name=value}``; rendered as the Python argument
#: (``name='value'``) by str(error) and as the command-line flag (``--name value``) by
#: :meth:`ParameterError.for_flags`
_TOKEN = re.compile(r"\{([a-z][a-z_0-9]*)(?:=([^{}]*))?\}")


def _python_form(name, value):
    if value is None:
        return name
    try:
        float(value)
    except ValueError:
        return f"{name}={value!r}" if value not in ("None", "True", "False") else f"{name}={value}"
    return f"{name}={value}"


def render(template, form=_python_form):
    """``template`` with each ``{name}``/``{name=value}`` token rendered by ``form(name, value)``."""
    return _TOKEN.sub(lambda m: form(m[1], m[2]), template)


class ParameterError(ValueError):
    """A bad parameter of a scene or a run: ``parameter`` names it (cases.cli maps it to its flag).

    The message may name parameters as tokens ``{name}`` or ``{name=value}``: ``str(err)`` says
    them as Python arguments (``level='conduction'``), :meth:`for_flags` as command-line flags
    (``--level conduction``), so that each surface names its own spelling."""

    def __init__(self, parameter, message):
        self.template = str(message)
        super().__init__(render(self.template))
        self.parameter = parameter

    def for_flags(self, flag_of):
        """The message with its parameters as flags: ``flag_of(name)`` is the flag of a parameter."""
        def form(name, value):
            flag = flag_of(name)
            return flag if value is None else f"{flag} {value}"
        return render(self.template, form)


class SolverFailure(ComputationError):
    """The field became non-finite or negative: the run is stopped, nothing is written."""


class RunInterrupted(ComputationError):
    """The run stopped before its end (Ctrl-C); the last checkpoint allows ``--resume``.
    ``every_rank``: under MPI, every rank stopped with it (none is left waiting)."""

    def __init__(self, message, every_rank=False):
        super().__init__(message)
        self.every_rank = every_rank
