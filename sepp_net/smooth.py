"""C¹ regularised functions for DAE-friendly models (CasADi SX or floats).

Non-smooth terms (sign, |x|, max, sqrt near 0) make IDAS crawl or fail: its Newton
iteration and error estimate assume a smooth residual, so a kink forces the step size down
at every crossing (Hindmarsh et al., "SUNDIALS: Suite of nonlinear and differential/
algebraic equation solvers", ACM TOMS 31(3), 2005; Cellier & Kofman, *Continuous System
Simulation*, Springer 2006, ch. 9). Components use these instead; ``reg_root`` is
Modelica.Fluid.Utilities.regRoot.
"""
from __future__ import annotations

import casadi as ca


def softplus(a, eps):
    """Smooth ``max(a, 0)``: ``eps*log(1+exp(a/eps))`` written without overflow."""
    return eps * ca.log1p(ca.exp(-ca.fabs(a) / eps)) + ca.fmax(a, 0)


def smooth_max(a, b, eps):
    """Smooth ``max(a, b)`` with transition width ``eps``."""
    return b + softplus(a - b, eps)


def smooth_sat(a, lo, hi, eps):
    """Smooth saturation of ``a`` to ``[lo, hi]`` (softplus corners of width ``eps``).

    ``lo + softplus(a - lo) - softplus(a - hi)``, which by ``softplus(x) = x +
    softplus(-x)`` is also ``hi - softplus(hi - a) + softplus(lo - a)``. The first form
    cancels above ``hi`` (1e17 - (1e17 - 10) is 16 in floats), the second does not: it is
    taken there, so the result is exact to rounding for inputs of any magnitude,
    infinities included. The two forms are one function, so the switch adds no kink.
    (Limits ~1e15 times larger than the signal lose its digits: leave such a signal
    unlimited instead.)

    >>> [float(smooth_sat(u, 0.0, 10.0, 0.01)) for u in (-1e300, 5.0, 1e17, float("inf"))]
    [0.0, 5.0, 10.0, 10.0]
    """
    below = lo + softplus(a - lo, eps) - softplus(a - hi, eps)
    above = hi - softplus(hi - a, eps) + softplus(lo - a, eps)
    return ca.if_else(a > hi, above, below)


def smooth_sign(x, eps):
    """``tanh(x/eps)``: a sign with a linear core of width ``eps``."""
    return ca.tanh(x / eps)


def reg_root(x, delta):
    """Modelica ``regRoot``: ``sqrt(|x|)*sign(x)`` with a linear core, ``x/(x²+δ²)^¼``."""
    return x / (x * x + delta * delta) ** 0.25


def smooth_abs(x, eps):
    """``sqrt(x² + eps²)``: |x| with a round bottom of width ``eps``."""
    return ca.sqrt(x * x + eps * eps)


def sat(a, lo, hi):
    """Hard saturation (C⁰); use for command limits that are physical clamps."""
    return ca.fmin(ca.fmax(a, lo), hi)
