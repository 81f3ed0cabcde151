"""Declared scene parameters: unit, valid range and help next to each parameter of a scene function.

A scene function of :mod:`cases.scenes` annotates its parameters with :class:`Quantity` records
(through the short constructors below, e.g. ``width: length("Gaussian width of the spot") = 0.01``)
and is decorated with :func:`scene`. The decorator checks every argument against its declaration
when the function is called (a :class:`continuum.scene.SceneParameterError` naming the parameter,
its range and the value) and stores the arguments in ``Scene.parameters``; the command line
(cases.cli) builds one flag per parameter from the same declarations, with the unit, the range and
the default in ``--help``. No physics here.
"""

from __future__ import annotations

import argparse
import functools
import inspect
import math
import numbers
import typing
from dataclasses import dataclass
from typing import Annotated


@dataclass(frozen=True)
class Quantity:
    """A scene parameter: ``unit`` (SI, "" if dimensionless), the interval (lo, hi) with open or
    closed ends, ``kind`` float, int or str (``choices``), a ``help`` text, and whether None
    (``optional``: a default the scene computes, ``none_means`` says how) is accepted."""

    help: str
    unit: str = ""
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False
    kind: type = float
    choices: tuple = ()
    optional: bool = False
    none_means: str = ""
    #: a field of the scene: a function of the cell coordinates is accepted too (from Python; the
    #: Scene checks its values)
    field: bool = False

    def interval(self):
        """The valid interval, e.g. "(0, inf)" or "[4, inf)"."""
        lo = "-inf" if self.lo == -math.inf else f"{self.lo:g}"
        hi = "inf" if self.hi == math.inf else f"{self.hi:g}"
        return (f"{'(' if self.lo_open or self.lo == -math.inf else '['}{lo}, "
                f"{hi}{')' if self.hi_open or self.hi == math.inf else ']'}")

    def range_text(self):
        """What a valid value is, e.g. "a number in (0, inf) m^2/s^2", "one of a, b"."""
        if self.kind is str:
            return "one of " + ", ".join(map(str, self.choices))
        text = ("a whole number in " if self.kind is int else "a number in ") + self.interval()
        return text + (f" {self.unit}" if self.unit else "")

    def check(self, name, value, where=""):
        """``value`` converted (int/float/str) and checked; SceneParameterError naming ``name``
        (``where``: a prefix of the message, e.g. the scene's name)."""
        from continuum.scene import SceneParameterError

        if value is None and self.optional:
            return None
        if self.field and callable(value):
            return value

        def bad():
            return SceneParameterError(name, f"{where}{name} must be {self.range_text()}, got {value!r}")

        if self.kind is str:
            if value not in self.choices:
                raise bad()
            return value
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise bad()
        v = float(value)
        if self.kind is int:
            if not math.isfinite(v) or not v.is_integer():
                raise bad()
            v = int(v)
        elif not math.isfinite(v):
            raise bad()
        if v < self.lo or v > self.hi or (self.lo_open and v == self.lo) or (self.hi_open and v == self.hi):
            raise bad()
        return v

    def parse(self, text):
        """argparse ``type``: the command-line text converted and checked (ArgumentTypeError)."""
        from continuum.scene import SceneParameterError

        try:
            value = text if self.kind is str else (int(text) if self.kind is int else float(text))
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {self.range_text()}, got {text!r}") from None
        try:
            return self.check("value", value)
        except SceneParameterError:
            raise argparse.ArgumentTypeError(f"must be {self.range_text()}, got {text!r}") from None

    def help_text(self, default):
        unit = f" [{self.unit}]" if self.unit else ""
        if default is None and self.optional:
            shown = f"default: {self.none_means or 'computed by the scene'}"
        else:
            shown = f"default: {default:g}" if isinstance(default, float) else f"default: {default}"
        if self.field:
            shown += "; from Python also a function of the cell coordinates"
        rng = "" if self.kind is str else f", {'whole, ' if self.kind is int else ''}in {self.interval()}"
        return (f"{self.help}{unit}{rng} ({shown})").replace("%", "%%")


# -- the constructors scenes use ------------------------------------------------------------
def _q(kind=float, **kw):
    return Annotated[kind, Quantity(kind=kind, **kw)]


def length(help, optional=False, none_means=""):
    """A length [m] > 0."""
    return _q(help=help, unit="m", lo=0.0, lo_open=True, optional=optional, none_means=none_means)


#: the granular temperatures a scene parameter may take [m^2/s^2]: thermal speeds from 1e-10 m/s
#: (a gas at rest for any experiment) to 1e5 m/s (far above any granular flow); outside, the
#: scales of the gas (Haff time, sound speed) under- or overflow
THETA_RANGE = (1e-20, 1e10)


def temperature(help, field=False):
    """A granular temperature [m^2/s^2] in THETA_RANGE (``field``: or a function of the cell
    coordinates)."""
    return _q(help=help, unit="m^2/s^2", lo=THETA_RANGE[0], hi=THETA_RANGE[1], field=field)


def duration(help, optional=False, none_means=""):
    """A time [s] > 0."""
    return _q(help=help, unit="s", lo=0.0, lo_open=True, optional=optional, none_means=none_means)


def number(help, lo=-math.inf, hi=math.inf, lo_open=False, hi_open=False, optional=False, none_means=""):
    """A dimensionless number in [lo, hi] (ends open as given)."""
    return _q(help=help, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, optional=optional, none_means=none_means)


def whole(help, lo=0):
    """A whole number >= lo."""
    return _q(int, help=help, lo=lo)


def choice(help, choices, optional=False, none_means=""):
    """One of ``choices`` (a string)."""
    return _q(str, help=help, choices=tuple(choices), optional=optional, none_means=none_means)


def fraction(help, dim, field=False):
    """A solid fraction in (0, random close packing) of ``dim``-dimensional particles (``field``: or
    a function of the cell coordinates)."""
    from closures.particles import PACKING

    return _q(help=help, lo=0.0, hi=float(PACKING[dim]), lo_open=True, hi_open=True, field=field)


def quantities(func):
    """{parameter: Quantity} of a scene function (its annotations)."""
    hints = typing.get_type_hints(inspect.unwrap(func), include_extras=True)
    out = {}
    for name in inspect.signature(func).parameters:
        meta = getattr(hints.get(name), "__metadata__", ())
        q = [m for m in meta if isinstance(m, Quantity)]
        if not q:
            raise TypeError(f"{func.__name__}: parameter {name!r} has no declared Quantity")
        out[name] = q[0]
    return out


def scene(func):
    """Decorator of a scene function: checks every argument against its declared Quantity
    (SceneParameterError "scene: name must be ..., got ...") and records them in the
    Scene's ``parameters``."""
    sig = inspect.signature(func)
    specs = quantities(func)

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            bound = sig.bind(*args, **kwargs)
        except TypeError as err:
            from continuum.scene import SceneParameterError

            raise SceneParameterError("parameters", f"{func.__name__}: {err}; its parameters are "
                                      f"{', '.join(sig.parameters)}") from None
        bound.apply_defaults()
        for name, value in bound.arguments.items():
            bound.arguments[name] = specs[name].check(name, value, where=f"{func.__name__}: ")
        made = func(*bound.args, **bound.kwargs)
        made.parameters = dict(bound.arguments)
        return made

    wrapper.quantities = specs
    return wrapper
