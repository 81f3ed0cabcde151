"""Float bit tricks and compile flags for the vectorised step kernels (numba intrinsics).

No physics: an IEEE double's bit pattern as an integer and back, so that min/max reductions over
positive values vectorise and still see a NaN or a non-positive value, and the fastmath flags and
error model under which the conduction level's step kernels compile.
"""

from __future__ import annotations

from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

#: LLVM may reassociate, contract to FMA and use reciprocals in the step kernels; no 'nnan'/'ninf',
#: so the NaN and positivity checks stay exact. (With ERROR_MODEL and the bits reductions the
#: psi/sqrt row fill and the uniform 2D row loop vectorise: ymm vsqrtpd, vdivpd, vfmadd...pd.)
FASTMATH = {"reassoc", "contract", "arcp"}
#: Step kernels compile with numba's "numpy" error model: under the default "python" model every
#: float division carries a ZeroDivisionError branch, which alone keeps LLVM from vectorising the
#: row loop (scalar vdivsd, ~2.9 cycles per cell, instead of ymm vdivpd, ~1.5). Every division in
#: the step kernels has a divisor >= 1 or is guarded (d > 0), so nothing else changes.
ERROR_MODEL = "numpy"
#: bit pattern of +inf: the start of the bit-pattern minimum (see bits)
INF_BITS = 0x7FF0000000000000


@intrinsic
def bits(typingctx, x):
    """The IEEE bit pattern of a float64 as int64 (a bitcast, no conversion).

    For doubles of positive sign the pattern is monotonic in the value (0 < x < y <= inf gives
    0 < bits(x) < bits(y)); every double with the sign bit set (-0.0, negatives, -inf, x86's
    default NaN from 0/0 or inf - inf) has a negative pattern, and a NaN of positive sign one
    above +inf. So an int64 min/max of patterns gives the exact float min/max of positive finite
    values, and a NaN or a non-positive value anywhere shows up in the result: the minimum
    decodes to a value that is not > 0, or the maximum to a non-finite one. Unlike the float
    max()/min() (a compare-select that skips NaN and does not vectorise without 'nnan'), the
    integer reductions vectorise (vpmaxsq/vpminsq or compare + blend).
    """
    if x != types.float64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def from_bits(typingctx, x):
    """Inverse of bits: the float64 of an int64 bit pattern."""
    if x != types.int64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen
