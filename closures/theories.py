"""Transport theories: sets of pressure, viscosity and conductivity closures selected by one name,
the default theory and its fallback (docs/design.md section 4.2).

Garzo & Dufty (1999) is the default in both dimensions, chosen by the package's Enskog DSMC of
shear waves and heat modes in a cooling gas (docs/transport_families.md). Its first-Sonine
coefficients turn <= 0 below packing for e_eff below 0.387 (3D) and 0.368 (2D), where its
constructors raise :class:`closures.errors.TheoryRangeError`; the default then takes Lun et al.
(1984) in 3D and Enskog disks in 2D. Holds names only: closures.transport and
closures.conductivity both read it.
"""

from __future__ import annotations

import warnings

from .errors import TheoryRangeError

#: Transport sets selectable by one name: theory -> each family's registry name by dimension.
THEORIES = {
    "lun": {3: "lun", 2: "enskog-disks"},  # Lun et al. (1984), its D = 2 form for disks
    "garzo-dufty": {3: "garzo-dufty", 2: "garzo-dufty-disks"},  # Garzo & Dufty (1999), closures.garzo_dufty
    # its modified Sonine approximation (Garzo, Santos & Montanero 2007; docs/transport_families.md)
    "garzo-dufty-msa": {3: "garzo-dufty-msa", 2: "garzo-dufty-msa-disks"},
}

#: The theory used when none is named.
DEFAULT_THEORY = "garzo-dufty"
#: The default's stand-in where its first-Sonine coefficients fail at the model's e_eff.
FALLBACK_THEORY = "lun"


def check_theory(theory) -> None:
    """ValueError unless ``theory`` is None or a key of :data:`THEORIES`."""
    if theory is not None and theory not in THEORIES:
        raise ValueError(f"theory must be one of {', '.join(sorted(THEORIES))} or None (the default, "
                         f"{DEFAULT_THEORY}), got {theory!r}")


def of_theory(build, theory=None, what="transport"):
    """``build(name)`` for the theory ``theory``; for None :data:`DEFAULT_THEORY`, and where that
    theory refuses the model (TheoryRangeError) :data:`FALLBACK_THEORY` with a one-line UserWarning.
    A theory named explicitly that refuses raises."""
    check_theory(theory)
    try:
        return build(theory or DEFAULT_THEORY)
    except TheoryRangeError as err:
        if theory is not None:
            raise
        warnings.warn(f"{what}: {DEFAULT_THEORY} refuses this model ({err}); using {FALLBACK_THEORY} "
                      f"(name theory '{FALLBACK_THEORY}' to choose it)", UserWarning, stacklevel=3)
        return build(FALLBACK_THEORY)
