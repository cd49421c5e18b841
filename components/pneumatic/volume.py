"""C-type element: pneumatic.Volume, and the chamber balance shared with the cylinder.

Energy and mass balance of a uniform ideal-gas volume with (p, T) as states
(docs/physics.md §Volume):

    ṗ = [ (k-1)(ΣḢ + Q̇) - k p V̇ ] / V
    Ṫ = T/(p V) [ (k-1) ΣḢ - R T Σṁ + (k-1)(Q̇ - p V̇) ]

where Σṁ and ΣḢ = Σ ṁ_i cp T_i^up are the flows *into* the volume (the port through
variables), and Q̇ = h A_w (T_wall - T) is the wall heat flow.
"""
from __future__ import annotations

import math

import casadi as ca

from sepp_net import smooth
from sepp_net.component import Component, Param, Port, State, Var

from .accounts import Heat, Stored
from . import flow

K, R = flow.KAPPA, flow.R_AIR
V_MIN_FRACTION = 1e-3           # volumes are kept above this fraction of their dead volume
V_PORT = 1e-6                   # m³: a port's fitting (push-in fitting and port bore, G1/8)


def chamber_rates(p, T, V, dV, m_in, H_in, Q):
    """(ṗ, Ṫ) of docs/physics.md §Volume for a chamber of volume V(t) (dV = V̇)."""
    dp = ((K - 1.0) * (H_in + Q) - K * p * dV) / V
    dT = T / (p * V) * ((K - 1.0) * H_in - R * T * m_in + (K - 1.0) * (Q - p * dV))
    return dp, dT


def chamber_volume(V0, area, s, width):
    """(V, dV/ds) of a piston chamber of dead volume V0 and piston area A at stroke s.

    ``V = V_min + softplus(V0 + A s - V_min, width)``, V_min = V_MIN_FRACTION·V0: the
    linear V0 + A s (exactly, to double precision, while V0 + A s - V_min ≫ width) that
    bottoms out smoothly at V_min instead of reaching zero when the piston penetrates
    its end stop by more than V0/A. The chamber's V̇ = (dV/ds) ṡ and its pressure force
    p dV/ds use the same derivative, so the gas does exactly the work the piston receives
    at any penetration (energy is conserved, docs/physics.md §Cylinder).
    """
    V_min = V_MIN_FRACTION * V0
    z = V0 + area * s - V_min
    V = V_min + smooth.softplus(z, width)
    dV_ds = area * 0.5 * (1.0 + ca.tanh(z / (2.0 * width)))     # d softplus / dz
    return V, dV_ds


def sphere_area(V):
    """Surface [m²] of a sphere of volume V [m³]: (36 π)^(1/3) V^(2/3)."""
    return (36.0 * math.pi) ** (1.0 / 3.0) * ca.fmax(V, 0.0) ** (2.0 / 3.0)


class PortVolume(Component):
    """Partial base of a restriction: the volume ``V_port`` of each of its ports' fittings.

    A restriction's port that declares ``capacity="V_port"`` brings this volume to its
    node: a node that no storage sets and only restrictions join gets a pneumatic.Volume
    of the sum of its ports' V_port (the node rule, docs/physics.md §Nodes). 1 cm³ is a
    push-in fitting with its port bore (G1/8, 4-6 mm tube); 0 leaves the node algebraic.
    """
    V_port = Param("m^3", default=V_PORT, min=0, plausible=(None, 1e-3),
                   doc="volume of each port's fitting, given to a node without storage")


class Volume(Component, type_name="pneumatic.Volume"):
    """Rigid pneumatic volume (tank, hose, manifold) with one or two ports.

    States p [Pa abs] and T [K]; docs/physics.md §Volume balances (module docstring). ``heat``:
    ``"wall"`` (default) Q̇ = h A_w (T_wall - T) with A_w = ``A_w`` or, when A_w = 0, the
    area of a sphere of volume V; ``"adiabatic"`` Q̇ = 0; ``"isothermal"`` the gas stays at
    T_wall: ṗ = R T_wall Σṁ / V (T is then a variable equal to T_wall; ports carry
    T_wall). Both ports see the same p and T (a well-mixed volume); b may stay open
    (plugged). Var ``m`` = p V/(R T) is the gas mass [kg]. A Volume connected at another
    storage's port (a cylinder chamber) merges with it: its V adds to the chamber's dead
    volume (the node rule, docs/physics.md §Nodes).
    Source: docs/physics.md §Volume, §2.4; thesis §5.4 (h = 50 W/(m² K), T_wall = 293.15 K).
    """
    a = Port("pneumatic", doc="port a", storage=True, capacity="V")
    b = Port("pneumatic", doc="optional second port (plugged when open)", storage=True,
             required=False, capacity="V")
    V = Param("m^3", default=1e-3, min=0, plausible=(1e-8, 10.0), min_open=True, doc="volume")
    p0 = Param("Pa", default=101325.0, min=0, plausible=flow.P_ABS, min_open=True,
               doc="initial pressure")
    T0 = Param("K", default=293.15, min=0, plausible=(200.0, 600.0), min_open=True,
               doc="initial temperature")
    heat = Param(default="wall", structural=True, choices=("adiabatic", "wall", "isothermal"),
                 doc="heat exchange model")
    h = Param("W/(m^2*K)", default=50.0, min=0, doc="wall heat-transfer coefficient")
    A_w = Param("m^2", default=0.0, min=0, doc="wall area; 0 = sphere of volume V")
    T_wall = Param("K", default=293.15, min=0, plausible=(200.0, 600.0), min_open=True,
                   doc="wall temperature")
    p = State("Pa", start="p0", nominal=1e5, doc="pressure")
    T = State("K", start="T0", nominal=300.0, doc="temperature")
    m = Var("kg", nominal=1e-3, doc="gas mass p V/(R T)")
    Q_flow = Var("W", nominal=10.0, start=0.0, doc="wall heat flow into the gas")
    stored = Stored("m")
    heat_in = Heat("Q_flow")
    node_storage_of = "pneumatic"     # what the node rule adds at a node of restrictions

    def equations(self):
        a, b = self.a, self.b
        p, T, V = self.p, self.T, self.V
        m_in = a.m_flow + b.m_flow
        H_in = a.H_flow + b.H_flow
        if self.heat == "isothermal":
            T_gas = self.T_wall
            self.der(p, R * T_gas * m_in / V)
            self.drop(T, self.T_wall)
            # the heat the wall supplies to hold T: dU/dt = cv T Σṁ = ΣḢ + Q
            Q = flow.CV * T_gas * m_in - H_in
        else:
            T_gas = T
            if self.heat == "wall":
                A_w = ca.if_else(self.A_w > 0, self.A_w, sphere_area(V))
                Q = self.h * A_w * (self.T_wall - T)
            else:
                Q = 0.0
            dp, dT = chamber_rates(p, T, V, 0.0, m_in, H_in, Q)
            self.der(p, dp)
            self.der(T, dT)
        self.eq(self.Q_flow, Q)
        self.eq(self.m, p * V / (R * T_gas))
        for port in (a, b):
            self.eq(port.p, p)
            self.eq(port.T, T_gas)
