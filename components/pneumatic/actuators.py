"""Pneumatic actuators: pneumatic.SingleActingCylinder, RodlessCylinder, RotaryActuator,
Gripper.

Every chamber is the uniform ideal-gas balance of :func:`.volume.chamber_rates` with a
moving wall (V̇ = displacement × speed) and wall heat h A_w (T_wall − T), its volume
floored like the double-acting pneumatic.Cylinder's; the stroke limits are the one-sided
penalty contacts of :func:`mechanical.translational.contact_force` (gated, zero away
from the stop). None carries friction or a moving mass: put a mechanical.Mass (and
mechanical.Friction) on the rod / carriage / jaw node, a mechanical.Inertia on the shaft.
"""
from __future__ import annotations

import math

import casadi as ca

from sepp_net.component import Component, Param, Port, State, Var

from ..mechanical.translational import contact_force
from . import flow
from .volume import V_MIN_FRACTION, chamber_rates


def stops(x, v, x_max, k, c, eps):
    """Force in +x of the two stroke limits at 0 and x_max (penalty contacts)."""
    return contact_force(-x, -v, k, c, eps) - contact_force(x - x_max, v, k, c, eps)


class ChamberGas(Component):
    """Partial base: the gas parameters of an actuator's chambers (initial temperature,
    wall heat transfer, the ambient outside), shared with pneumatic.Cylinder."""
    T0 = Param("K", default=293.15, min=0, plausible=(200.0, 600.0), min_open=True,
               doc="initial gas temperature")
    h = Param("W/(m^2*K)", default=50.0, min=0, doc="wall heat-transfer coefficient (0: adiabatic)")
    T_wall = Param("K", default=293.15, min=0, plausible=(200.0, 600.0), min_open=True,
                   doc="wall temperature")
    p_atm = Param("Pa", default=101325.0, min=0, doc="ambient pressure outside")


class Chambers(ChamberGas):
    """Partial base: the chamber equations of the actuators."""

    def chamber(self, port, p, T, V, dV, V0, wall_area):
        """der(p), der(T) and the port's p, T of a chamber of volume V (V̇ = dV); returns
        the floored volume. ``wall_area(V)`` is the wetted wall area [m²]."""
        V = ca.fmax(V, V_MIN_FRACTION * V0)
        Q = self.h * wall_area(V) * (self.T_wall - T)
        dp, dT = chamber_rates(p, T, V, dV, port.m_flow, port.H_flow, Q)
        self.der(p, dp)
        self.der(T, dT)
        self.eq(port.p, p)
        self.eq(port.T, T)
        return V


class TwoChambers(Chambers):
    """Partial base: dead volumes, initial pressures and states of chambers A and B."""
    V0_A = Param("m^3", default=2e-6, min=0, plausible=(1e-9, 1e-2), min_open=True,
                 doc="dead volume of chamber A")
    V0_B = Param("m^3", default=2e-6, min=0, plausible=(1e-9, 1e-2), min_open=True,
                 doc="dead volume of chamber B")
    pA0 = Param("Pa", default=101325.0, min=0, plausible=flow.P_ABS, min_open=True,
                doc="initial pressure in A")
    pB0 = Param("Pa", default=101325.0, min=0, plausible=flow.P_ABS, min_open=True,
                doc="initial pressure in B")
    pA = State("Pa", start="pA0", nominal=1e5, doc="pressure in chamber A")
    TA = State("K", start="T0", nominal=300.0, doc="temperature in chamber A")
    pB = State("Pa", start="pB0", nominal=1e5, doc="pressure in chamber B")
    TB = State("K", start="T0", nominal=300.0, doc="temperature in chamber B")


class LinearStops(Component):
    """Partial base: the stroke-limit contact parameters of a linear actuator (the
    double-acting pneumatic.Cylinder's too)."""
    k_stop = Param("N/m", default=1e7, min=0, min_open=True, doc="end-stop stiffness")
    c_stop = Param("N*s/m", default=2e4, min=0, doc="end-stop damping")
    x_eps = Param("m", default=1e-6, min=0, min_open=True, doc="contact onset smoothing length")


def piston_wall(area, bore):
    """Wall area of a cylindrical chamber of cross-section ``area``: 2 A + π D V/A."""
    return lambda V: 2.0 * area + math.pi * bore * V / area


