#!/usr/bin/env python3
"""Fit the polynomial coefficients of SolveSinhcRatio (core/geometry/catenary.cpp).

SolveSinhcRatio solves sinh(A)/A = 1 + rho for A > 0 without open-ended iteration: a fitted start
that one Halley step (or, for rho < 0.35, none) takes to full precision. This script recomputes
every coefficient table of that function (f(A) = sinh(A)/A, y = A²):

* kSmallQ         Q(rho) = (A² − 6·rho)/rho² on rho ∈ [0, 0.35], degree 12;
* kMidGuess       A/sqrt(rho) in v = rho − 0.875 on v ∈ [−0.525, 0.525], degree 5;
* kMidSinhc       (f(A) − 1)/y in u = y − 4.1 on u ∈ [−2.2, 2.2], degree 8;
* kMidSinhcD1     f'(A)/A in the same u, degree 6;
* kMidSinhcD2     f''(A) in the same u, degree 3;
* kLargeGuess[k]  A in t ∈ [−1, 1) at rho = 2^k·(t + 3)/2/kBinadeScale, k = 0 … 30, degree 5
                  (binade k of s = rho·kBinadeScale, t = 2·mantissa(s) − 3, as the C++ indexes).

Each fit is Chebyshev interpolation at the degree + 1 Chebyshev–Gauss nodes, converted to
monomial coefficients (lowest degree first) and rounded to double: the algorithm of
mpmath.chebyfit, with which the committed tables were made. Here it runs in 60-digit decimal
arithmetic (Python's decimal module; A by Newton's method to ~1e-55), which reproduces every
committed coefficient bit for bit.

Usage::

    python3 scripts/fit_catenary_start.py            # the tables as C++, and the fit errors
    python3 scripts/fit_catenary_start.py --check    # also compare with core/geometry/catenary.cpp

The fit errors printed are those catenary.cpp's comment quotes (of the exact interpolants, before
rounding to double; relative, sampled at 400 Chebyshev-spaced points per interval); the script
exits 1 if one exceeds its quoted bound. ``--check`` also exits 1 unless every coefficient in
catenary.cpp equals the fitted double to within ``--tolerance`` (relative; default 0, i.e.
bit-identical). Needs numpy; takes about 10 s.
"""

import argparse
import decimal
import pathlib
import re
import sys
from decimal import Decimal

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]
CATENARY_CPP = REPO / "core" / "geometry" / "catenary.cpp"

decimal.getcontext().prec = 60
ONE = Decimal(1)
HALF = Decimal("0.5")
TOL = Decimal(10) ** -55


def pi():
    """pi to the context precision (Machin's formula)."""

    def arctan_inv(n):
        x = ONE / n
        x2 = x * x
        total, term, k = x, x, 1
        while True:
            term *= -x2
            delta = term / (2 * k + 1)
            if abs(delta) < TOL * TOL:
                return total
            total += delta
            k += 1

    return 4 * (4 * arctan_inv(5) - arctan_inv(239))


PI = pi()


def cospi(q):
    """cos(pi·q), reduced to pi·q ∈ [0, pi] so that the Taylor series cannot cancel."""
    q = abs(q) % 2
    if q > 1:
        q = 2 - q
    x = PI * q
    x2 = x * x
    total, term, k = ONE, ONE, 0
    while True:
        term *= -x2 / ((2 * k + 1) * (2 * k + 2))
        if abs(term) < TOL * TOL:
            return total
        total += term
        k += 1


def sinh_cosh(x):
    if abs(x) < HALF:  # the series: exp would cancel
        x2 = x * x
        s, term, k = x, x, 1
        while True:
            term *= x2 / ((2 * k) * (2 * k + 1))
            if abs(term) < TOL * TOL * abs(s):
                break
            s += term
            k += 1
        return s, (ONE + s * s).sqrt()
    e = x.exp()
    return (e - 1 / e) / 2, (e + 1 / e) / 2


def sinhc_minus_one(A):
    """f(A) − 1 = sinh(A)/A − 1 without cancellation."""
    if A < 1:
        y = A * A
        total, term, k = Decimal(0), ONE, 0
        while True:
            term *= y / ((2 * k + 2) * (2 * k + 3))
            if term < TOL * TOL:
                return total
            total += term
            k += 1
    s, _ = sinh_cosh(A)
    return s / A - 1


def solve_A(rho):
    """The root A > 0 of sinh(A)/A = 1 + rho, by Newton's method."""
    r = 1 + rho
    A = (6 * rho).sqrt() if rho < 1 else (2 * r).ln() + (2 * r).ln().ln() if rho > 10 else 2 * ONE
    for _ in range(200):
        s, c = sinh_cosh(A)
        step = (sinhc_minus_one(A) - rho) / (c / A - s / (A * A))
        A -= step
        if abs(step) < TOL * A:
            return A
    raise RuntimeError(f"no convergence at rho = {rho}")


