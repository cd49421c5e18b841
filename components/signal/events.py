"""Event-driven signal blocks: relay with hysteresis, limit switch, SR latch, counter,
zero-order hold and a sampled PI controller.

Their outputs are piecewise constant: a :class:`~sepp_net.component.Discrete` state that
changes only at events -- a ``when()`` zero crossing located by the simulator, or an
``every()`` sample (docs/design_notes.md, "Discrete events"). Between events they are
parameters of the continuous DAE, so they add no stiffness and no smoothing width.
"""
from __future__ import annotations

import casadi as ca

from sepp_net.component import Component, Discrete, Input, Output, Param


class Relay(Component, type_name="signal.Relay"):
    """Relay with hysteresis: the output switches to ``y_on`` when u rises through
    ``u_on`` and back to ``y_off`` when u falls through ``u_off`` (u_off <= u_on).

    ``y = y_off + (y_on - y_off)·s``, s ∈ {0, 1} a discrete state: ``when u - u_on``
    crosses upward ``s := 1``, ``when u - u_off`` crosses downward ``s := 0``; ``s0``
    is its start. Source: Modelica.Blocks.Logical.Hysteresis (with
    Modelica.Blocks.Math.BooleanToReal). Reference test: an integrator fed by the relay
    oscillates as a triangle wave of period ``2 (u_on - u_off) (1/a + 1/b)`` for the
    slopes a (rising) and b (falling) -- 4h/slope for symmetric levels ±1 and thresholds
    ±h (tests/test_events.py).
    """
    u = Input("*", doc="input")
    u_on = Param("*", default=1.0, rule="u", doc="switches on when u rises through it (>= u_off)",
                 at_least="u_off")
    u_off = Param("*", default=-1.0, rule="u", doc="switches off when u falls through it")
    y_on = Param("*", default=1.0, rule="y", doc="output when on")
    y_off = Param("*", default=0.0, rule="y", doc="output when off")
    s0 = Param("1", default=0.0, min=0, max=1, doc="start state: 1 on, 0 off")
    s = Discrete("1", start="s0", doc="1 on, 0 off")
    y = Output("*", doc="y_on when on, y_off when off")

    def equations(self):
        self.eq(self.y, self.y_off + (self.y_on - self.y_off) * self.s)
        self.when(self.u - self.u_on, {self.s: 1.0}, "up", name="on")
        self.when(self.u - self.u_off, {self.s: 0.0}, "down", name="off")


class LimitSwitch(Component, type_name="signal.LimitSwitch"):
    """Limit switch on a position signal: y = 1 while actuated, 0 when not.

    ``actuated = above``: on when x rises through ``x_switch``, off when x falls through
    ``x_switch - hysteresis``; ``below`` (a switch at the retracted end): on when x falls
    through ``x_switch``, off when x rises through ``x_switch + hysteresis``. ``y0`` is
    the start state (1 if the cam is on the switch at t = 0). Feed x from a
    mechanical.PositionSensor. Source: a roller-lever limit switch with its
    differential travel (e.g. Festo SRBS data sheets); Modelica.Blocks.Logical.Hysteresis.
    Reference test: a mass at constant speed v from x0 switches at t = (x_switch - x0)/v
    (tests/test_events.py).
    """
    x = Input("m", doc="position")
    x_switch = Param("m", default=0.0, doc="switching point")
    hysteresis = Param("m", default=1e-4, min=0, doc="differential travel (release point "
                                                     "is this far back)")
    actuated = Param("1", default="above", structural=True, choices=("above", "below"),
                     doc="actuated above the switching point (extended end) or below it")
    y0 = Param("1", default=0.0, min=0, max=1, doc="start state: 1 actuated")
    s = Discrete("1", start="y0", doc="1 actuated, 0 released")
    y = Output("*", rule="1", doc="1 while actuated, else 0")

    def equations(self):
        self.eq(self.y, self.s)
        if self.actuated == "above":
            self.when(self.x - self.x_switch, {self.s: 1.0}, "up", name="on")
            self.when(self.x - (self.x_switch - self.hysteresis), {self.s: 0.0}, "down",
                      name="off")
        else:
            self.when(self.x - self.x_switch, {self.s: 1.0}, "down", name="on")
            self.when(self.x - (self.x_switch + self.hysteresis), {self.s: 0.0}, "up",
                      name="off")


