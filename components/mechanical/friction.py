"""Friction that sticks: the LuGre bristle model (Canudas de Wit et al. 1995).

The laws are pure functions (floats or CasADi SX, as in ``components/pneumatic/flow.py``)
so other components (a cylinder's seals, a rotary actuator) can reuse them:

* :func:`stribeck` -- the steady-state friction magnitude
  ``g(v) = F_C + (F_S - F_C) exp(-(v/v_s)²)``;
* :func:`lugre` -- the bristle rate ``dz/dt`` and the friction force of the LuGre model.

Sign convention as in ``translational.py``: the element between flanges a and b resists
the relative velocity ``v = v_a - v_b`` with the force ``F``; ``a.f = F``, ``b.f = -F``.
"""
from __future__ import annotations

import casadi as ca

from sepp_net.component import Component, Param, Port, State, Var


def stribeck(v, f_coulomb, f_static, v_stribeck):
    """Steady friction magnitude ``g(v) = F_C + (F_S - F_C) exp(-(v/v_s)²)`` [N]
    (Canudas de Wit et al. 1995 eq. (3); thesis eq. (4.8) without its sign)."""
    return f_coulomb + (f_static - f_coulomb) * ca.exp(-(v / v_stribeck) ** 2)


def lugre(v, z, sigma0, sigma1, sigma2, g, v_eps):
    """LuGre bristle model: returns ``(dz/dt, F)`` for sliding velocity ``v`` [m/s] and
    mean bristle deflection ``z`` [m] (Canudas de Wit et al. 1995, eqs. (1), (2), (4)):

        dz/dt = v - σ0 |v| z / g(v),    F = σ0 z + σ1 dz/dt + σ2 v.

    ``|v|`` is ``v·tanh(v/v_eps)``: C∞, exactly 0 at v = 0 (so a bristle at rest does
    not relax: no creep under a held force) and within 0.28·v_eps of |v| everywhere.
    At steady sliding ``z = g(v)/σ0·sign(v)`` and ``F = g(v) sign(v) + σ2 v``.
    """
    dz = v - sigma0 * v * ca.tanh(v / v_eps) * z / g
    return dz, sigma0 * z + sigma1 * dz + sigma2 * v


class LuGreFriction(Component, type_name="mechanical.LuGreFriction"):
    """LuGre friction between flanges a and b (b open: against the ground).

    With the relative velocity ``v = v_a - v_b`` and the mean bristle deflection z::

        g(v)  = F_C + (F_S - F_C) exp(-(v/v_s)²)
        dz/dt = v - σ0 |v| z / g(v)
        F     = σ0 z + σ1 dz/dt + σ2 v,     a.f = F, b.f = -F

    (|v| = v·tanh(v/v_eps)). Below the static force F_S the bristles deflect
    elastically and the flanges stick: a force F held below F_S gives the presliding
    displacement F/σ0 and no drift; the friction breaks away at F_S and settles on the
    Stribeck curve ``F = g(v) sign(v) + σ2 v`` at steady velocity. σ1 damps the bristle
    (2·sqrt(σ0·m) is critical damping with a mass m). The defaults are the paper's
    simulation values. Source: C. Canudas de Wit, H. Olsson, K. J. Åström, P. Lischinsky,
    "A new model for control of systems with friction", IEEE TAC 40(3), 1995, eqs.
    (1)-(4) and §V. Reference tests (tests/test_friction.py): hold below breakaway
    (displacement < F/σ0), breakaway force under a slow ramp within a few % of F_S,
    the steady Stribeck curve in closed form. Stiffer than mechanical.Friction (time
    constant ~σ1/σ0, bristle period 2π·sqrt(m/σ0)); see docs/friction.md.
    """
    a = Port("translational", doc="flange a (the sliding body)")
    b = Port("translational", required=False, doc="flange b (open: the ground, x = v = 0)")
    sigma0 = Param("N/m", default=1e5, min=0, min_open=True, doc="bristle stiffness σ0")
    sigma1 = Param("N*s/m", default=316.0, min=0, doc="bristle damping σ1")
    sigma2 = Param("N*s/m", default=0.4, min=0, doc="viscous friction coefficient σ2")
    f_coulomb = Param("N", default=1.0, min=0, min_open=True, doc="Coulomb friction force F_C")
    f_static = Param("N", default=1.5, min=0, min_open=True,
                     doc="static (breakaway) friction force F_S (>= F_C for a Stribeck dip)")
    v_stribeck = Param("m/s", default=1e-3, min=0, min_open=True, doc="Stribeck velocity v_s")
    v_eps = Param("m/s", default=1e-6, min=0, min_open=True,
                  doc="smoothing of |v| in the bristle law (≪ v_stribeck)")
    z0 = Param("m", default=0.0, doc="initial bristle deflection")
    z = State("m", start="z0", nominal=1e-5, doc="mean bristle deflection")
    v = Var("m/s", nominal=0.1, doc="sliding velocity v_a - v_b")
    F = Var("N", nominal=100.0, doc="friction force, resists v (a receives -F)")

    def equations(self):
        if self.connected("b"):
            v = self.a.v - self.b.v
            self.eq(self.b.f, -self.F)
        else:
            v = self.a.v
            self.eq(self.b.x, 0.0)
            self.eq(self.b.v, 0.0)
        g = stribeck(v, self.f_coulomb, self.f_static, self.v_stribeck)
        dz, force = lugre(v, self.z, self.sigma0, self.sigma1, self.sigma2, g, self.v_eps)
        self.der(self.z, dz)
        self.eq(self.v, v)
        self.eq(self.F, force)
        self.eq(self.a.f, self.F)
