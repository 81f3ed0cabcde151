"""Derivation of the closed-form first-Sonine coefficients of closures.kinetic.rough_sonine.

Run from the repository root:  python benchmarks/rough_sonine_derivation.py [--dim 3|2] [--print]

For constant tangential restitution (mu = inf: every contact sticks) the collision rule is linear
in the velocities, so each dPsi_k W_j of closures.kinetic.sonine is a polynomial in the sampled
variables: the centre-of-mass velocity (N(0, 1/2) per component), the tangential part of c12
(N(0, 2)), its normal speed u (Rayleigh, E[u^n] = 2^n Gamma(1 + n/2)) and the reduced spins
s_1, s_2 (N(0, 1); w = 2 sqrt(lam) s), with the normal k fixed along an axis (isotropy). The
script expands each polynomial with exact rational coefficients (sympy's sparse polynomial ring,
parameters e, eta, q, 1/q, 2 sqrt(lam) as further generators), replaces every monomial by the
product of the variables' moments, and compares the resulting polynomials in (e, eta, q, lam)
with the module's table at random parameter values (relative 1e-12); ``--print`` prints them
factored (the form written in the module). A few seconds per dimension.

``--mc N``: an independent check of the derivation's set-up (the rate weighting, the
Rayleigh normal speed, the frame with k fixed), not sharing code with the package's Monte Carlo:
N pairs of Maxwellian velocities and spins drawn directly, k uniform, the weight |c12.k| on
approaching pairs, the impulse written from momentum and angular-momentum balance; every entry
within 4 standard errors of the closed form at a few (e, beta, q, lam).
"""

from __future__ import annotations

import argparse
import random
import sys
from pathlib import Path

import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.rings import ring

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from closures.kinetic.rough_sonine import production_table  # noqa: E402

E, ETA, Q, LAM = sp.symbols("e eta q lam", positive=True)


