"""Interpolation of structural tables as CasADi expressions (pure functions).

Every function takes the table as numbers and the query as a float or CasADi SX, and
returns the same kind, so the laws are tested with floats and used in ``equations()``:

* :func:`grid` -- check a table's abscissae (finite, strictly increasing, >= 2 points);
* :func:`interp1` -- ``linear``, ``previous`` (zero-order hold) or ``pchip`` (monotone
  C¹ cubic, Fritsch & Carlson 1980, as scipy's PchipInterpolator) between the points,
  and ``hold``, ``linear`` or ``periodic`` outside them;
* :func:`bilinear` -- a 2-D table on a rectangular grid, end values held outside;
* :func:`repeat` -- the times of a periodic table's points up to an end time (breakpoints).
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

METHODS = ("linear", "previous", "pchip")
EXTRAPOLATIONS = ("hold", "linear", "periodic")
_WRAP_TOL = 1e-12        # periods: a wrap time rounded down by float error still wraps


def grid(values, what="the table's abscissae") -> np.ndarray:
    """``values`` as a float array; ValueError unless finite, >= 2 and strictly increasing."""
    x = np.asarray(values, dtype=float).ravel()
    if x.size < 2 or not np.all(np.isfinite(x)):
        raise ValueError(f"{what} need at least 2 finite numbers (got {x.size})")
    bad = np.where(np.diff(x) <= 0)[0]
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{what} must be strictly increasing: point {i + 2} ({x[i + 1]:g}) "
                         f"is not above point {i + 1} ({x[i]:g})")
    return x


def _pieces(xs, pieces, q):
    """``pieces[i]`` on [xs[i], xs[i+1]); the first below xs[1], the last from xs[-2]."""
    expr = pieces[-1]
    for i in range(len(pieces) - 2, -1, -1):
        expr = ca.if_else(q < xs[i + 1], pieces[i], expr)
    return expr


def _segments(xs, ys, q, method):
    """The interpolant inside [xs[0], xs[-1]] and its end slopes (for linear extrapolation)."""
    n = len(xs) - 1
    if method == "previous":
        return _pieces(xs, [ys[i] for i in range(n)] + [ys[n]], q), 0.0, 0.0
    if method == "pchip":
        from scipy.interpolate import PchipInterpolator   # slow import: only when used
        p = PchipInterpolator(xs, ys)
        c, pieces = p.c, []                        # c[:, i]: cubic in (q - xs[i])
        for i in range(n):
            h = q - xs[i]
            pieces.append(((c[0, i] * h + c[1, i]) * h + c[2, i]) * h + c[3, i])
        slopes = p.derivative()(xs[[0, -1]])
        return _pieces(xs, pieces, q), float(slopes[0]), float(slopes[1])
    slope = np.diff(ys) / np.diff(xs)
    pieces = [ys[i] + slope[i] * (q - xs[i]) for i in range(n)]
    return _pieces(xs, pieces, q), float(slope[0]), float(slope[-1])


def interp1(xs, ys, q, method="linear", extrapolation="hold"):
    """Table ``(xs, ys)`` at ``q``.

    Outside [xs[0], xs[-1]]: ``hold`` keeps the end values; ``linear`` continues with the
    end slopes (a ``previous`` table holds); ``periodic`` repeats the table with period
    xs[-1] - xs[0] (the last point's value is reached only as the limit of its segment:
    write the first value again at the end for a continuous signal).
    """
    xs, ys = grid(xs), np.asarray(ys, dtype=float).ravel()
    if ys.shape != xs.shape or not np.all(np.isfinite(ys)):
        raise ValueError(f"the table needs as many finite values as abscissae "
                         f"(got {ys.size} values for {xs.size} points)")
    if method not in METHODS or extrapolation not in EXTRAPOLATIONS:
        raise ValueError(f"method must be one of {METHODS}, extrapolation one of "
                         f"{EXTRAPOLATIONS}")
    x0, xn = float(xs[0]), float(xs[-1])
    if extrapolation == "periodic":
        period = xn - x0
        phase = (q - x0) / period + _WRAP_TOL
        q = x0 + (phase - ca.floor(phase)) * period
    inner, s0, sn = _segments(xs, ys, ca.fmin(ca.fmax(q, x0), xn), method)
    if extrapolation != "linear":
        return inner
    below = float(ys[0]) + s0 * (q - x0)
    above = float(ys[-1]) + sn * (q - xn)
    return ca.if_else(q < x0, below, ca.if_else(q > xn, above, inner))


def bilinear(x1, x2, table, q1, q2):
    """Bilinear interpolation of ``table[i][j]`` at (x1[i], x2[j]); end values held outside."""
    x1, x2 = grid(x1, "the row abscissae x1"), grid(x2, "the column abscissae x2")
    v = np.asarray(table, dtype=float)
    if v.shape != (x1.size, x2.size) or not np.all(np.isfinite(v)):
        raise ValueError(f"the table must be {x1.size} rows (x1) of {x2.size} finite values "
                         f"(x2), got shape {v.shape}")
    rows = [interp1(x2, v[i], q2) for i in range(x1.size)]
    q1 = ca.fmin(ca.fmax(q1, float(x1[0])), float(x1[-1]))
    pieces = [rows[i] + (rows[i + 1] - rows[i]) * (q1 - x1[i]) / (x1[i + 1] - x1[i])
              for i in range(x1.size - 1)]
    return _pieces(x1, pieces, q1)


def repeat(xs, t_end, periodic):
    """The table points in (0, t_end), repeated with period xs[-1] - xs[0] if periodic."""
    xs = [float(x) for x in xs]
    if not periodic:
        return [x for x in xs if 0.0 < x < t_end]
    period = xs[-1] - xs[0]
    k0 = math.floor((0.0 - xs[0]) / period)
    k1 = math.ceil((t_end - xs[0]) / period)
    out = {x + k * period for k in range(k0, k1 + 1) for x in xs[:-1]}
    return sorted(t for t in out if 0.0 < t < t_end)
