"""PID with structural terms and a clean anti-windup (back-calculation or clamping)."""
from __future__ import annotations

import casadi as ca

from sepp_net import smooth
from sepp_net.component import Component, Input, Output, Param, State, Var

from .dynamics import conditional_rate


class LimPID(Component, type_name="signal.LimPID"):
    """Parallel PID on the error ``u`` with an output clamp and anti-windup, whose I and D
    parts exist only when ``mode`` has them.

    ``y_unsat = P + I + D``, ``y = smooth_sat(y_unsat, y_min, y_max, eps)``
    (eps = 0: 1e-3·(y_max - y_min)), with

    * ``P = kp u``;
    * ``D = kd s/(T_f s + 1) u``: ``dxd/dt = (u - xd)/T_f``, ``D = kd (u - xd)/T_f``
      (xd(0) = 0: an error present at t = 0 kicks like a step);
    * the integral part I, I(0) = I0, by ``anti_windup``:
      ``back_calculation``: ``dI/dt = ki u + k_aw (y - y_unsat)`` (Åström & Hägglund
      ch. 3: while clamped I settles where y_unsat - y_max = ki u/k_aw; tracking time
      T_t = 1/k_aw, Åström & Hägglund suggest T_t ≈ sqrt(T_i T_d));
      ``clamping``: conditional integration, ``dI/dt = ki u`` gated off within eps of a
      limit while ki u pushes y_unsat outwards, so I freezes as y_unsat reaches the limit
      and the output leaves the clamp the moment the error reverses;
      ``none``: ``dI/dt = ki u``.

    ``mode`` (structural) ``P``, ``PI``, ``PD`` or ``PID``: the states of the missing parts
    are dropped (:meth:`Component.drop`: I ≡ I0, xd ≡ 0, no dynamics), so a P controller
    has no state at all. Units: ki [1/s]·(y/u), kd [s]·(y/u). Source: Åström & Hägglund,
    "Advanced PID Control", ISA 2006, ch. 3 (integrator windup: back-calculation and
    conditional integration); Modelica.Blocks.Continuous.LimPID. Reference tests: the
    closed-form clamp exit times of both anti-windups (tests/test_signal_pid.py).
    """
    u = Input("*", doc="control error (setpoint - measurement)")
    mode = Param("1", default="PID", structural=True, choices=("P", "PI", "PD", "PID"),
                 doc="which parts exist (the others have no state)")
    anti_windup = Param("1", default="back_calculation", structural=True,
                        choices=("back_calculation", "clamping", "none"),
                        doc="how the integral part stops winding up in the clamp")
    kp = Param("*", default=1.0, doc="proportional gain K_P")
    ki = Param("*", default=1.0, rule="y/(u*s)", doc="integral gain K_I (modes PI, PID)")
    kd = Param("*", default=0.0, rule="y*s/u", doc="derivative gain K_D (modes PD, PID)")
    T_f = Param("s", default=0.01, min=0, min_open=True, doc="derivative filter time constant")
    y_min = Param("*", default=-10.0, rule="y", doc="output lower limit")
    y_max = Param("*", default=10.0, rule="y", doc="output upper limit (> y_min)",
                  above="y_min")
    k_aw = Param("1/s", default=10.0, min=0, doc="back-calculation gain 1/T_t")
    eps = Param("*", default=0.0, min=0, rule="y",
                doc="clamp corner width; 0 = 1e-3·(y_max - y_min)")
    I0 = Param("*", default=0.0, rule="y", doc="initial integral part")
    I = State("*", start="I0", rule="y", doc="integral part (in output units)")
    xd = State("*", start=0.0, rule="u", doc="derivative filter state (u lagged by T_f)")
    P = Var("*", rule="y", doc="proportional part")
    D = Var("*", rule="y", doc="filtered derivative part")
    y_unsat = Var("*", rule="y", doc="P + I + D before the clamp")
    y = Output("*", rule="kp*u", doc="clamped controller output")

    def equations(self):
        eps = ca.if_else(self.eps > 0, self.eps, 1e-3 * (self.y_max - self.y_min))
        self.eq(self.P, self.kp * self.u)
        if "D" in self.mode:
            rate = (self.u - self.xd) / self.T_f
            self.der(self.xd, rate)
            self.eq(self.D, self.kd * rate)
        else:
            self.drop(self.xd, 0.0)
            self.eq(self.D, 0.0)
        self.eq(self.y_unsat, self.P + self.I + self.D)
        self.eq(self.y, smooth.smooth_sat(self.y_unsat, self.y_min, self.y_max, eps))
        if "I" not in self.mode:
            self.drop(self.I, self.I0)
            return
        rate = self.ki * self.u
        if self.anti_windup == "back_calculation":
            rate = rate + self.k_aw * (self.y - self.y_unsat)
        elif self.anti_windup == "clamping":
            rate = conditional_rate(rate, self.y_unsat, self.y_min, self.y_max, eps)
        self.der(self.I, rate)
