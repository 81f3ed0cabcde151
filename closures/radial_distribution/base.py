"""The radial-distribution family's contract: g0(phi), the pair correlation at contact.

A law derives from :class:`RadialDistribution`, registers by name in :data:`REGISTRY`, returns
its record from :meth:`~RadialDistribution.kernel_args` and registers a compiled scalar kernel
``g0(phi, args)`` for that record; compiled code calls the generic :func:`radial_g0`.
A law also registers its derivative ``dg0/dphi(phi, args)`` for the generic :func:`radial_dg0`
(the equation of state's phi-derivative, the sound speed and the linear theory of the
homogeneous cooling state need it: closures.pressure, closures.stability).
A law whose formula is a special case of another's may return that law's record instead of
registering its own (Carnahan-Starling and Henderson return Torquato's with the freezing point
and the pole at 1, torquato.fluid_branch_args): laws that share a record type share every
compiled solver loop specialised on it, so a model built with one after a run with the other
compiles nothing again.
"""

from __future__ import annotations

import numpy as np

from .._compile import kernel
from .._generic import unary_generic
from ..particles import PACKING
from ..registry import family
from ..restitution.base import _apply as _on_array  # a compiled loop over flat phi, reshaped

#: The radial distribution functions, by name.
REGISTRY = family("radial distribution")

radial_g0 = unary_generic("radial_g0", "g0(phi, args): pair correlation at contact (compiled).")
radial_dg0 = unary_generic("radial_dg0", "dg0/dphi(phi, args): derivative of the contact value "
                           "with respect to the solid (area) fraction (compiled).")


def check_phi(phi, dim: int, packing: float | None = None) -> np.ndarray:
    """Validate a solid (area) fraction: finite, 0 < phi < packing (default ``PACKING[dim]``)."""
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    arr = np.asarray(phi, dtype=float)
    pmax = PACKING[dim] if packing is None else packing
    what = "volume fraction" if dim == 3 else "area fraction"
    bad = ~np.isfinite(arr) | (arr <= 0) | (arr >= pmax)
    if np.any(bad):
        if arr.ndim == 0:
            got = f"got {float(arr)!r}"
        else:
            i = np.unravel_index(int(np.argmax(bad)), arr.shape)
            got = f"got {float(arr[i])!r} at index {tuple(int(k) for k in i)} (range {np.nanmin(arr):g} to {np.nanmax(arr):g})"
        raise ValueError(f"phi ({what}) must lie in (0, {pmax:g}) for dim={dim}, {got}")
    return arr


@kernel
def _g0_on_array(phi, args, out):
    for i in range(phi.size):
        out[i] = radial_g0(phi[i], args)


@kernel
def _dg0_on_array(phi, args, out):
    for i in range(phi.size):
        out[i] = radial_dg0(phi[i], args)


class RadialDistribution:
    """Base of every g0 law. Subclasses set ``dims`` and define :meth:`kernel_args`."""

    registry_name = "radial distribution"
    dims: tuple = (2, 3)

    def __init__(self, dim: int):
        if dim not in self.dims:
            raise ValueError(f"{type(self).__name__} is for dim in {self.dims}, got dim={dim!r}")
        self.dim = dim

    @property
    def packing(self) -> float:
        """Upper bound of phi that the law (and the package) accepts."""
        return PACKING[self.dim]

    def kernel_args(self):
        raise NotImplementedError

    def g0(self, phi):
        """g0 at solid (area) fraction ``phi`` in (0, packing), dimensionless; scalar or array."""
        return self.g0_unchecked(check_phi(phi, self.dim, self.packing))

    def g0_unchecked(self, phi):
        """:meth:`g0` without the range check (inner loops whose phi was checked before)."""
        return _on_array(_g0_on_array, phi, self.kernel_args())

    def dg0(self, phi):
        """dg0/dphi at solid (area) fraction ``phi`` in (0, packing), dimensionless; scalar or array."""
        return self.dg0_unchecked(check_phi(phi, self.dim, self.packing))

    def dg0_unchecked(self, phi):
        """:meth:`dg0` without the range check."""
        return _on_array(_dg0_on_array, phi, self.kernel_args())

    __call__ = g0

    def __eq__(self, other):
        return type(self) is type(other) and self.kernel_args() == other.kernel_args()

    def __hash__(self):
        return hash((type(self), self.kernel_args()))

    def __repr__(self):
        return f"{type(self).__name__}(dim={self.dim})"
