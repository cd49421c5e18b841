"""pneumatic.ProportionalValve43: proportional 4/3 directional valve (docs/physics.md §Valves)."""
from __future__ import annotations

import math

import casadi as ca

from sepp_net import smooth
from sepp_net.component import Component, Input, Param, Port, State, Var

from . import flow
from .volume import PortVolume


class ProportionalValve43(PortVolume, type_name="pneumatic.ProportionalValve43"):
    """Proportional 4/3 valve (MPYE-type 5/3 with merged exhausts), ports P, T, A, B.

    Command (docs/physics.md §Valves, Amesim convention): s_cmd = u/u_max, u in ±u_max (±10 V);
    s > 0 opens P->A and B->T, s < 0 opens P->B and A->T.
    Spool: order 2, ẍs + 2ζωn ẋs + ωn² xs = ωn² s_cmd (ωn = 2π f_n),
    states xs, vs; order 1, τ ẋs = s_cmd - xs (τ = 0: 1/(2π f_n); vs is then a variable,
    stays 0). The spool position is saturated smoothly to [-1, 1]: s = smooth_sat(xs).
    Metering edges (docs/physics.md §Valves): A_PA = area_PA sat((s - o_P)/(1 - o_P)),
    A_BT = area_BT sat((s - o_T)/(1 - o_T)), A_PB = area_PB sat((-s - o_P)/(1 - o_P)),
    A_AT = area_AT sat((-s - o_T)/(1 - o_T)), with a C¹ sat that is exactly 0 when the edge
    is covered and exactly 1 for a saturated spool (width eps, :func:`flow.edge_opening`),
    plus the leakage floor ``leak`` on every edge. o_P = o_T = 0 is
    the critical closed centre; o_T = -0.05 the semi-open "ABT" centre (A and B vent at
    s = 0). Each edge is an orifice of thesis eq. (4.4) with cd and the laminar blend,
    upwind enthalpy (docs/physics.md §Orifice flow, §Valves).
    Units: areas m², flows kg/s; m_flow_A / m_flow_B are the flows out of the valve into
    the A / B lines.
    """
    P = Port("pneumatic", capacity="V_port", doc="supply port (1)")
    T = Port("pneumatic", capacity="V_port", doc="exhaust port (3/5 merged)")
    A = Port("pneumatic", capacity="V_port", doc="working port A (opens from P for u > 0)")
    B = Port("pneumatic", capacity="V_port", doc="working port B (opens from P for u < 0)")
    u = Input("V", doc="command voltage (±u_max)")
    u_max = Param("V", default=10.0, min=0, min_open=True, doc="command for full stroke")
    area = Param("m^2", default=7e-6, min=0, plausible=(None, 1e-2),
                 doc="max opening area of each edge")
    area_PA = Param("m^2", default="area", min=0, doc="max area P->A")
    area_PB = Param("m^2", default="area", min=0, doc="max area P->B")
    area_AT = Param("m^2", default="area", min=0, doc="max area A->T")
    area_BT = Param("m^2", default="area", min=0, doc="max area B->T")
    cd = Param("1", default=0.72, min=0, max=1, doc="discharge coefficient")
    b_lam = Param("1", default=flow.B_LAM, min=0.6, max=0.99999, doc="laminar blend start")
    order = Param(default=2, structural=True, choices=(1, 2), doc="spool dynamics order")
    f_n = Param("Hz", default=80.0, min=0, min_open=True, doc="spool natural frequency")
    zeta = Param("1", default=0.8, min=0, doc="spool damping ratio")
    tau = Param("s", default=0.0, min=0, doc="first-order spool lag (order 1); 0 = 1/(2π f_n)")
    o_P = Param("1", default=0.0, min=-0.5, max=0.5,
                doc="supply-edge offset (normalized stroke; > 0 overlap, < 0 underlap)")
    o_T = Param("1", default=0.0, min=-0.5, max=0.5,
                doc="exhaust-edge offset (ABT semi-open centre: -0.05)")
    leak = Param("m^2", default=1e-10, min=0, doc="leakage area floor of every edge")
    eps = Param("1", default=1e-3, min=0, min_open=True, doc="width of the smooth saturations")
    xs = State("1", start=0.0, nominal=1.0, doc="spool position (normalized)")
    vs = State("1/s", start=0.0, nominal=100.0, doc="spool velocity")
    s = Var("1", nominal=1.0, doc="saturated spool position")
    A_PA = Var("m^2", nominal=1e-6, doc="opening area P->A")
    A_PB = Var("m^2", nominal=1e-6, doc="opening area P->B")
    A_AT = Var("m^2", nominal=1e-6, doc="opening area A->T")
    A_BT = Var("m^2", nominal=1e-6, doc="opening area B->T")
    m_flow_A = Var("kg/s", nominal=1e-3, start=0.0, doc="mass flow out of the valve into line A")
    m_flow_B = Var("kg/s", nominal=1e-3, start=0.0, doc="mass flow out of the valve into line B")

    def equations(self):
        wn = 2.0 * math.pi * self.f_n
        s_cmd = self.u / self.u_max
        if self.order == 2:
            self.der(self.xs, self.vs)
            self.der(self.vs, wn * wn * (s_cmd - self.xs) - 2.0 * self.zeta * wn * self.vs)
        else:
            tau = ca.if_else(self.tau > 0, self.tau, 1.0 / wn)
            self.der(self.xs, (s_cmd - self.xs) / tau)
            self.drop(self.vs, 0.0)                  # no spool velocity state in order 1
        s = smooth.smooth_sat(self.xs, -1.0, 1.0, self.eps)

        def edge(a_max, z, o):
            return flow.open_area(a_max * flow.edge_opening(z, o, self.eps) + self.leak)

        A_PA = edge(self.area_PA, s, self.o_P)
        A_PB = edge(self.area_PB, -s, self.o_P)
        A_AT = edge(self.area_AT, -s, self.o_T)
        A_BT = edge(self.area_BT, s, self.o_T)

        P, T, A, B = self.P, self.T, self.A, self.B

        def orifice(area, up, dn):
            m = flow.mdot_eq44(self.cd * area, up.p, up.T, dn.p, dn.T, b_lam=self.b_lam)
            return m, flow.upwind_enthalpy(m, up.T, dn.T, flow.conduction(area))

        m_PA, H_PA = orifice(A_PA, P, A)
        m_PB, H_PB = orifice(A_PB, P, B)
        m_AT, H_AT = orifice(A_AT, A, T)
        m_BT, H_BT = orifice(A_BT, B, T)

        self.eq(P.m_flow, m_PA + m_PB)
        self.eq(P.H_flow, H_PA + H_PB)
        self.eq(A.m_flow, m_AT - m_PA)
        self.eq(A.H_flow, H_AT - H_PA)
        self.eq(B.m_flow, m_BT - m_PB)
        self.eq(B.H_flow, H_BT - H_PB)
        self.eq(T.m_flow, -(m_AT + m_BT))
        self.eq(T.H_flow, -(H_AT + H_BT))
        self.eq(self.s, s)
        self.eq(self.A_PA, A_PA)
        self.eq(self.A_PB, A_PB)
        self.eq(self.A_AT, A_AT)
        self.eq(self.A_BT, A_BT)
        self.eq(self.m_flow_A, m_PA - m_AT)
        self.eq(self.m_flow_B, m_PB - m_BT)