class SingleActingCylinder(Chambers, LinearStops, type_name="pneumatic.SingleActingCylinder"):
    """Single-acting cylinder with a return spring, push or pull type.

    x = rod.x ∈ [0, stroke], + = extension. ``push``: the chamber is on the cap side
    (A = π D²/4, V = V0 + A x); the pressure extends, the spring (preload F0 at x = 0,
    rate k) retracts: F = (p − p_atm) A − (F0 + k x) + F_stop. ``pull``: the chamber is
    on the rod side (A = π (D² − d²)/4, V = V0 + A (stroke − x)); the pressure retracts,
    the spring holds the rod out: F = −(p − p_atm) A + F0 + k (stroke − x) + F_stop.
    rod.f = −F. Chamber: reference balances of pneumatic.Volume with V̇ (SEPP thesis §4,
    eq. of the cylinder chambers), wall A_w = 2 A + π D V/A. Source: Beater "Pneumatic
    Drives" §4 (single-acting cylinders). Reference tests: static force balance
    (p − p_atm) A = F0 + k x and the extend/return times of netlists/single_acting_cylinder.yaml
    vs a quasi-static hand computation (tests/test_pneumatic_actuators.py,
    tests/test_circuits_textbook.py).
    """
    A = Port("pneumatic", storage=True, capacity="V0", doc="chamber port")
    rod = Port("translational", doc="rod (x = 0 retracted, + = extension)")
    kind = Param(default="push", structural=True, choices=("push", "pull"),
                 doc="push: pressure extends, spring retracts; pull: the reverse")
    bore = Param("m", default=0.032, min=0, plausible=(2e-3, 0.5), min_open=True,
                 doc="piston diameter D")
    rod_diameter = Param("m", default=0.012, min=0, plausible=(None, 0.3),
                         doc="rod diameter d (pull type area)")
    stroke = Param("m", default=0.05, min=0, plausible=(1e-3, 3.0), min_open=True, doc="stroke")
    V0 = Param("m^3", default=5e-6, min=0, plausible=(1e-9, 1e-2), min_open=True,
               doc="dead volume of the chamber")
    p0 = Param("Pa", default=101325.0, min=0, plausible=flow.P_ABS, min_open=True,
               doc="initial chamber pressure")
    k_spring = Param("N/m", default=1000.0, min=0, doc="return spring rate k")
    F_spring0 = Param("N", default=20.0, min=0, doc="spring preload F0 at the rest position")
    p = State("Pa", start="p0", nominal=1e5, doc="chamber pressure")
    T = State("K", start="T0", nominal=300.0, doc="chamber temperature")
    x = Var("m", nominal=0.05, doc="rod position (alias of rod.x)")
    V = Var("m^3", nominal=1e-4, doc="chamber volume")
    F_pressure = Var("N", nominal=100.0, doc="pressure force on the rod in +x")
    F_spring = Var("N", nominal=100.0, doc="spring force on the rod in +x")
    F_stop = Var("N", nominal=100.0, doc="stroke-limit force on the rod in +x")
    m = Var("kg", nominal=1e-4, doc="gas mass in the chamber")

    def equations(self):
        D, L = self.bore, self.stroke
        x, v = self.rod.x, self.rod.v
        if self.kind == "push":
            area = math.pi * D ** 2 / 4.0
            V_geo, dV, sign, travel = self.V0 + area * x, area * v, 1.0, x
        else:
            area = math.pi * (D ** 2 - self.rod_diameter ** 2) / 4.0
            V_geo, dV, sign, travel = self.V0 + area * (L - x), -area * v, -1.0, L - x
        V = self.chamber(self.A, self.p, self.T, V_geo, dV, self.V0, piston_wall(area, D))
        F_p = sign * (self.p - self.p_atm) * area
        F_k = -sign * (self.F_spring0 + self.k_spring * travel)
        F_s = stops(x, v, L, self.k_stop, self.c_stop, self.x_eps)
        self.eq(self.rod.f, -(F_p + F_k + F_s))
        self.eq(self.x, x)
        self.eq(self.V, V)
        self.eq(self.F_pressure, F_p)
        self.eq(self.F_spring, F_k)
        self.eq(self.F_stop, F_s)
        self.eq(self.m, self.p * V / (flow.R_AIR * self.T))


