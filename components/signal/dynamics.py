"""Continuous linear and rate blocks: transfer function, Padé transport delay, integrator
with limits, filtered derivative, slew-rate limiter.

A transfer function ``num(s)/den(s)`` (coefficients highest power first, as MATLAB and
Modelica.Blocks.Continuous.TransferFunction) is realised in controllable canonical form
(Franklin, Powell & Emami-Naeini, "Feedback Control of Dynamic Systems", the chapter on
state-space design): with
``den`` divided by its leading coefficient, ``den = s^n + a_{n-1} s^{n-1} + ... + a_0``
and ``num = b_n s^n + ... + b_0``::

    dx_k/dt = x_{k+1}  (k < n),    dx_n/dt = u - Σ a_i x_{i+1}
    y = Σ (b_i - a_i b_n) x_{i+1} + b_n u

so x_1 is u filtered by 1/den(s). A block declares ``MAX_ORDER`` states and drops
(:meth:`Component.drop`) those its order does not use.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from sepp_net import smooth
from sepp_net.component import Component, Input, Output, Param, State

MAX_ORDER = 8


def monic(num, den):
    """``(b, a)``: num and den divided by den's leading coefficient, as float arrays
    lowest power first, b padded to len(a) + 1 (a excludes the leading 1)."""
    num = np.atleast_1d(np.asarray(num, dtype=float))
    den = np.atleast_1d(np.asarray(den, dtype=float))
    if den.size < 1 or num.size < 1 or not (np.all(np.isfinite(num))
                                            and np.all(np.isfinite(den))):
        raise ValueError("num and den must be non-empty lists of finite numbers")
    if den[0] == 0:
        raise ValueError("the leading coefficient of den (its highest power) must not be 0")
    n = den.size - 1
    if num.size > den.size:
        raise ValueError(f"the transfer function must be proper: num has degree "
                         f"{num.size - 1} > den degree {n}")
    if n > MAX_ORDER:
        raise ValueError(f"den has degree {n}; at most {MAX_ORDER} is supported")
    b = np.zeros(n + 1)
    b[:num.size] = num[::-1] / den[0]
    return b, den[::-1][:-1] / den[0]


def canonical_rates(x, u, b, a, time_scale=1.0):
    """Controllable canonical form of ``b(σ)/(σ^n + a(σ))`` with σ = s·time_scale:
    returns ``(dx/dt list, y)`` for the states ``x`` (len n) and input ``u``."""
    n = len(a)
    d = float(b[n])
    if n == 0:                                     # a static gain
        return [], d * u
    last = u - sum(float(a[i]) * x[i] for i in range(n))
    rates = [x[k + 1] / time_scale for k in range(n - 1)] + [last / time_scale]
    y = d * u + sum((float(b[i]) - float(a[i]) * d) * x[i] for i in range(n))
    return rates, y


def pade(order):
    """Numerator and denominator (highest power first) of the [n/n] Padé approximant of
    ``exp(-σ)``: ``c_k = (2n-k)! n! / ((2n)! k! (n-k)!)``, den = Σ c_k σ^k,
    num = Σ c_k (-σ)^k (Franklin, Powell & Emami-Naeini, Padé approximation of a delay)."""
    n = order
    c = [math.factorial(2 * n - k) * math.factorial(n)
         / (math.factorial(2 * n) * math.factorial(k) * math.factorial(n - k))
         for k in range(n + 1)]
    den = c[::-1]
    num = [ck * (-1) ** k for k, ck in enumerate(c)][::-1]
    return num, den


class _CanonicalForm(Component):
    """States x1..x8 of a controllable canonical form; unused ones are dropped."""
    x1 = State("1", doc="canonical state 1 (u filtered by 1/den)")
    x2 = State("1", doc="canonical state 2 (dropped above the order)")
    x3 = State("1", doc="canonical state 3 (dropped above the order)")
    x4 = State("1", doc="canonical state 4 (dropped above the order)")
    x5 = State("1", doc="canonical state 5 (dropped above the order)")
    x6 = State("1", doc="canonical state 6 (dropped above the order)")
    x7 = State("1", doc="canonical state 7 (dropped above the order)")
    x8 = State("1", doc="canonical state 8 (dropped above the order)")

    def realise(self, b, a, u, time_scale=1.0):
        """der() of the n used states, drop() of the others; returns y."""
        states = [getattr(self, f"x{k}") for k in range(1, MAX_ORDER + 1)]
        n = len(a)
        rates, y = canonical_rates(states[:n], u, b, a, time_scale)
        for s, r in zip(states, rates):
            self.der(s, r)
        for s in states[n:]:
            self.drop(s, 0.0)
        return y


class TransferFunction(_CanonicalForm, type_name="signal.TransferFunction"):
    """Transfer function ``y = num(s)/den(s) · u``, proper (deg num <= deg den <= 8).

    ``num``, ``den``: coefficients, highest power first (``den: [1, 2, 1]`` is
    s² + 2s + 1). Realised in controllable canonical form (module doc), starting at rest
    (x = 0); states above the order are dropped. Source: Modelica.Blocks.Continuous.
    TransferFunction; Franklin, Powell & Emami-Naeini (canonical forms). Reference
    test: step responses of (s + 2)/(s + 1) and ω²/(s² + 2ζωs + ω²) against their
    closed forms.
    """
    u = Input("*", doc="input")
    num = Param("1", default=[1.0], structural=True, doc="numerator, highest power first")
    den = Param("1", structural=True, doc="denominator, highest power first (leading ≠ 0)")
    y = Output("*", rule="u", doc="output (a transfer function of pure numbers)")

    def equations(self):
        b, a = monic(self.num, self.den)
        self.eq(self.y, self.realise(b, a, self.u))


class TransportDelay(_CanonicalForm, type_name="signal.TransportDelay"):
    """Transport delay ``y(t) ≈ u(t - T)`` by the [n/n] Padé approximant of exp(-sT).

    ``e^{-sT} ≈ P(-sT)/P(sT)``, ``P(σ) = Σ c_k σ^k``, ``c_k = (2n-k)! n!/((2n)! k! (n-k)!)``
    (n = ``order``, 1..8), realised in controllable canonical form in the scaled time t/T.
    It is all-pass (gain 1 at every frequency) with phase ``-2 arg P(jωT)``, which follows
    the true -ωT to within 1° up to ωT = 0.61, 1.72, 3.08, 4.56, 6.12, 7.74, 9.40, 11.09
    for n = 1..8 (so pick n with ωT of the fastest signal below that); a step comes
    out with the Gibbs-like ripple of a rational approximation, and (-1)^n at t = 0+.
    ``delay`` is an ordinary (non-structural) parameter > 0. Source: Franklin, Powell &
    Emami-Naeini (Padé approximation of a delay); Modelica.Blocks.Nonlinear.
    PadeDelay. Reference test: phase at a frequency against -2 arg P(jωT) and gain 1.
    """
    u = Input("*", doc="input")
    delay = Param("s", default=0.1, min=0, min_open=True, doc="delay T")
    order = Param("1", default=4, structural=True, choices=tuple(range(1, MAX_ORDER + 1)),
                  doc="Padé order n (numerator and denominator degree)")
    y = Output("*", rule="u", doc="delayed input")

    def equations(self):
        b, a = monic(*pade(int(self.order)))
        self.eq(self.y, self.realise(b, a, self.u, self.delay))


class LimIntegrator(Component, type_name="signal.LimIntegrator"):
    """Integrator with limits: ``dy/dt = k u`` while y_min < y < y_max, held at a limit
    while k u pushes outwards, leaving it as soon as k u turns (conditional integration).

    With r = k u: ``dy/dt = r - h_hi(y) max(r, 0) - h_lo(y) min(r, 0)``, where the gates
    h rise from 0 to 1 as a C¹ smoothstep 3s² - 2s³ over the last ``y_eps`` before each
    limit (y_eps = 0: 1e-6·(y_max - y_min)). So y never passes a limit it approaches,
    reaches it to within y_eps, and is a pure integral farther than y_eps from the
    limits. y0 should lie inside the limits. Source: Modelica.Blocks.Continuous.
    LimIntegrator (made continuous: no events). Reference test: ramp k u t, clamp at
    the limit, leaving at the reversal with slope k u.
    """
    u = Input("*", doc="input")
    k = Param("*", default=1.0, doc="integrator gain")
    y_min = Param("*", default=-1.0, rule="y", doc="lower limit")
    y_max = Param("*", default=1.0, rule="y", doc="upper limit (> y_min)", above="y_min")
    y_eps = Param("*", default=0.0, min=0, rule="y",
                  doc="width of the gate before a limit; 0 = 1e-6·range")
    y0 = Param("*", default=0.0, rule="y", doc="initial output (inside the limits)")
    y_state = State("*", start="y0", rule="y", doc="integral (the output)")
    y = Output("*", rule="k*u*s", doc="limited integral")

    def equations(self):
        eps = ca.if_else(self.y_eps > 0, self.y_eps, 1e-6 * (self.y_max - self.y_min))
        y, r = self.y_state, self.k * self.u
        self.der(y, conditional_rate(r, y, self.y_min, self.y_max, eps))
        self.eq(self.y, y)


def _smoothstep(s):
    s = smooth.sat(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def conditional_rate(rate, y, lo, hi, eps):
    """``rate`` with its outward part gated off within ``eps`` of the limits [lo, hi]
    (conditional integration, anti-windup by clamping; Åström & Hägglund, "Advanced PID
    Control", 2006, ch. 3, integrator windup)."""
    h_hi = _smoothstep((y - (hi - eps)) / eps)
    h_lo = _smoothstep(((lo + eps) - y) / eps)
    return rate - h_hi * ca.fmax(rate, 0.0) - h_lo * ca.fmin(rate, 0.0)


class Derivative(Component, type_name="signal.Derivative"):
    """Filtered derivative ``y = k s/(T s + 1) · u``: ``dx/dt = (u - x)/T``,
    ``y = k (u - x)/T``. x0 = u(0) starts without a kick. Source: Modelica.Blocks.
    Continuous.Derivative. Reference test: a ramp a·t gives y = k a (1 - exp(-t/T)).
    """
    u = Input("*", doc="input")
    k = Param("*", default=1.0, doc="gain")
    T = Param("s", default=0.01, min=0, min_open=True, doc="filter time constant")
    x0 = Param("*", default=0.0, rule="u", doc="initial filter state (u(0): no initial kick)")
    x = State("*", start="x0", rule="u", doc="filter state (u lagged by T)")
    y = Output("*", rule="k*u/s", doc="filtered derivative")

    def equations(self):
        rate = (self.u - self.x) / self.T
        self.der(self.x, rate)
        self.eq(self.y, self.k * rate)


class SlewRateLimiter(Component, type_name="signal.SlewRateLimiter"):
    """Rate limiter: y follows u with ``-falling <= dy/dt <= rising``.

    ``dy/dt = sat((u - y)/Td, -falling, rising)``: inside the rate limits y tracks u as a
    first-order lag of time constant Td (small). Source: Modelica.Blocks.Nonlinear.
    SlewRateLimiter (Rising, Falling, Td). Reference test: a step moves y at exactly the
    rising (falling) rate until it is within rising·Td of the target.
    """
    u = Input("*", doc="input")
    rising = Param("*", default=1.0, min=0, min_open=True, rule="u/s",
                   doc="maximum rising rate [unit/s]")
    falling = Param("*", default="rising", min=0, min_open=True, rule="u/s",
                    doc="maximum falling rate, a magnitude (default: rising)")
    Td = Param("s", default=1e-3, min=0, min_open=True, doc="tracking time constant")
    y0 = Param("*", default=0.0, rule="u", doc="initial output")
    y_state = State("*", start="y0", rule="u", doc="output")
    y = Output("*", rule="u", doc="rate-limited u")

    def equations(self):
        rate = (self.u - self.y_state) / self.Td
        self.der(self.y_state, smooth.sat(rate, -self.falling, self.rising))
        self.eq(self.y, self.y_state)
