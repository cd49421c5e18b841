"""Linkages from a linear stroke to a shaft angle (actuator -> butterfly disc)."""
from __future__ import annotations

import math

import casadi as ca

from sepp_net import smooth
from sepp_net.component import Component, Param, Port, Var

_S45 = math.sin(math.pi / 4)
_ASIN_GUARD = 1e-3      # |asin argument| is kept below 1 - _ASIN_GUARD
_ASIN_EPS = 1e-4        # width of the guard's smooth corner


def scotch_yoke_angle(s, r):
    """θ(s) = π/4 + asin(s/r - sin π/4); floats or CasADi symbols.

    θ(0) = 0 and θ(r·√2) = π/2 (a quarter turn for the stroke L = r√2). The asin
    argument is smoothly clamped to ±(1 - 1e-3), so θ stays finite beyond the
    geometric range (there the linkage is at a dead point and transmits no force).
    """
    arg = smooth.smooth_sat(s / r - _S45, -1 + _ASIN_GUARD, 1 - _ASIN_GUARD, _ASIN_EPS)
    return math.pi / 4 + ca.asin(arg)


class Linkage(Component, type_name="mechanical.Linkage"):
    """Ideal (massless, lossless) linkage from the stroke x_a to the shaft angle phi_b.

    Kinematics: ``phi_b = theta0 + θ(x_a)``, ``w_b = θ'(x_a) v_a``; statics by virtual
    work, ``f_a v_a + tau_b w_b = 0``, i.e. ``f_a = -θ'(x_a) tau_b``: a rod force F
    on the yoke gives the shaft torque ``F r cos(θ - π/4)``.

    * ``kind: scotch_yoke`` (default): ``θ(s) = π/4 + asin(s/r - sin π/4)``
      (r = L/√2 = 70.7 mm turns the disc 0..90° over L = 0.1 m).
    * ``kind: rack_pinion``: ``θ(s) = s / r_p`` (r_p = 2L/π = 63.7 mm for L = 0.1 m).

    Units: x [m], phi [rad], r, r_p [m]. Source: SEPP thesis §5.6; docs/physics.md
    §Butterfly valve and linkage. Reference test: tests/test_mechanical.py (virtual work).
    Put the storage on one side only (a mass on a, or an inertia on b): the disc inertia
    reflects to the rod as J/r_eff² (docs/physics.md §Butterfly valve and linkage).
    """
    a = Port("translational", doc="the rod (stroke s = x_a)")
    b = Port("rotational", doc="the shaft (angle phi_b)")
    kind = Param("1", default="scotch_yoke", structural=True,
                 choices=("scotch_yoke", "rack_pinion"), doc="linkage geometry")
    r = Param("m", default=0.1 / math.sqrt(2), min=0, min_open=True,
              doc="scotch-yoke arm radius")
    r_p = Param("m", default=0.2 / math.pi, min=0, min_open=True, doc="pinion radius")
    theta0 = Param("rad", default=0.0, doc="shaft angle at stroke 0 (added to θ)")
    dtheta_ds = Var("rad/m", nominal=10.0, doc="transmission ratio θ'(s) = w_b / v_a")

    def theta(self, s):
        if self.kind == "rack_pinion":
            return s / self.r_p
        return scotch_yoke_angle(s, self.r)

    def equations(self):
        s = self.a.x
        theta = self.theta(s)
        self.eq(self.dtheta_ds, ca.jacobian(theta, s))
        self.eq(self.b.phi, self.theta0 + theta)
        self.eq(self.b.w, self.dtheta_ds * self.a.v)
        self.eq(self.a.f, -self.dtheta_ds * self.b.tau)