class RodlessCylinder(TwoChambers, LinearStops, type_name="pneumatic.RodlessCylinder"):
    """Rodless (band or magnetically coupled) cylinder: equal areas A = π D²/4 both sides.

    x = carriage.x ∈ [0, stroke]; V_A = V0_A + A x, V_B = V0_B + A (stroke − x);
    F = (pA − pB) A + F_stop in +x, carriage.f = −F (no rod: the ambient does not act).
    Chambers: the balances of pneumatic.Volume with V̇ (SEPP thesis §4), wall 2 A + π D V/A.
    Reference test: a carriage held by a spring settles at x = (pA − pB) A/k
    (tests/test_pneumatic_actuators.py).
    """
    A = Port("pneumatic", storage=True, capacity="V0_A",
             doc="chamber A port (pushes the carriage to +x)")
    B = Port("pneumatic", storage=True, capacity="V0_B", doc="chamber B port")
    carriage = Port("translational", doc="carriage (x = 0 at the A end)")
    bore = Param("m", default=0.025, min=0, plausible=(2e-3, 0.5), min_open=True,
                 doc="piston diameter D")
    stroke = Param("m", default=0.5, min=0, plausible=(1e-3, 3.0), min_open=True, doc="stroke")
    x = Var("m", nominal=0.1, doc="carriage position")
    F_pressure = Var("N", nominal=100.0, doc="pressure force (pA − pB) A in +x")

    def equations(self):
        D, L = self.bore, self.stroke
        area = math.pi * D ** 2 / 4.0
        x, v = self.carriage.x, self.carriage.v
        wall = piston_wall(area, D)
        self.chamber(self.A, self.pA, self.TA, self.V0_A + area * x, area * v, self.V0_A, wall)
        self.chamber(self.B, self.pB, self.TB, self.V0_B + area * (L - x), -area * v,
                     self.V0_B, wall)
        F_p = (self.pA - self.pB) * area
        F_s = stops(x, v, L, self.k_stop, self.c_stop, self.x_eps)
        self.eq(self.carriage.f, -(F_p + F_s))
        self.eq(self.x, x)
        self.eq(self.F_pressure, F_p)


class RotaryActuator(TwoChambers, type_name="pneumatic.RotaryActuator"):
    """Rotary vane actuator (single vane): chambers A and B either side of the vane.

    Displacement per radian D_v = w (R² − r²)/2 (vane width w, outer radius R, hub
    r = hub_ratio·R);
    φ = shaft.phi ∈ [0, swing]; V_A = V0_A + D_v φ, V_B = V0_B + D_v (swing − φ);
    torque T = (pA − pB) D_v + T_stop in +φ, shaft.tau = −T. Wall of a sector chamber of
    angle θ = V/D_v: 2 w (R − r) + θ (R² − r²) + θ w (R + r). Stops at 0 and ``swing``
    (penalty contacts, N·m/rad). Source: Beater "Pneumatic Drives" §4 (semi-rotary drives).
    Reference test: a shaft held by a torsion spring settles at φ = (pA − pB) D_v/k
    (tests/test_pneumatic_actuators.py).
    """
    A = Port("pneumatic", storage=True, capacity="V0_A",
             doc="chamber A port (turns the shaft to +phi)")
    B = Port("pneumatic", storage=True, capacity="V0_B", doc="chamber B port")
    shaft = Port("rotational", doc="output shaft (phi = 0 at the A end)")
    vane_width = Param("m", default=0.03, min=0, plausible=(1e-3, 0.5), min_open=True,
                       doc="vane width w (axial)")
    radius = Param("m", default=0.03, min=0, plausible=(1e-3, 0.5), min_open=True,
                   doc="outer radius R of the vane")
    hub_ratio = Param("1", default=1 / 3, min=0, max=0.95, doc="hub radius over vane radius r/R")
    swing = Param("rad", default=math.pi, min=0, min_open=True, max=1.9 * math.pi,
                  doc="swing angle")
    k_stop = Param("N*m/rad", default=1e5, min=0, min_open=True, doc="stop stiffness")
    c_stop = Param("N*m*s/rad", default=200.0, min=0, doc="stop damping")
    phi_eps = Param("rad", default=1e-5, min=0, min_open=True, doc="contact onset smoothing")
    phi = Var("rad", nominal=1.0, doc="shaft angle")
    torque = Var("N*m", nominal=1.0, doc="pressure torque (pA − pB) D_v")

    def equations(self):
        w, R = self.vane_width, self.radius
        r = self.hub_ratio * R
        Dv = w * (R ** 2 - r ** 2) / 2.0
        phi, om = self.shaft.phi, self.shaft.w

        def wall(V):
            theta = V / Dv
            return 2.0 * w * (R - r) + theta * (R ** 2 - r ** 2) + theta * w * (R + r)

        self.chamber(self.A, self.pA, self.TA, self.V0_A + Dv * phi, Dv * om, self.V0_A, wall)
        self.chamber(self.B, self.pB, self.TB, self.V0_B + Dv * (self.swing - phi), -Dv * om,
                     self.V0_B, wall)
        T_p = (self.pA - self.pB) * Dv
        T_s = stops(phi, om, self.swing, self.k_stop, self.c_stop, self.phi_eps)
        self.eq(self.shaft.tau, -(T_p + T_s))
        self.eq(self.phi, phi)
        self.eq(self.torque, T_p)


