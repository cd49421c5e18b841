"""pneumatic.Cylinder: double-acting cylinder with both chambers inside (docs/physics.md
§Cylinder).

Built from the library's shared laws, not from sub-components: the chamber balance and
volume of :mod:`.volume` (:func:`chamber_rates`, :func:`chamber_volume`), the friction law
and the end-stop contact law of :mod:`sepp_net.components.mechanical.laws`.
"""
from __future__ import annotations

import math

from sepp_net.component import Param, Port, State, Var

from .accounts import Exhaust, Heat, Stored, Work
from ..mechanical.laws import contact_force
from ..mechanical.translational import StribeckParams
from . import flow
from .actuators import ChamberGas, LinearStops
from .volume import chamber_rates, chamber_volume

stop_force = contact_force      # the cylinder's end stops are the shared contact law


class Cylinder(LinearStops, ChamberGas, StribeckParams, type_name="pneumatic.Cylinder"):
    """Double-acting pneumatic cylinder, chambers A (cap side) and B (rod side) inside.

    Geometry: asymmetric A_A = π D²/4, A_B = π (D² - d²)/4; symmetric (through rod)
    A_A = A_B = π (D² - d²)/4. x = rod.x, 0 at the cap end, positive = extension;
    V_A = V0_A + A_A x, V_B = V0_B + A_B (L - x), each bottoming out smoothly at
    1e-3 of its dead volume (:func:`chamber_volume`) with V̇ and the pressure force both
    taken from dV/dx, so the gas does exactly the work the piston receives.
    Chambers: the energy balance of a uniform ideal gas (SEPP thesis §4.4; Beater,
    Pneumatic Drives, ch. 3) with wall heat Q̇ = h A_w (T_wall - T),
    A_w = 2 A + π D V/A (h = 0: adiabatic). States pA, TA, pB, TB.
    Force on the rod node in +x: F = F_pressure - F_friction + F_stop,
    F_pressure = pA V_A'(x) - pB |V_B'(x)| - p_atm (A_A - A_B) (= pA A_A - pB A_B -
    p_atm (A_A - A_B) inside the stroke), so rod.f = -F. The cylinder owns no x/v: put a
    mechanical.Mass (piston + rod + load mass) on the rod node.
    Friction: thesis eq. (4.8), b v + tanh(v/v_eps) [Fc + (Fs - Fc) exp(-(v/v_s)²)]
    (shared law ``stribeck_friction``). End stops at x = 0 and x = stroke: the shared
    penalty contact law ``contact_force`` (k_stop 1e7 N/m, c_stop 2e4 N s/m), exactly
    zero at and between the stroke ends. Leakage: laminar K_leak (pA - pB) A -> B,
    K_leak_ext (pB - p_atm) B -> atmosphere, upwind enthalpy. Reference tests:
    tests/test_pneumatic_components.py (static force balance, isentropic air spring, the
    rest position L + F/k_stop, the friction coast-down) and tests/test_pneumatic_audit.py
    (energy balance of a 20 m/s impact, no stop force at x = 0).
    """
    A = Port("pneumatic", doc="cap-side chamber port", storage=True, capacity="V0_A")
    B = Port("pneumatic", doc="rod-side chamber port", storage=True, capacity="V0_B")
    rod = Port("translational", doc="rod (x = 0 at the cap end, + = extension)")
    travel = "stroke"     # geometry: the rod runs from 0 to stroke (read by the diagnosis)
    kind = Param(default="asymmetric", structural=True, choices=("asymmetric", "symmetric"),
                 doc="single rod, or through rod (equal areas)")
    bore = Param("m", default=0.1, min=0, plausible=(2e-3, 0.5), min_open=True,
                 doc="piston diameter D")
    rod_diameter = Param("m", default=0.05, min=0, plausible=(None, 0.3), doc="rod diameter d")
    stroke = Param("m", default=0.4, min=0, plausible=(1e-3, 3.0), min_open=True, doc="stroke L")
    V0_A = Param("m^3", default=50e-6, min=0, plausible=(1e-9, 1e-2), min_open=True,
                 doc="dead volume of chamber A")
    V0_B = Param("m^3", default=50e-6, min=0, plausible=(1e-9, 1e-2), min_open=True,
                 doc="dead volume of chamber B")
    pA0 = Param("Pa", default=101325.0, min=0, plausible=flow.P_ABS, min_open=True,
                doc="initial pressure in A")
    pB0 = Param("Pa", default=101325.0, min=0, plausible=flow.P_ABS, min_open=True,
                doc="initial pressure in B")
    x_eps = Param("m", default=1e-5, min=0, min_open=True, doc="end-stop smoothing width")
    K_leak = Param("kg/(s*Pa)", default=0.0, min=0, doc="internal leakage conductance A <-> B")
    K_leak_ext = Param("kg/(s*Pa)", default=0.0, min=0, doc="rod-seal leakage B -> atmosphere")
    pA = State("Pa", start="pA0", nominal=1e5, doc="pressure in chamber A")
    TA = State("K", start="T0", nominal=300.0, doc="temperature in chamber A")
    pB = State("Pa", start="pB0", nominal=1e5, doc="pressure in chamber B")
    TB = State("K", start="T0", nominal=300.0, doc="temperature in chamber B")
    x = Var("m", nominal=0.1, doc="rod position (alias of rod.x)")
    V_A = Var("m^3", nominal=1e-3, doc="volume of chamber A")
    V_B = Var("m^3", nominal=1e-3, doc="volume of chamber B")
    F_pressure = Var("N", nominal=1e3, doc="pressure force pA A_A - pB A_B - p_atm (A_A - A_B)")
    F_friction = Var("N", nominal=1e2, doc="friction force (opposes v)")
    F_stop = Var("N", nominal=1e3, doc="end-stop force (+: pushes towards extension)")
    m_A = Var("kg", nominal=1e-3, doc="gas mass in A")
    m_B = Var("kg", nominal=1e-3, doc="gas mass in B")
    m_leak = Var("kg/s", nominal=1e-6, start=0.0, doc="rod-seal leakage B -> atmosphere")
    Q_flow = Var("W", nominal=10.0, start=0.0, doc="wall heat flow into both chambers")
    stored = Stored("m_A", "m_B")
    leaked = Exhaust(m_flow="m_leak")
    work = Work("rod.f", "rod.v")
    heat_in = Heat("Q_flow")

    def equations(self):
        D, d, L = self.bore, self.rod_diameter, self.stroke
        A_full = math.pi * D ** 2 / 4.0
        A_ann = math.pi * (D ** 2 - d ** 2) / 4.0
        A_A = A_ann if self.kind == "symmetric" else A_full
        A_B = A_ann
        x, v = self.rod.x, self.rod.v
        V_A, dVA_dx = chamber_volume(self.V0_A, A_A, x, A_A * self.x_eps)
        V_B, dVB_ds = chamber_volume(self.V0_B, A_B, L - x, A_B * self.x_eps)
        pA, TA, pB, TB = self.pA, self.TA, self.pB, self.TB

        # leakage, laminar, upwind enthalpy
        m_ab = self.K_leak * (pA - pB)
        H_ab = flow.upwind_enthalpy(m_ab, TA, TB)
        m_ext = self.K_leak_ext * (pB - self.p_atm)
        H_ext = flow.upwind_enthalpy(m_ext, TB, self.T_wall)

        m_inA = self.A.m_flow - m_ab
        H_inA = self.A.H_flow - H_ab
        m_inB = self.B.m_flow + m_ab - m_ext
        H_inB = self.B.H_flow + H_ab - H_ext

        QA = self.h * (2.0 * A_A + math.pi * D * V_A / A_A) * (self.T_wall - TA)
        QB = self.h * (2.0 * A_B + math.pi * D * V_B / A_B) * (self.T_wall - TB)
        dpA, dTA = chamber_rates(pA, TA, V_A, dVA_dx * v, m_inA, H_inA, QA)
        dpB, dTB = chamber_rates(pB, TB, V_B, -dVB_ds * v, m_inB, H_inB, QB)
        self.der(pA, dpA)
        self.der(TA, dTA)
        self.der(pB, dpB)
        self.der(TB, dTB)

        F_p = pA * dVA_dx - pB * dVB_ds - self.p_atm * (A_A - A_B)
        F_f = self.friction(v)
        F_s = (stop_force(-x, -v, self.k_stop, self.c_stop, self.x_eps)
               - stop_force(x - L, v, self.k_stop, self.c_stop, self.x_eps))

        self.eq(self.rod.f, -(F_p - F_f + F_s))
        self.eq(self.A.p, pA)
        self.eq(self.A.T, TA)
        self.eq(self.B.p, pB)
        self.eq(self.B.T, TB)
        self.eq(self.x, x)
        self.eq(self.V_A, V_A)
        self.eq(self.V_B, V_B)
        self.eq(self.F_pressure, F_p)
        self.eq(self.F_friction, F_f)
        self.eq(self.F_stop, F_s)
        self.eq(self.m_A, pA * V_A / (flow.R_AIR * TA))
        self.eq(self.m_B, pB * V_B / (flow.R_AIR * TB))
        self.eq(self.m_leak, m_ext)
        self.eq(self.Q_flow, QA + QB)
