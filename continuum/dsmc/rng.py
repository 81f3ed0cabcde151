"""A small, fast, seedable random number generator for compiled solver loops (numerics only).

xoshiro256+ (D. Blackman and S. Vigna, "Scrambled linear pseudorandom number generators",
ACM Trans. Math. Softw. 47, 36 (2021)): 256 bits of state in a uint64 array of 4, period
2^256 - 1, seeded from one integer by SplitMix64 (the seeding its authors recommend). A uniform
double takes the upper 53 bits (the lower bits of xoshiro256+ are the weak ones), so it lies on
the grid k 2^-53 in [0, 1), like numpy's. In the DSMC loop of continuum/dsmc.py (N = 100000,
the scenes of benchmarks/bench_dsmc.py, same run) numba's np.random.random gave 2.5-3.3 million
accepted collisions per second and this generator 5.3-6.6 million; a run is reproducible bit for
bit from its seed on any platform (integer arithmetic only).
"""

from __future__ import annotations

import numpy as np

from closures._compile import kernel

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_INV_2_53 = 1.0 / 9007199254740992.0


@kernel
def seed_state(seed):
    """The xoshiro256+ state (uint64[4]) of the integer ``seed`` in [0, 2^63), by SplitMix64."""
    s = np.empty(4, dtype=np.uint64)
    x = np.uint64(seed)
    for k in range(4):
        x += _GOLDEN
        z = x
        z = (z ^ (z >> np.uint64(30))) * _M1
        z = (z ^ (z >> np.uint64(27))) * _M2
        s[k] = z ^ (z >> np.uint64(31))
    return s


@kernel(inline="always")
def uniform(s):
    """Next double in [0, 1) of the state ``s`` (advanced in place): top 53 bits of s0 + s3."""
    s0, s1, s2, s3 = s[0], s[1], s[2], s[3]
    result = s0 + s3
    t = s1 << np.uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = (s3 << np.uint64(45)) | (s3 >> np.uint64(19))
    s[0], s[1], s[2], s[3] = s0, s1, s2, s3
    return float(result >> np.uint64(11)) * _INV_2_53