def f_derivatives(A):
    """f'(A)/A and f''(A) for f(A) = sinh(A)/A."""
    s, c = sinh_cosh(A)
    d1 = (A * c - s) / A**3
    d2 = s / A - 2 * c / A**2 + 2 * s / A**3
    return d1, d2


def chebyfit(func, lo, hi, n):
    """mpmath.chebyfit: the degree n − 1 Chebyshev interpolant of func on [lo, hi], as monomial
    coefficients of the interval's own variable, lowest degree first."""
    half_width, mid = (hi - lo) / 2, (hi + lo) / 2
    nodes = [cospi((k + HALF) / n) for k in range(n)]
    values = [func(t * half_width + mid) for t in nodes]
    c = []
    for j in range(n):
        s = sum(values[k] * cospi(j * (k + HALF) / n) for k in range(n))
        c.append(2 * s / n)
    # T_j(alpha·x + beta) as monomials in x, by the three-term recurrence.
    alpha, beta = 1 / half_width, -mid / half_width
    t_prev, t_cur = [ONE], [beta, alpha]
    d = [Decimal(0)] * n
    d[0] = c[0] / 2
    if n > 1:
        d[0] += c[1] * beta
        d[1] += c[1] * alpha
    for j in range(2, n):
        t_next = [Decimal(0)] * (j + 1)
        for i, coefficient in enumerate(t_cur):
            t_next[i] += 2 * beta * coefficient
            t_next[i + 1] += 2 * alpha * coefficient
        for i, coefficient in enumerate(t_prev):
            t_next[i] -= coefficient
        t_prev, t_cur = t_cur, t_next
        for i, coefficient in enumerate(t_cur):
            d[i] += c[j] * coefficient
    return d


def polyval(coefficients, x):
    total = Decimal(0)
    for coefficient in reversed(coefficients):
        total = total * x + coefficient
    return total


# ---- the fits -------------------------------------------------------------------------------
# Each returns (coefficients as doubles, the exact function, variable interval).

MID_CENTRE, MID_HALF = Decimal("0.875"), Decimal("0.525")
Y_CENTRE, Y_HALF = Decimal("4.1"), Decimal("2.2")
# The double kBinadeScale (1/1.4 rounded): SolveSinhcRatio takes the binade and mantissa of
# s = rho·kBinadeScale, so binade k covers rho = s/kBinadeScale for s ∈ [2^k, 2^(k+1)).
BINADE_SCALE = Decimal(1 / 1.4)
LARGE_BINADES = 31


def small_q(rho):
    return (solve_A(rho) ** 2 - 6 * rho) / rho**2


def mid_guess(v):
    rho = v + MID_CENTRE
    return solve_A(rho) / rho.sqrt()


def mid_sinhc(u):
    y = u + Y_CENTRE
    return sinhc_minus_one(y.sqrt()) / y


def mid_sinhc_d1(u):
    return f_derivatives((u + Y_CENTRE).sqrt())[0]


def mid_sinhc_d2(u):
    return f_derivatives((u + Y_CENTRE).sqrt())[1]


def large_guess(k):
    scale = Decimal(2) ** k / 2 / BINADE_SCALE
    return lambda t: solve_A(scale * (t + 3))


def fits():
    """(name, index or None, function, lo, hi, terms)."""
    table = [
        ("kSmallQ", None, small_q, Decimal(0), Decimal("0.35"), 13),
        ("kMidGuess", None, mid_guess, -MID_HALF, MID_HALF, 6),
        ("kMidSinhc", None, mid_sinhc, -Y_HALF, Y_HALF, 9),
        ("kMidSinhcD1", None, mid_sinhc_d1, -Y_HALF, Y_HALF, 7),
        ("kMidSinhcD2", None, mid_sinhc_d2, -Y_HALF, Y_HALF, 4),
    ]
    for k in range(LARGE_BINADES):
        table.append(("kLargeGuess", k, large_guess(k), -ONE, ONE, 6))
    return table


# ---- fit errors ------------------------------------------------------------------------------


def error_samples(lo, hi, count=400):
    """Chebyshev-spaced points of [lo, hi] (where interpolation errors peak), ends included."""
    half_width, mid = (hi - lo) / 2, (hi + lo) / 2
    return [mid - half_width * cospi(Decimal(i) / (count - 1)) for i in range(count)]


def fit_error(name, func, coefficients, lo, hi):
    """The fit's maximum error in the measure catenary.cpp's comment quotes for the table:
    relative to A² for kSmallQ (A² = 6·rho + rho²·Q is what the square root sees), else
    relative to the fitted function (for kMidGuess and kLargeGuess: of the start A0)."""
    worst = Decimal(0)
    for x in error_samples(lo, hi):
        if name == "kSmallQ" and x == 0:
            continue  # Q's limit −9/5 is not evaluable as a quotient; rho² weighs it by 0 anyway
        exact = func(x)
        error = abs(polyval(coefficients, x) - exact)
        if name == "kSmallQ":
            worst = max(worst, x * x * error / (6 * x + x * x * exact))
        else:
            worst = max(worst, error / abs(exact))
    return float(worst)