class Latch(Component, type_name="signal.Latch"):
    """SR flip-flop (reset dominant): q := 1 when ``set`` rises through 1/2, q := 0 when
    ``reset`` does; when both rise in the same instant, reset wins.

    A set (or reset) that is already high at t = 0 does not act until it rises again
    (an edge-triggered latch); ``q0`` is the start. Source: Modelica.Blocks.Logical.RSFlipFlop
    (edge-triggered form); the relay latch (self-holding circuit) of electro-pneumatic
    control. Reference test: truth sequence set, set, reset, set (tests/test_events.py).
    """
    set = Input("1", doc="sets q to 1 on its rising edge (0/1)")
    reset = Input("1", default=0.0, doc="resets q to 0 on its rising edge (0 when open)")
    q0 = Param("1", default=0.0, choices=(0.0, 1.0), doc="start state: 0 (reset) or 1 (set)")
    s = Discrete("1", start="q0", doc="stored bit")
    q = Output("*", rule="1", doc="stored bit")
    qn = Output("*", rule="1", doc="1 - q")

    def equations(self):
        self.eq(self.q, self.s)
        self.eq(self.qn, 1.0 - self.s)
        self.when(self.set - 0.5, {self.s: 1.0}, "up", name="set")
        self.when(self.reset - 0.5, {self.s: 0.0}, "up", name="reset")


class Counter(Component, type_name="signal.Counter"):
    """Counts the upward crossings of u through ``threshold``: ``n := n + 1``; a rising
    ``reset`` through 1/2 sets n := 0.

    Source: Modelica.Blocks (an event counter; IEC 61131-3 CTU without preset).
    Reference test: a sine of frequency f over t seconds gives floor(f t) counts at
    threshold 0 from a start just below 0 (tests/test_events.py).
    """
    u = Input("*", doc="counted signal")
    reset = Input("1", default=0.0, doc="sets the count to 0 on its rising edge")
    threshold = Param("*", default=0.5, rule="u", doc="counted when u rises through it")
    n = Discrete("1", start=0.0, doc="count")
    y = Output("*", rule="1", doc="count")

    def equations(self):
        self.eq(self.y, self.n)
        self.when(self.u - self.threshold, {self.n: self.n + 1.0}, "up", name="count")
        self.when(self.reset - 0.5, {self.n: 0.0}, "up", name="reset")


class ZeroOrderHold(Component, type_name="signal.ZeroOrderHold"):
    """Sample and hold: at t = t0 + k·Ts, ``y := u``; constant in between.

    Source: Modelica.Blocks.Discrete.ZeroOrderHold; Franklin, Powell & Workman, "Digital
    Control of Dynamic Systems", §4.3. Reference test: a ramp u = t is held as
    floor(t/Ts)·Ts (tests/test_events.py).
    """
    u = Input("*", doc="sampled signal")
    Ts = Param("s", default=0.01, min=1e-6, doc="sample period (at least 1 µs)")
    t0 = Param("s", default=0.0, min=0, doc="first sample time")
    y0 = Param("*", default=0.0, rule="u", doc="output before the first sample")
    held = Discrete("*", start="y0", rule="u", doc="the last sample")
    y = Output("*", rule="u", doc="u at the last sample")

    def equations(self):
        self.eq(self.y, self.held)
        self.every(self.Ts, {self.held: self.u}, start=self.t0)


class SampledPI(Component, type_name="signal.SampledPI"):
    """Sampled PI controller on the error u, output held between samples.

    At t = k·Ts: ``e = u``, ``I := I + ki·Ts·e`` (forward rectangle: the integral of the
    errors up to the previous sample), ``y := clamp(kp·e + I, y_min, y_max)``; the
    integral is not updated while the output is clamped in the direction of e
    (conditional integration, a clean anti-windup). ki = 0 gives a sampled P controller.
    Source: Åström & Wittenmark, "Computer-Controlled Systems", §8.2; Franklin, Powell &
    Workman §4.3. Reference test: a sampled P controller on a first-order plant against
    the exact ZOH discretisation x[k+1] = a x[k] + b u[k], a = exp(-Ts/tau),
    b = K (1 - a) (tests/test_events.py).
    """
    u = Input("*", doc="control error (setpoint - measurement)")
    kp = Param("*", default=1.0, doc="proportional gain")
    ki = Param("*", default=0.0, rule="y/(u*s)", doc="integral gain [1/s]")
    Ts = Param("s", default=0.01, min=1e-6, doc="sample period (at least 1 µs)")
    y_min = Param("*", default=-1e300, rule="y", doc="output lower limit")
    y_max = Param("*", default=1e300, rule="y", doc="output upper limit (> y_min)",
                  above="y_min")
    y0 = Param("*", default=0.0, rule="y", doc="output before the first sample (t < 0 only: "
                                                "the first sample is at t = 0)")
    I = Discrete("*", start=0.0, rule="y", doc="integral part")
    held = Discrete("*", start="y0", rule="y", doc="held output")
    y = Output("*", rule="kp*u", doc="controller output")

    def equations(self):
        e = self.u
        I_new = self.I + self.ki * self.Ts * e
        raw = self.kp * e + I_new
        out = ca.fmin(ca.fmax(raw, self.y_min), self.y_max)
        winding = ca.logic_or(ca.logic_and(raw > self.y_max, e > 0),
                              ca.logic_and(raw < self.y_min, e < 0))
        self.eq(self.y, self.held)
        self.every(self.Ts, {self.I: ca.if_else(winding, self.I, I_new), self.held: out})
