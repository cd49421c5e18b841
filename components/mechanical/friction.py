"""Friction that sticks: the LuGre bristle model (Canudas de Wit et al. 1995).

The laws are pure functions (floats or CasADi SX, as in ``components/pneumatic/flow.py``)
so other components (a cylinder's seals, a rotary actuator) can reuse them:

* :func:`stribeck` -- the steady-state friction magnitude
  ``g(v) = F_C + (F_S - F_C) exp(-(v/v_s)²)``, the one Stribeck level of
  :func:`~sepp_net.components.mechanical.laws.stribeck_level` (re-exported here);
* :func:`lugre` -- the bristle rate ``dz/dt`` and the friction force of the LuGre model;
* :func:`elastoplastic` -- the same for the elasto-plastic model (Dupont et al. 2002).

Sign convention as in ``translational.py``: the element between flanges a and b resists
the relative velocity ``v = v_a - v_b`` with the force ``F``; ``a.f = F``, ``b.f = -F``.
"""
from __future__ import annotations

import math

import casadi as ca

from sepp_net import smooth
from sepp_net.component import Component, Param, Port, State, Var

from .laws import stribeck_level as stribeck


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


def elastoplastic(v, z, sigma0, sigma1, sigma2, g, z_ba, v_eps):
    """Elasto-plastic bristle model: ``(dz/dt, F)`` (Dupont, Hayward, Armstrong &
    Altpeter, "Single state elastoplastic friction models", IEEE TAC 47(5), 2002):

        dz/dt = v (1 - α(z, v) σ0 |z| / g(v))   while v pushes z outwards (v z > 0),
        dz/dt = v                              otherwise,
        F = σ0 z + σ1 dz/dt + σ2 v,

    ``α = 0`` for |z| <= z_ba (purely elastic: no drift), ``1/2 sin(π(s - 1/2)) + 1/2``
    with ``s = (|z| - z_ba)/(z_max - z_ba)`` up to ``z_max = g(v)/σ0``, then 1. The
    one-sided switch ``v z > 0`` is ``(1 + tanh(v sign(z)/v_eps))/2`` (masked by α = 0
    near z = 0, and multiplied by v, so dz/dt is continuous). z_ba is kept below
    0.99 z_max.
    """
    z_max = g / sigma0
    z_b = ca.fmin(z_ba, 0.99 * z_max)
    s = smooth.sat((ca.fabs(z) - z_b) / (z_max - z_b), 0.0, 1.0)
    alpha = 0.5 * ca.sin(math.pi * (s - 0.5)) + 0.5
    outwards = 0.5 * (1.0 + ca.tanh(v * ca.sign(z) / v_eps))
    dz = v * (1.0 - alpha * outwards * ca.fabs(z) / z_max)
    return dz, sigma0 * z + sigma1 * dz + sigma2 * v


class _Bristles(Component):
    """Ports, parameters and equations shared by the bristle (single-state) models; a
    model defines ``law(v, g) -> (dz/dt, F)``."""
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
                  doc="smoothing velocity of the bristle law (≪ v_stribeck)")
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
        dz, force = self.law(v, stribeck(v, self.f_coulomb, self.f_static, self.v_stribeck))
        self.der(self.z, dz)
        self.eq(self.v, v)
        self.eq(self.F, force)
        self.eq(self.a.f, self.F)


class LuGreFriction(_Bristles, type_name="mechanical.LuGreFriction"):
    """LuGre friction between flanges a and b (b open: against the ground).

    With the relative velocity ``v = v_a - v_b`` and the mean bristle deflection z::

        g(v)  = F_C + (F_S - F_C) exp(-(v/v_s)²)
        dz/dt = v - σ0 |v| z / g(v)
        F     = σ0 z + σ1 dz/dt + σ2 v,     a.f = F, b.f = -F

    (|v| = v·tanh(v/v_eps)). Below the static force F_S the flanges stick: a force F
    applied slowly and held gives the presliding displacement
    x_p = (F_S/σ0) ln(F_S/(F_S - F)) (z = F/σ0 of it elastic) and no drift; an
    oscillating force below F_S drifts slowly (the elasto-plastic model does not).
    The friction breaks away at F_S and settles on the
    Stribeck curve ``F = g(v) sign(v) + σ2 v`` at steady velocity. σ1 damps the bristle
    (2·sqrt(σ0·m) is critical damping with a mass m). The defaults are the paper's
    simulation values. Source: C. Canudas de Wit, H. Olsson, K. J. Åström, P. Lischinsky,
    "A new model for control of systems with friction", IEEE TAC 40(3), 1995, eqs.
    (1)-(4) and their simulation parameters. Reference tests (tests/test_mechanical_friction.py): hold below breakaway
    (x_p in closed form, no drift in 10 s), breakaway force under a slow ramp within a few % of F_S,
    the steady Stribeck curve in closed form. Stiffer than mechanical.Friction (time
    constant ~σ1/σ0, bristle period 2π·sqrt(m/σ0)); see docs/friction.md.
    """
    def law(self, v, g):
        return lugre(v, self.z, self.sigma0, self.sigma1, self.sigma2, g, self.v_eps)


class ElastoPlasticFriction(_Bristles, type_name="mechanical.ElastoPlasticFriction"):
    """Elasto-plastic friction between flanges a and b (b open: against the ground).

    The LuGre bristle with a purely elastic zone (Dupont et al. 2002)::

        g(v)  = F_C + (F_S - F_C) exp(-(v/v_s)²),      z_max = g(v)/σ0
        dz/dt = v (1 - α(z, v) σ0 |z|/g(v)) while v z > 0, else v
        F     = σ0 z + σ1 dz/dt + σ2 v,                a.f = F, b.f = -F

    α is 0 for |z| <= z_ba, rises as a half sine to 1 at z_max (see
    :func:`elastoplastic`). Up to the breakaway displacement z_ba the bristle is a
    spring: a force F < σ0 z_ba is held with the displacement F/σ0 exactly, and an
    oscillating force below it makes no drift at all (LuGre drifts). Beyond z_ba it
    slides as LuGre: breakaway at F_S, the Stribeck curve at steady velocity. Keep
    z_ba < F_C/σ0 (it is capped at 0.99 z_max). Source: P. Dupont, V. Hayward, B.
    Armstrong, F. Altpeter, "Single state elastoplastic friction models", IEEE TAC 47(5),
    2002. Reference tests (tests/test_mechanical_friction.py): held displacement F/σ0,
    no drift under an oscillating force, breakaway, Stribeck curve. See docs/friction.md.
    """
    z_ba = Param("m", default=5e-6, min=0, doc="breakaway displacement (elastic up to it, < F_C/σ0)")

    def law(self, v, g):
        return elastoplastic(v, self.z, self.sigma0, self.sigma1, self.sigma2, g, self.z_ba,
                             self.v_eps)