def derive(dim):
    """{(k, j): polynomial in e, eta, q, lam} of E_rate[dPsi_k W_j] at mu = inf."""
    names = ("Mx My Mz tx ty u s1x s1y s1z s2x s2y s2z" if dim == 3 else "Mx My t u s1 s2").split()
    R, *gens = ring(" ".join(names) + " e eta q qi sg", QQ)
    nv = len(names)
    v, (e, eta, q, qi, sg) = dict(zip(names, gens[:nv])), gens[nv:]
    half = QQ(1, 2)
    if dim == 3:
        g = [v["tx"], v["ty"], -v["u"]]
        cm = [v["Mx"], v["My"], v["Mz"]]
        s1, s2 = [v["s1x"], v["s1y"], v["s1z"]], [v["s2x"], v["s2y"], v["s2z"]]
        w1, w2 = [sg * a for a in s1], [sg * a for a in s2]
        ws = [a + b for a, b in zip(w1, w2)]
        gt = [v["tx"] - half * ws[1], v["ty"] + half * ws[0], R(0)]  # g_t = c12_t + (1/2) k x w12, k = z
        dc = [-eta * gt[0], -eta * gt[1], (1 + e) * half * v["u"]]
        dw = [2 * eta * qi * (-gt[1]), 2 * eta * qi * gt[0], R(0)]  # (2 eta/q) k x g_t
        nd, nr = 3, 3
    else:
        g = [-v["u"], v["t"]]
        cm = [v["Mx"], v["My"]]
        s1, s2 = [v["s1"]], [v["s2"]]
        w1, w2 = [sg * v["s1"]], [sg * v["s2"]]
        gty = v["t"] - half * (w1[0] + w2[0])  # k = x
        dc = [(1 + e) * half * v["u"], -eta * gty]
        dw = [2 * eta * qi * gty]
        nd, nr = 2, 1
    c1 = [m + half * a for m, a in zip(cm, g)]
    c2 = [m - half * a for m, a in zip(cm, g)]
    p1 = [a + b for a, b in zip(c1, dc)]
    p2 = [a - b for a, b in zip(c2, dc)]
    r1 = [a + b for a, b in zip(w1, dw)]
    r2 = [a + b for a, b in zip(w2, dw)]

    def dot(a, b):
        return sum((x * y for x, y in zip(a, b)), R(0))
    inert = q / 4
    cc1, cc2, pc1, pc2 = dot(c1, c1), dot(c2, c2), dot(p1, p1), dot(p2, p2)
    rr1, rr2, pr1, pr2 = (inert * dot(a, a) for a in (w1, w2, r1, r2))
    dpsi = [R(2), pc1 + pc2 - cc1 - cc2, pr1 + pr2 - rr1 - rr2,
            pc1 ** 2 + pc2 ** 2 - cc1 ** 2 - cc2 ** 2, pr1 ** 2 + pr2 ** 2 - rr1 ** 2 - rr2 ** 2,
            pc1 * pr1 + pc2 * pr2 - cc1 * rr1 - cc2 * rr2]
    if dim == 3:
        dpsi.append(inert * (dot(p1, r1) ** 2 + dot(p2, r2) ** 2 - dot(c1, w1) ** 2 - dot(c2, w2) ** 2))

    def s1f(d, x):
        return QQ(d, 2) - x

    def s2f(d, x):
        return half * x ** 2 - QQ(d + 2, 2) * x + QQ(d * (d + 2), 8)
    x1, x2, y1, y2 = half * cc1, half * cc2, half * dot(s1, s1), half * dot(s2, s2)
    wts = [R(1), s2f(nd, x1) + s2f(nd, x2), s2f(nr, y1) + s2f(nr, y2),
           s1f(nd, x1) * s1f(nr, y1) + s1f(nd, x2) * s1f(nr, y2)]
    if dim == 3:
        wts.append(QQ(3, 20) * (dot(c1, s1) ** 2 - QQ(4, 3) * x1 * y1 + dot(c2, s2) ** 2 - QQ(4, 3) * x2 * y2))
    var = [sp.Rational(1, 2) if n.startswith("M") else (2 if n.startswith("t") else 1) for n in names]
    iu = names.index("u")

    def moment(i, n):
        if i == iu:
            return 2 ** n * sp.gamma(1 + sp.Rational(n, 2))
        return 0 if n % 2 else var[i] ** (n // 2) * sp.factorial2(n - 1)

    def expect(poly):
        out = 0
        for mon, coef in poly.terms():
            val = sp.Rational(coef.numerator, coef.denominator)
            for i in range(nv):
                val *= moment(i, mon[i])
                if val == 0:
                    break
            if val != 0:
                pe, pet, pq, pqi, psg = mon[nv:]
                assert psg % 2 == 0  # odd powers of the spins average out
                out += val * E ** pe * ETA ** pet * Q ** (pq - pqi) * (4 * LAM) ** (psg // 2)
        return sp.expand(out)
    return {(k, j): expect(dpsi[k] * wts[j]) for k in range(len(dpsi)) for j in range(len(wts))}


def independent_mc(dim, e, b, q, lam, n, seed):
    """(mean, se) of E_rate[dPsi_k W_j] by direct sampling (module docstring, ``--mc``)."""
    import numpy as np
    rng = np.random.default_rng(seed)
    nr = 3 if dim == 3 else 1
    c1, c2 = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    w1, w2 = rng.normal(scale=2 * lam ** 0.5, size=(n, 3)), rng.normal(scale=2 * lam ** 0.5, size=(n, 3))
    k = rng.normal(size=(n, 3))
    if dim == 2:
        c1[:, 2] = c2[:, 2] = k[:, 2] = 0.0
        w1[:, :2] = w2[:, :2] = 0.0
    k /= np.linalg.norm(k, axis=1)[:, None]
    gn = np.einsum("ij,ij->i", c1 - c2, k)
    weight = np.where(gn < 0.0, -gn, 0.0) * np.sqrt(np.pi)  # E[|gn|; gn < 0] = 1/sqrt(pi)
    # contact velocity of 1 relative to 2 (m = d = 1, I = q/4): v1 - v2 - (1/2)(w1 + w2) x k
    g = c1 - c2 - 0.5 * np.cross(w1 + w2, k)
    gt = g - np.einsum("ij,ij->i", g, k)[:, None] * k
    # impulse J on 1 (-J on 2): normal part gives g'.k = -e g.k, tangential part g'_t = -b g_t,
    # with dw1 = dw2 = -(1/2) k x J / I; the tangential mobility is 2 (1 + 1/q)
    jay = -0.5 * (1 + e) * gn[:, None] * k - (1 + b) / (2 * (1 + 1 / q)) * gt
    dw = -0.5 * np.cross(k, jay) / (q / 4)
    p1, p2, r1, r2 = c1 + jay, c2 - jay, w1 + dw, w2 + dw

    def sq(a):
        return np.einsum("ij,ij->i", a, a)
    cc1, cc2, pc1, pc2 = sq(c1), sq(c2), sq(p1), sq(p2)
    rr1, rr2, pr1, pr2 = (q / 4 * sq(a) for a in (w1, w2, r1, r2))
    dpsi = [np.full(n, 2.0), pc1 + pc2 - cc1 - cc2, pr1 + pr2 - rr1 - rr2,
            pc1 ** 2 + pc2 ** 2 - cc1 ** 2 - cc2 ** 2, pr1 ** 2 + pr2 ** 2 - rr1 ** 2 - rr2 ** 2,
            pc1 * pr1 + pc2 * pr2 - cc1 * rr1 - cc2 * rr2,
            q / 4 * (np.einsum("ij,ij->i", p1, r1) ** 2 + np.einsum("ij,ij->i", p2, r2) ** 2
                     - np.einsum("ij,ij->i", c1, w1) ** 2 - np.einsum("ij,ij->i", c2, w2) ** 2)]
    s1, s2 = w1 / (2 * lam ** 0.5), w2 / (2 * lam ** 0.5)
    x1, x2, y1, y2 = cc1 / 2, cc2 / 2, sq(s1) / 2, sq(s2) / 2

    def s2f(d, x):
        return x * x / 2 - (d + 2) * x / 2 + d * (d + 2) / 8
    wts = [np.ones(n), s2f(dim, x1) + s2f(dim, x2), s2f(nr, y1) + s2f(nr, y2),
           (dim / 2 - x1) * (nr / 2 - y1) + (dim / 2 - x2) * (nr / 2 - y2),
           0.15 * (np.einsum("ij,ij->i", c1, s1) ** 2 - 4 * x1 * y1 / 3
                   + np.einsum("ij,ij->i", c2, s2) ** 2 - 4 * x2 * y2 / 3) * (dim == 3)]
    f = np.array([[weight * a * b for b in wts] for a in dpsi])
    return f.mean(axis=-1), f.std(axis=-1) / np.sqrt(n)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, choices=(2, 3), nargs="*", default=[3, 2])
    ap.add_argument("--print", action="store_true", help="print the factored polynomials")
    ap.add_argument("--mc", type=int, default=0, help="pairs of the independent sampling check")
    args = ap.parse_args(argv)
    rng = random.Random(1)
    worst = 0.0
    for dim in args.dim:
        table = derive(dim)
        if args.print:
            for (k, j), p in table.items():
                print(f"dim {dim}  E_{k},{j} = {sp.factor(p)}")
        for _ in range(20):
            e, b, q, lam = rng.uniform(0, 1), rng.uniform(-1, 1), rng.uniform(0.05, 0.66), rng.uniform(0, 10)
            eta = (1 + b) * q / (2 * (1 + q))
            mod = production_table(dim, e, b, q, lam)
            for (k, j), p in table.items():
                ref = float(p.subs({E: e, ETA: eta, Q: q, LAM: lam}))
                worst = max(worst, abs(mod[k, j] - ref) / (1.0 + abs(ref)))
        print(f"dim {dim}: {len(table)} entries, module vs derivation, worst relative difference {worst:.2e}")
    if worst > 1e-12:
        raise SystemExit("the module's table differs from the derivation")
    if args.mc:
        import numpy as np
        zmax = 0.0
        for dim in args.dim:
            for e, b, q, lam in ((0.7, 0.5, 0.4, 3.0), (0.9, -0.5, 0.5, 0.8), (0.5, 0.9, 0.25, 6.0)):
                mean, se = np.zeros((7, 5)), np.zeros((7, 5))
                chunks = max(1, args.mc // 500_000)
                for c in range(chunks):
                    m, s_ = independent_mc(dim, e, b, q, lam, args.mc // chunks, seed=c)
                    mean += m / chunks
                    se += s_ ** 2 / chunks ** 2
                z = np.abs(mean - production_table(dim, e, b, q, lam)) / np.maximum(np.sqrt(se), 1e-300)
                zmax = max(zmax, float(z.max()))
                print(f"dim {dim} e {e} beta {b} q {q} lam {lam}: largest |MC - closed form| = {z.max():.2f} s.e.")
        if zmax > 4.0:
            raise SystemExit("the independent sampling disagrees with the closed form")


if __name__ == "__main__":
    main()