# The bounds catenary.cpp's comment quotes (for the derivative tables: what Halley's step needs).
QUOTED_BOUNDS = {
    "kSmallQ": 4e-18,
    "kMidGuess": 3e-7,
    "kMidSinhc": 6e-19,
    "kMidSinhcD1": 1e-11,
    "kMidSinhcD2": 1e-4,
    "kLargeGuess": 2.6e-6,
}


# ---- output and comparison ----------------------------------------------------------------------


def cpp_array(name, index, coefficients):
    body = ", ".join(repr(c) for c in coefficients)
    if index is None:
        return f"constexpr double {name}[{len(coefficients)}] = {{{body}}};"
    return f"    {{{body}}},  // binade {index}"


def parse_cpp(text):
    """{name: list of doubles} for the 1-D tables, and a list of rows for kLargeGuess."""
    tables = {}
    number = r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?"
    for name in ("kSmallQ", "kMidGuess", "kMidSinhc", "kMidSinhcD1", "kMidSinhcD2"):
        match = re.search(rf"constexpr double {name}\[\d+\] = \{{(.*?)\}};", text, re.S)
        if not match:
            raise SystemExit(f"fit_catenary_start: {name} not found in {CATENARY_CPP}")
        tables[name] = [float(x) for x in re.findall(number, match.group(1))]
    match = re.search(r"constexpr double kLargeGuess\[\w+\]\[6\] = \{(.*?)\n\};", text, re.S)
    if not match:
        raise SystemExit(f"fit_catenary_start: kLargeGuess not found in {CATENARY_CPP}")
    rows = re.findall(r"\{([^{}]*)\}", match.group(1))
    tables["kLargeGuess"] = [[float(x) for x in re.findall(number, row)] for row in rows]
    return tables


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true",
                        help="compare with the tables in core/geometry/catenary.cpp")
    parser.add_argument("--tolerance", type=float, default=0.0,
                        help="allowed relative difference per coefficient for --check (default 0)")
    args = parser.parse_args(argv)

    results = []
    for name, index, func, lo, hi, terms in fits():
        exact = chebyfit(func, lo, hi, terms)
        results.append((name, index, func, lo, hi, exact, [float(c) for c in exact]))

    large_printed = False
    for name, index, _func, _lo, _hi, _, coefficients in results:
        if index is None:
            print(cpp_array(name, index, coefficients))
        else:
            if not large_printed:
                print("constexpr double kLargeGuess[kLargeBinades][6] = {")
                large_printed = True
            print(cpp_array(name, index, coefficients))
    print("};")

    print("\nmaximum relative fit error (kLargeGuess: of the worst binade)")
    worst_by_table = {}
    for name, _index, func, lo, hi, exact, _ in results:
        error = fit_error(name, func, exact, lo, hi)
        worst_by_table[name] = max(worst_by_table.get(name, 0.0), error)
    failed = False
    for name, error in worst_by_table.items():
        ok = error <= QUOTED_BOUNDS[name]
        failed |= not ok
        print(f"  {name:12s} {error:.2e}  (catenary.cpp: ≤ {QUOTED_BOUNDS[name]:.1e})"
              f"{'' if ok else '  EXCEEDED'}")

    if not args.check:
        return 1 if failed else 0
    committed = parse_cpp(CATENARY_CPP.read_text())
    mismatches = 0
    worst_difference = 0.0
    for name, index, _func, _lo, _hi, _, coefficients in results:
        table = committed[name] if index is None else committed[name][index]
        if len(table) != len(coefficients):
            print(f"{name}{'' if index is None else f'[{index}]'}: {len(table)} coefficients in "
                  f"catenary.cpp, {len(coefficients)} fitted")
            mismatches += 1
            continue
        fitted = np.array(coefficients)
        difference = np.abs(np.array(table) - fitted) / np.maximum(np.abs(fitted), 1e-300)
        worst_difference = max(worst_difference, float(difference.max()))
        for i in np.nonzero(difference > args.tolerance)[0]:
            where = f"{name}{'' if index is None else f'[{index}]'}[{i}]"
            print(f"{where}: catenary.cpp {table[i]!r}, fitted {coefficients[i]!r}")
            mismatches += 1
    if len(committed["kLargeGuess"]) != LARGE_BINADES:
        print(f"kLargeGuess: {len(committed['kLargeGuess'])} binades in catenary.cpp, "
              f"{LARGE_BINADES} fitted")
        mismatches += 1
    count = sum(len(r[6]) for r in results)
    print(f"\n--check: {count} coefficients, {mismatches} differ by more than "
          f"{args.tolerance:g} (relative); largest difference {worst_difference:.1e}")
    return 1 if (mismatches or failed) else 0


if __name__ == "__main__":
    sys.exit(main())
