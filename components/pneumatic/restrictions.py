"""R-type pneumatic elements (no storage): pneumatic.Orifice, pneumatic.Diffuser, pneumatic.Pipe.

Each computes the mass flow and the upwind enthalpy flow from the p and T it sees at its
ports (docs/physics.md §Orifice flow, §Restrictions). Put a pneumatic.Volume (or a
cylinder chamber) on at
least one side; two restrictions in series make a volume-less junction, which is legal
(the compiler solves its p and T) but slower than a small Volume.
"""
from __future__ import annotations

import casadi as ca

from sepp_net.component import Component, Param, Port, Var

from .accounts import Exhaust
from . import flow
from .volume import PortVolume


class Restriction(PortVolume):
    """Base of a storage-less two-port pneumatic element a <-> b (MSL ``PartialTwoPort``).

    What enters at a leaves at b: ``a.m_flow = ṁ``, ``b.m_flow = -ṁ``, ``a.H_flow = Ḣ``,
    ``b.H_flow = -Ḣ`` (:meth:`pass_through`), with the upwind enthalpy flow of
    :meth:`upwind`. Subclasses compute ṁ from
    ``self.a`` and ``self.b`` in their ``equations()``.
    """
    a = Port("pneumatic", capacity="V_port", doc="port a")
    b = Port("pneumatic", capacity="V_port", doc="port b")

    def upwind(self, m_flow, area):
        """Ḣ a -> b carried by ``m_flow`` (ṁ cp T_up) plus the conduction floor of ``area``."""
        return flow.upwind_enthalpy(m_flow, self.a.T, self.b.T, flow.conduction(area))

    def pass_through(self, m_flow, H_flow):
        """The port balance of a storage-less element (flows a -> b)."""
        self.eq(self.a.m_flow, m_flow)
        self.eq(self.b.m_flow, -m_flow)
        self.eq(self.a.H_flow, H_flow)
        self.eq(self.b.H_flow, -H_flow)


def orifice_flow(law, cd_model, area, cd, C, b_cr, m_iso, b_lam, pa, Ta, pb, Tb):
    """Mass flow a -> b for the Orifice's parameter set (shared with Diffuser)."""
    if law == "iso6358":
        C_eff = ca.if_else(C > 0, C, flow.sonic_conductance(cd * area))
        return flow.mdot_iso6358(C_eff, pa, Ta, pb, Tb, b=b_cr, m=m_iso, b_lam=b_lam)
    if cd_model == "perry":
        return flow.mdot_eq44(area, pa, Ta, pb, Tb, b_lam=b_lam, perry=True)
    return flow.mdot_eq44(cd * area, pa, Ta, pb, Tb, b_lam=b_lam)


class Orifice(Restriction, type_name="pneumatic.Orifice"):
    """Fixed compressible orifice a <-> b.

    ``law="eq44"`` (default): thesis eq. (4.4), ṁ = Cd A pu/sqrt(R Tu) ψ(pd/pu), choke clamp
    at r_cr = 0.5283. ``cd_model="perry"`` replaces the constant ``cd`` by
    Perry's Cd(r), thesis eq. (4.5).
    ``law="iso6358"``: ṁ = C ρ0 pu sqrt(T0/Tu) [1-((r-b)/(1-b))²]^m, ρ0 = 1.185 kg/m³,
    T0 = 293.15 K; C = 0 (default) takes the sonic conductance equivalent
    to cd·area (C = S ψ_max/(ρ0 sqrt(R T0)), 1.992e-9 m³/(s Pa) per mm²).
    Both laws get the C¹ cubic laminar blend for r > ``b_lam``, reverse
    flow by symmetry and the upwind enthalpy flow ṁ cp T_up.
    Units: ṁ kg/s (a -> b positive), Ḣ W.
    """
    area = Param("m^2", default=7e-6, min=0, plausible=(None, 1e-2),
                 doc="geometric area A (0: closed, a 1e-18 m² leak remains)")
    cd = Param("1", default=0.72, min=0, max=1, doc="discharge coefficient (constant model)")
    law = Param(default="eq44", structural=True, choices=("eq44", "iso6358"),
                doc="flow law: thesis eq. (4.4) or ISO 6358 (C, b, m)")
    cd_model = Param(default="constant", structural=True, choices=("constant", "perry"),
                     doc="eq44 only: constant cd, or Perry's Cd(r) (thesis eq. 4.5)")
    C = Param("m^3/(s*Pa)", default=0.0, min=0,
              doc="ISO 6358 sonic conductance (iso6358 law); 0 = from cd*area")
    b_cr = Param("1", default=flow.B_ISO, min=0, max=flow.B_CR_MAX,
                 doc="ISO 6358 critical pressure ratio b (< the laminar blend start)")
    m_iso = Param("1", default=0.5, min=0, min_open=True, doc="ISO 6358 subsonic index m")
    b_lam = Param("1", default=flow.B_LAM, min=flow.B_CR_MAX, min_open=True, max=0.99999,
                  doc="pressure ratio where the laminar (linear) blend starts (> b_cr)")
    m_flow = Var("kg/s", nominal=1e-3, start=0.0, doc="mass flow a -> b")
    H_flow = Var("W", nominal=300.0, start=0.0, doc="enthalpy flow a -> b")

    def equations(self):
        a, b = self.a, self.b
        area = flow.open_area(self.area)
        m = orifice_flow(self.law, self.cd_model, area, self.cd, self.C, self.b_cr,
                         self.m_iso, self.b_lam, a.p, a.T, b.p, b.T)
        H = self.upwind(m, area)
        self.eq(self.m_flow, m)
        self.eq(self.H_flow, H)
        self.pass_through(m, H)


