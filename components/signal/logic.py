"""Comparison and logic on smooth 0/1 signals.

These blocks are continuous by design (for a switching with events use signal.Relay,
LimitSwitch, Latch or Counter, components/signal/events.py): a comparison is a steep
logistic step, and AND / OR / NOT are the product t-norm, the
probabilistic sum and the complement (Klement, Mesiar & Pap, "Triangular Norms", 2000,
ch. 1), which are exact on 0 and 1, continuous, and stay in [0, 1] for inputs in [0, 1].
Semantics as Modelica.Blocks.Logical (GreaterThreshold, Greater, And, Or, Not) with
true = 1 and false = 0; a switching threshold shows as a smooth ramp of width ``width``,
not as an event.
"""
from __future__ import annotations

import casadi as ca

from sepp_net.component import Component, Input, Output, Param


def smooth_step(a, width):
    """``(1 + tanh(a/width))/2``: 0 for a ≪ -width, 1 for a ≫ width, 1/2 at a = 0; within
    exp(-2|a|/width) of the hard step at a distance |a|."""
    return 0.5 * (1.0 + ca.tanh(a / width))


class Compare(Component, type_name="signal.Compare"):
    """Smooth comparison: ``y = step(u - ref)`` (``greater``) or ``step(ref - u)``
    (``less``), ``step(a) = (1 + tanh(a/width))/2``.

    ``ref`` is a second signal or, left open, the parameter ``threshold``. y is within
    exp(-2 d/width) of 0 or 1 at a distance d from the threshold (d = 3·width: 0.25 %).
    Source: Modelica.Blocks.Logical.GreaterThreshold / LessThreshold / Greater
    (continuous: no event, no hysteresis). Reference test: values at u - ref = 0, ±width,
    ±5 width against the closed form.
    """
    u = Input("*", doc="compared signal")
    ref = Input("*", default="threshold", rule="u",
                doc="reference (open: the parameter threshold)")
    threshold = Param("*", default=0.0, rule="u", doc="reference when ref is open")
    operator = Param("1", default="greater", structural=True, choices=("greater", "less"),
                     doc="y = 1 when u > ref (greater) or u < ref (less)")
    width = Param("*", default=1e-3, min=0, min_open=True, rule="u",
                  doc="width of the smooth step, in the unit of u")
    y = Output("*", rule="1", doc="1 when the comparison holds, 0 when not (smooth)")

    def equations(self):
        a = self.u - self.ref if self.operator == "greater" else self.ref - self.u
        self.eq(self.y, smooth_step(a, self.width))


class And(Component, type_name="signal.And"):
    """Smooth AND of 0/1 signals: ``y = u1·u2·u3`` (u3 = 1 when open).

    Exact on {0, 1}. Source: Modelica.Blocks.Logical.And; the product t-norm (module doc).
    Reference test: truth table and a mid value.
    """
    u1 = Input("1", doc="first input (0/1)")
    u2 = Input("1", doc="second input (0/1)")
    u3 = Input("1", default=1.0, doc="third input (1 when open)")
    y = Output("*", rule="1", doc="u1 AND u2 AND u3")

    def equations(self):
        self.eq(self.y, self.u1 * self.u2 * self.u3)


class Or(Component, type_name="signal.Or"):
    """Smooth OR of 0/1 signals: ``y = 1 - (1 - u1)(1 - u2)(1 - u3)`` (u3 = 0 when open).

    Exact on {0, 1}. Source: Modelica.Blocks.Logical.Or; the probabilistic sum (module
    doc). Reference test: truth table and a mid value.
    """
    u1 = Input("1", doc="first input (0/1)")
    u2 = Input("1", doc="second input (0/1)")
    u3 = Input("1", default=0.0, doc="third input (0 when open)")
    y = Output("*", rule="1", doc="u1 OR u2 OR u3")

    def equations(self):
        self.eq(self.y, 1.0 - (1.0 - self.u1) * (1.0 - self.u2) * (1.0 - self.u3))


class Not(Component, type_name="signal.Not"):
    """Smooth NOT of a 0/1 signal: ``y = 1 - u``. Source: Modelica.Blocks.Logical.Not.
    Reference test: truth table."""
    u = Input("1", doc="input (0/1)")
    y = Output("*", rule="1", doc="NOT u")

    def equations(self):
        self.eq(self.y, 1.0 - self.u)
