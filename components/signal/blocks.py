"""Signal blocks: gain, sum, saturation, dead zone, first-order lag."""
from __future__ import annotations

import casadi as ca

from sepp_net import smooth
from sepp_net.component import Component, Input, Output, Param, State


class SISO(Component):
    """Base of a single-input single-output block (``Modelica.Blocks.Interfaces.SISO``).

    Input ``u``, output ``y``; a subclass defines :meth:`output` (``y = output()``) or
    its own ``equations()`` (a block with states), and may redeclare ``u`` / ``y`` with
    its own doc and unit rule (the default: y has the unit of u).
    """
    u = Input("*", doc="input")
    y = Output("*", rule="u", doc="output")

    def output(self):
        """y as an expression of ``self.u`` and the parameters."""
        raise TypeError(f"{type(self).__name__} must define output() or equations()")

    def equations(self):
        self.eq(self.y, self.output())


def _auto_eps(eps, span):
    """``eps`` if > 0, else 1e-3·span (and at least 1e-9)."""
    return ca.if_else(eps > 0, eps, ca.fmax(1e-3 * span, 1e-9))


class Gain(SISO, type_name="signal.Gain"):
    """``y = k u``. Source: Modelica.Blocks.Math.Gain; thesis transducer 25 V/m."""
    k = Param("*", default=1.0, doc="gain (its unit converts: 25 V/m makes m into V)")
    y = Output("*", rule="k*u", doc="k·u")

    def output(self):
        return self.k * self.u


class Sum(Component, type_name="signal.Sum"):
    """``y = k1 u1 + k2 u2 + k3 u3`` (u3 is 0 when open); ``k2 = -1`` makes a difference.

    Source: Modelica.Blocks.Math.Add3; thesis eq. (4.9) U_ER = U_D - U_M.
    """
    u1 = Input("*", doc="first input")
    u2 = Input("*", rule="y/k2", doc="second input")
    u3 = Input("*", default=0.0, rule="y/k3", doc="third input (0 when open)")
    k1 = Param("*", default=1.0, doc="gain of u1")
    k2 = Param("*", default=1.0, doc="gain of u2")
    k3 = Param("*", default=1.0, doc="gain of u3")
    y = Output("*", rule="k1*u1", doc="weighted sum (every term of one unit)")

    def equations(self):
        self.eq(self.y, self.k1 * self.u1 + self.k2 * self.u2 + self.k3 * self.u3)


class Saturation(SISO, type_name="signal.Saturation"):
    """Smooth saturation ``y = y_min + softplus(u - y_min) - softplus(u - y_max)``.

    Corners of width ``eps`` (``eps = 0``: 1e-3·(y_max - y_min)); away from the corners
    ``y = u`` inside and ``y = y_min`` / ``y_max`` outside, to within eps·e^(-d/eps)
    at a distance d. Source: docs/physics.md §Signal blocks and PID (±10 V command
    limit), §Conventions;
    thesis §5.5 block 7 (erratum 11: a saturation, not a filter).
    """
    y_min = Param("*", default=-10.0, rule="u", doc="lower limit")
    y_max = Param("*", default=10.0, rule="u", doc="upper limit (> y_min)", above="y_min")
    eps = Param("*", default=0.0, min=0, rule="u",
                doc="corner width; 0 = 1e-3·(y_max - y_min)")
    y = Output("*", rule="u", doc="saturated u")

    def output(self):
        eps = _auto_eps(self.eps, self.y_max - self.y_min)
        return smooth.smooth_sat(self.u, self.y_min, self.y_max, eps)


class DeadZone(SISO, type_name="signal.DeadZone"):
    """Smooth dead zone: ``y = softplus(u - u_max) - softplus(u_min - u)``.

    That is y = 0 for u_min < u < u_max, u - u_max above and u - u_min below, with
    corners of width ``eps`` (``eps = 0``: 1e-3·(u_max - u_min)). Source:
    Modelica.Blocks.Nonlinear.DeadZone (smoothed); docs/physics.md §Valves (spool overlap).
    """
    u_min = Param("*", rule="u", doc="lower end of the dead band")
    u_max = Param("*", rule="u", doc="upper end of the dead band (>= u_min)",
                  at_least="u_min")
    eps = Param("*", default=0.0, min=0, rule="u",
                doc="corner width; 0 = 1e-3·(u_max - u_min)")
    y = Output("*", rule="u", doc="u outside the band minus the band edge, 0 inside")

    def output(self):
        eps = _auto_eps(self.eps, self.u_max - self.u_min)
        return (smooth.softplus(self.u - self.u_max, eps)
                - smooth.softplus(self.u_min - self.u, eps))


class FirstOrder(SISO, type_name="signal.FirstOrder"):
    """First-order lag ``tau dy/dt = k u - y`` (transfer function k/(tau s + 1)).

    State ``x`` (= y), starting at ``y0``. A step of u reaches 63.2 % of k·Δu at t = tau.
    Units: tau [s]. Source: Modelica.Blocks.Continuous.FirstOrder;
    docs/physics.md §Signal blocks and PID
    (flow meter lag τ = 0.2 s).
    """
    k = Param("*", default=1.0, doc="static gain")
    tau = Param("s", default=1.0, min=0, min_open=True, doc="time constant")
    y0 = Param("*", default=0.0, rule="y", doc="initial output")
    x = State("*", start="y0", nominal=1.0, rule="y", doc="lag state (= y)")
    y = Output("*", rule="k*u", doc="lagged output")

    def equations(self):
        self.der(self.x, (self.k * self.u - self.x) / self.tau)
        self.eq(self.y, self.x)