class Gripper(TwoChambers, LinearStops, type_name="pneumatic.Gripper"):
    """Parallel gripper: a double-acting piston driving the jaws through a wedge/lever.

    The jaw port is one jaw, x = jaw travel ∈ [0, jaw_stroke] from fully open (+ =
    closing); the piston moves x/ratio. Piston: A_A = π D²/4 (closing side), A_B =
    π (D² − d²)/4; F_piston = pA A_A − pB A_B − p_atm (A_A − A_B). Each of the ``jaws``
    jaws gets F = η F_piston/(jaws · ratio) + F_stop in +x (power balance with a constant
    efficiency η), jaw.f = −F; stroke limits at 0 and jaw_stroke. A gripped part is a
    mechanical.EndStop at its width. Chambers: the balances of pneumatic.Volume with V̇.
    Source: Festo/Schunk gripper data sheets (grip force per jaw vs pressure). Reference
    test: grip force on a part = η ((p − p_atm) A_A)/(jaws·ratio) (tests/test_pneumatic_actuators.py).
    """
    A = Port("pneumatic", storage=True, capacity="V0_A", doc="closing chamber port (chamber A)")
    B = Port("pneumatic", storage=True, capacity="V0_B", doc="opening chamber port (chamber B)")
    jaw = Port("translational", doc="one jaw (x = 0 fully open, + = closing)")
    bore = Param("m", default=0.016, min=0, plausible=(2e-3, 0.5), min_open=True,
                 doc="piston diameter D")
    rod_diameter = Param("m", default=0.006, min=0, plausible=(None, 0.3),
                         doc="piston rod diameter d")
    jaw_stroke = Param("m", default=0.005, min=0, plausible=(1e-4, 0.1), min_open=True,
                       doc="travel of each jaw")
    ratio = Param("1", default=0.5, min=0, min_open=True, doc="jaw travel per piston travel")
    jaws = Param("1", default=2, min=1, doc="number of jaws")
    efficiency = Param("1", default=0.9, min=0, min_open=True, max=1,
                       doc="mechanical efficiency η of the wedge/lever")
    x = Var("m", nominal=0.005, doc="jaw travel")
    F_grip = Var("N", nominal=100.0, doc="pressure force on each jaw (+ closing)")

    def equations(self):
        D = self.bore
        A_A = math.pi * D ** 2 / 4.0
        A_B = math.pi * (D ** 2 - self.rod_diameter ** 2) / 4.0
        x, v = self.jaw.x, self.jaw.v
        xp, vp, Lp = x / self.ratio, v / self.ratio, self.jaw_stroke / self.ratio
        self.chamber(self.A, self.pA, self.TA, self.V0_A + A_A * xp, A_A * vp, self.V0_A,
                     piston_wall(A_A, D))
        self.chamber(self.B, self.pB, self.TB, self.V0_B + A_B * (Lp - xp), -A_B * vp,
                     self.V0_B, piston_wall(A_B, D))
        F_piston = self.pA * A_A - self.pB * A_B - self.p_atm * (A_A - A_B)
        F_jaw = self.efficiency * F_piston / (self.jaws * self.ratio)
        F_s = stops(x, v, self.jaw_stroke, self.k_stop, self.c_stop, self.x_eps)
        self.eq(self.jaw.f, -(F_jaw + F_s))
        self.eq(self.x, x)
        self.eq(self.F_grip, F_jaw)
