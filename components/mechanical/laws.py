"""Mechanical laws shared by the components (pure functions, floats or CasADi SX).

One law per phenomenon, used by every component that has it (docs/physics.md
§Mechanical laws):

* :func:`stribeck_level` -- the steady friction magnitude g(v) of the Stribeck curve:
  the level of :func:`stribeck_friction` and of the LuGre and elasto-plastic bristle
  models (``mechanical/friction.py``);
* :func:`stribeck_friction` -- thesis eq. (4.8) with a tanh sign: the friction of
  ``mechanical.Friction`` and of the pneumatic cylinders;
* :func:`contact_force` -- the one-sided penalty end stop of ``mechanical.EndStop`` and of
  the cylinders' stroke ends, exactly zero out of contact;
* :func:`contact_gate` -- the C¹ fade-in of that contact over its first ``x_eps``.

Like :mod:`sepp_net.components.pneumatic.flow`, each function is unit-tested with floats
and used symbolically inside ``equations()``.
"""
from __future__ import annotations

import casadi as ca

from sepp_net import smooth


def stribeck_level(v, f_coulomb, f_static, v_stribeck):
    """Steady friction magnitude ``g(v) = F_C + (F_S - F_C) exp(-(v/v_S)²)`` [N]: the
    Stribeck curve without its sign (thesis eq. (4.8); Canudas de Wit et al. 1995 eq. (3))."""
    return f_coulomb + (f_static - f_coulomb) * ca.exp(-(v / v_stribeck) ** 2)


def stribeck_friction(v, f_coulomb, f_static, v_stribeck, v_eps, b_visc=0.0):
    """Friction force [N] (same sign as v) of thesis eq. (4.8), sgn(v) -> tanh(v/v_eps).

    ``F = tanh(v/v_eps) [F_C + (F_S - F_C) exp(-(v/v_S)²)] + b v`` (Armstrong-Hélouvry's
    Stribeck curve with Coulomb level F_C, breakaway F_S, Stribeck velocity v_S and
    viscous b). Linearised at v = 0 the tanh acts as a viscous damper of F_S / v_eps.
    """
    level = stribeck_level(v, f_coulomb, f_static, v_stribeck)
    return smooth.smooth_sign(v, v_eps) * level + b_visc * v


def contact_gate(pen, x_eps):
    """C¹ fade-in of a contact: 0 for pen ≤ 0, 1 for pen ≥ x_eps, 3s² - 2s³ between
    (s = pen/x_eps), so the force and its slope are continuous at the touch-down."""
    s = ca.fmin(ca.fmax(pen / x_eps, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def contact_force(pen, pen_rate, k, c, x_eps):
    """One-sided penalty contact force ≥ 0 [N] for the penetration ``pen`` [m] (> 0 in
    contact) and its rate ``pen_rate`` [m/s].

    ``F = g(pen) softplus(k pen + c dpen/dt, k x_eps)`` with the gate
    :func:`contact_gate`: in contact (pen ≥ x_eps) it is ``max(0, k pen + c dpen/dt)`` to
    within ``k x_eps exp(-pen/x_eps)`` (a spring-damper that pushes but never pulls:
    Hunt & Crossley's objection to a linear damper is met by the max), and it is exactly
    0 for pen ≤ 0, so a piston resting at its stop position feels no force. At rest
    under a load P the penetration is P/k.
    """
    return contact_gate(pen, x_eps) * smooth.softplus(k * pen + c * pen_rate, k * x_eps)
