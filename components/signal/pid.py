"""PID controller with filtered derivative, output clamp and back-calculation anti-windup."""
from __future__ import annotations

import casadi as ca

from sepp_net import smooth
from sepp_net.component import Input, Output, Param, State, Var

from .blocks import SISO


class PID(SISO, type_name="signal.PID"):
    """Parallel PID on the error ``u``, thesis eq. (4.9) (docs/physics.md §Signal blocks
    and PID).

    ``y_unsat = P + I + D`` with

    * ``P = kp u``;
    * ``D``: ``kd s / (1 + s/w_f)`` applied to u, ``w_f = N |kp| / |kd|``
      (K_D s/(1 + s K_D/(K_P N))), realised as ``D = w_f (kd u - xd)``,
      ``dxd/dt = w_f (kd u - xd)``. With ``kd = 0`` the filter is off (D ≡ 0, w_f = 1);
      with ``kp = 0`` and ``kd ≠ 0``, ``w_f = N/|kd|``. The filter state starts at 0,
      so an error already present at t = 0 gives a derivative kick like a step would;
    * ``dI/dt = ki u + k_aw (y - y_unsat)`` (back-calculation anti-windup; the k_aw
      term is off when ki = 0, so a P or PD controller has no hidden state), I(0) = I0;

    and the output ``y = smooth_sat(y_unsat, y_min, y_max, eps)`` (eps = 0:
    1e-3·(y_max - y_min)). While clamped the integrator settles at
    ``y_unsat - y_max = ki u / k_aw`` instead of winding up; a large k_aw approaches
    conditional integration. Units: ki [1/s], kd [s], k_aw [1/s]; u and y in any
    (consistent) units. Source: thesis eq. (4.9); Åström & Hägglund,
    back-calculation anti-windup.
    """
    u = Input("*", doc="control error (setpoint - measurement)")
    kp = Param("*", default=1.0, doc="proportional gain K_P")
    ki = Param("*", default=0.0, rule="y/(u*s)", doc="integral gain K_I")
    kd = Param("*", default=0.0, rule="y*s/u", doc="derivative gain K_D")
    N = Param("1", default=10.0, min=0, min_open=True,
              doc="derivative filter: pole at N·|kp|/|kd|")
    y_min = Param("*", default=-10.0, rule="y", doc="output lower limit")
    y_max = Param("*", default=10.0, rule="y", doc="output upper limit (> y_min)",
                  above="y_min")
    k_aw = Param("1/s", default=10.0, min=0,
                 doc="back-calculation gain 1/T_t of the anti-windup (0: none)")
    eps = Param("*", default=0.0, min=0, rule="y",
                doc="clamp corner width; 0 = 1e-3·(y_max - y_min)")
    I0 = Param("*", default=0.0, rule="y", doc="initial integral part")
    I = State("*", start="I0", nominal=1.0, rule="y", doc="integral part (in output units)")
    xd = State("*", start=0.0, nominal=1.0, rule="kd*u",
               doc="derivative filter state (kd·u filtered)")
    P = Var("*", rule="y", doc="proportional part")
    D = Var("*", rule="y", doc="filtered derivative part")
    y_unsat = Var("*", rule="y", doc="P + I + D before the clamp")
    y = Output("*", rule="kp*u", doc="clamped controller output")

    def equations(self):
        kp, kd = self.kp, self.kd
        w_f = ca.if_else(kd == 0, 1.0,
                         self.N * ca.if_else(kp == 0, 1.0, ca.fabs(kp))
                         / ca.fabs(ca.if_else(kd == 0, 1.0, kd)))
        eps = ca.if_else(self.eps > 0, self.eps, ca.fmax(1e-3 * (self.y_max - self.y_min), 1e-9))
        k_aw = ca.if_else(self.ki == 0, 0.0, self.k_aw)

        self.eq(self.P, kp * self.u)
        self.eq(self.D, w_f * (kd * self.u - self.xd))
        self.der(self.xd, w_f * (kd * self.u - self.xd))
        self.eq(self.y_unsat, self.P + self.I + self.D)
        self.eq(self.y, smooth.smooth_sat(self.y_unsat, self.y_min, self.y_max, eps))
        self.der(self.I, self.ki * self.u + k_aw * (self.y - self.y_unsat))