class Diffuser(PortVolume, type_name="pneumatic.Diffuser"):
    """Orifice from port a to a fixed back-pressure (an aeration diffuser).

    ṁ = Cd A pu/sqrt(R Tu) ψ_reg(r) of thesis eq. (4.4) between (a.p, a.T) and
    (p_back, T_back), reverse flow by symmetry (gas coming back enters at T_back).
    Thesis §5.6 diffusers: 325 / 375 / 200 mm²; Cd 0.7 and p_back = p_atm are proposals
   . ``m_flow`` is positive out of the node into the
    diffuser [kg/s]. Reference test: tests/test_pneumatic_components.py (eq. 4.4 flow).
    """
    a = Port("pneumatic", capacity="V_port", doc="inlet")
    area = Param("m^2", default=325e-6, min=0, plausible=(None, 1e-2), doc="orifice area")
    cd = Param("1", default=0.7, min=0, max=1, doc="discharge coefficient")
    p_back = Param("Pa", default=101325.0, min=0, min_open=True,
                   doc="back-pressure (atmosphere, or + water head)")
    T_back = Param("K", default=293.15, min=0, plausible=(200.0, 600.0), min_open=True,
                   doc="temperature of the back side")
    b_lam = Param("1", default=flow.B_LAM, min=0.6, max=0.99999, doc="laminar blend start")
    m_flow = Var("kg/s", nominal=1e-2, start=0.0, doc="mass flow out of a through the diffuser")
    exhausted = Exhaust("a")

    def equations(self):
        area = flow.open_area(self.area)
        m = flow.mdot_eq44(self.cd * area, self.a.p, self.a.T, self.p_back, self.T_back,
                           b_lam=self.b_lam)
        self.eq(self.m_flow, m)
        self.eq(self.a.m_flow, m)
        self.eq(self.a.H_flow, flow.upwind_enthalpy(m, self.a.T, self.T_back,
                                                    flow.conduction(area)))


class Pipe(Restriction, type_name="pneumatic.Pipe"):
    """A pipe or hose as a pure resistance a <-> b (no storage).

    Isothermal line at the mean density, ρ_m Δp = (pa² - pb²)/(2 R T_m), with Darcy
    friction: laminar 64/Re, turbulent Colebrook (solved explicitly for the flow), a smooth
    min of the two Reynolds numbers, plus minor losses ``zeta`` as a series quadratic
    resistance. Linear at Δp = 0 (Hagen-Poiseuille), C¹. No choking and no acceleration
    term: keep Δp/p moderate (use an Orifice for short high-Δp restrictions).
    Add a pneumatic.Volume of V = π D² L/4 next to it (or split the line into
    Volume-Pipe-Volume cells) for the line capacitance.
    Units: m, Pa·s; ṁ kg/s (a -> b positive).
    """
    length = Param("m", default=1.0, min=0, plausible=(1e-3, 100.0), min_open=True, doc="length L")
    diameter = Param("m", default=0.006, min=0, plausible=(2e-4, 0.2), min_open=True,
                     doc="inner diameter D")
    roughness = Param("m", default=1.5e-6, min=0, doc="absolute wall roughness ε")
    zeta = Param("1", default=0.0, min=0, doc="sum of minor-loss coefficients ζ")
    mu = Param("Pa*s", default=flow.MU_AIR, min=0, min_open=True, doc="dynamic viscosity of air")
    m_flow = Var("kg/s", nominal=1e-3, start=0.0, doc="mass flow a -> b")
    Re = Var("1", nominal=1e4, start=0.0, doc="Reynolds number |ṁ| D/(A μ)")

    def equations(self):
        a, b = self.a, self.b
        m = flow.mdot_pipe(a.p, a.T, b.p, b.T, self.length, self.diameter, self.roughness,
                           self.zeta, self.mu)
        area = ca.pi * self.diameter ** 2 / 4.0
        H = self.upwind(m, area)
        self.eq(self.m_flow, m)
        self.eq(self.Re, ca.sqrt(m * m + 1e-20) * self.diameter / (area * self.mu))
        self.pass_through(m, H)
