#!/usr/bin/env python3
"""Minimax coefficients for src/relief/math/fast_inverse_trig.h (run with Debian's /usr/bin/python3,
which has numpy). Remez's second algorithm (E. Ya. Remez 1934; J.-M. Muller, "Elementary Functions:
Algorithms and Implementation", 3rd ed. 2016, §3.6) on a dense grid, in double precision:

  atan(z) ~ z * P(z^2)            on z in [0, tan(pi/8)], absolute error
  acos(a) ~ sqrt(1 - a) * Q(a)    on a in [0, 1],         absolute error

Prints the coefficients as C++ float literals (lowest degree first) and each fit's error.
"""
import numpy as np


def remez(basis, f, lo, hi, n, weight=lambda x: np.ones_like(x), iters=40, grid=200001):
    """Coefficients c minimising max |weight(x) * (sum_k c_k basis_k(x) - f(x))| over [lo, hi]."""
    xs = np.linspace(lo, hi, grid)
    # Start from the Chebyshev extrema mapped onto [lo, hi].
    ref = 0.5 * (lo + hi) - 0.5 * (hi - lo) * np.cos(np.pi * np.arange(n + 1) / n)
    for _ in range(iters):
        a = np.zeros((n + 1, n + 1))
        for k in range(n):
            a[:, k] = basis(k, ref) * weight(ref)
        a[:, n] = (-1.0) ** np.arange(n + 1)
        sol = np.linalg.solve(a, f(ref) * weight(ref))
        c = sol[:n]
        err = weight(xs) * (sum(c[k] * basis(k, xs) for k in range(n)) - f(xs))
        # New reference: the extremum of each run of equal sign (n + 1 alternating points).
        sign = np.sign(err)
        sign[sign == 0] = 1
        starts = np.concatenate(([0], np.nonzero(np.diff(sign))[0] + 1, [len(xs)]))
        ext = [s + int(np.argmax(np.abs(err[s:e]))) for s, e in zip(starts[:-1], starts[1:])]
        while len(ext) > n + 1:  # drop the smallest at an end
            if abs(err[ext[0]]) < abs(err[ext[-1]]):
                ext = ext[1:]
            else:
                ext = ext[:-1]
        if len(ext) < n + 1:
            break
        ref = xs[ext]
    return c, np.max(np.abs(err))


def show(name, c, err):
    print(f"{name}: max error {err:.3e}")
    print("  " + ", ".join(f"{np.float32(x)!r}f".replace("np.float32(", "").replace(")", "") for x in c))


if __name__ == "__main__":
    t8 = np.tan(np.pi / 8)
    # atan: basis z * (z^2)^k over z.
    c, e = remez(lambda k, z: z * z ** (2 * k), np.arctan, 0.0, t8, 5)
    show("atan  z*P(z^2), 5 terms", c, e)
    c, e = remez(lambda k, a: np.sqrt(1 - a) * a ** k, np.arccos, 0.0, 1.0, 8)
    show("acos  sqrt(1-a)*Q(a), 8 terms", c, e)
