#!/usr/bin/env python3
"""Coefficients of mikktspace.hpp's acos lanes (acos4d): asin(y) = y + y z P(z), z = y^2 in [0, 1/4].

P(z) = sum_{n>=1} C(2n, n) / (4^n (2n + 1)) z^(n-1), the Taylor series of (asin(y) - y) / y^3, evaluated
exactly in rationals (79 terms: the rest is below 0.25^79), is interpolated at the Chebyshev nodes of
[0, 1/4] by a polynomial of degree DEG (default 10), solved exactly, rounded to doubles. Prints the
coefficients, lowest first, and (on stderr) the largest relative error of the resulting asin on a
2001-point grid of [0, 1/4].
    python3 tools/fit_acos.py [DEG]
"""
import math
import sys
from fractions import Fraction as F

SERIES = [F(math.comb(2 * n, n), 4 ** n * (2 * n + 1)) for n in range(1, 80)]


def p_exact(z):
    s, zp = F(0), F(1)
    for c in SERIES:
        s += c * zp
        zp *= z
    return s


def fit(deg):
    n = deg + 1
    nodes = [F(0.125 + 0.125 * math.cos(math.pi * (k + 0.5) / n)) for k in range(n)]
    rows = [[z ** j for j in range(n)] + [p_exact(z)] for z in nodes]
    for i in range(n):  # Gauss-Jordan, exact
        piv = max(range(i, n), key=lambda r: abs(rows[r][i]))
        rows[i], rows[piv] = rows[piv], rows[i]
        for r in range(n):
            if r != i and rows[r][i] != 0:
                f = rows[r][i] / rows[i][i]
                rows[r] = [a - f * b for a, b in zip(rows[r], rows[i])]
    return [float(rows[i][n] / rows[i][i]) for i in range(n)]


def main():
    deg = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    coef = fit(deg)
    worst = 0.0
    for k in range(2001):
        z = F(k, 8000)
        pz = sum(F(c) * z ** j for j, c in enumerate(coef))
        exact = p_exact(z)
        worst = max(worst, float(abs((pz - exact) * z / (1 + z * exact))))
    for c in coef:
        print(repr(c))
    print(f"max relative error of asin on [0, 1/2]: {worst:.3g}", file=sys.stderr)


if __name__ == "__main__":
    main()
