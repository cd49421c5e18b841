"""Ideal pressure sources: pneumatic.PressureSource and pneumatic.Atmosphere.

Both are storages (they set p and T of their node; the network decides the flows).
docs/physics.md §Sources and sensors: an ideal supply at 293.15 K.
"""
from __future__ import annotations

import casadi as ca

from sepp_net.component import Component, Input, Param, Port, Var

from .accounts import Exhaust, Supply
from .flow import P_ABS, R_AIR


class PressureSource(Component, type_name="pneumatic.PressureSource"):
    """Ideal pressure source: port.p = p (or the signal p_in when connected), port.T = T.

    Absolute pressure [Pa]. Inflowing gas (reverse flow into the source) is absorbed at any
    temperature; outflowing gas leaves at T. ``m_flow`` is the mass flow delivered to the
    network (positive out of the source) [kg/s]. A time-varying supply (compressor,
    docs/physics.md §Sources and sensors) is a signal.Sine (or any signal) driving ``p_in``.
    Source: docs/physics.md §Sources and sensors; SEPP thesis §5.4 (7 barA) and §4.4
    (8 barA), 293.15 K.
    """
    port = Port("pneumatic", doc="supply port (the source sets its p and T)", storage=True)
    p = Param("Pa", default=7e5, min=0, plausible=P_ABS, min_open=True,
              doc="absolute supply pressure")
    T = Param("K", default=293.15, min=0, plausible=(200.0, 600.0), min_open=True,
              doc="supply temperature")
    p_in = Input("Pa", doc="pressure command; overrides p when connected", default="p")
    p_min = Param("Pa", default=1000.0, min=0, min_open=True, plausible=(0.0, 1e5),
                  doc="lowest absolute pressure a command p_in can set")
    m_flow = Var("kg/s", nominal=1e-3, start=0.0, doc="mass flow delivered (out of the source)")
    drawn = Supply("port", gas_constant=R_AIR)

    def equations(self):
        p = ca.fmax(self.p_in, self.p_min) if self.connected("p_in") else self.p
        self.eq(self.port.p, p)
        self.eq(self.port.T, self.T)
        self.eq(self.m_flow, -self.port.m_flow)


class Atmosphere(Component, type_name="pneumatic.Atmosphere"):
    """Ambient air: an infinite reservoir at p (101325 Pa) and T (293.15 K).

    docs/physics.md §Sources and sensors.

    ``m_flow`` is the mass flow into the atmosphere (exhaust positive) [kg/s].
    """
    port = Port("pneumatic", doc="ambient port (sets p and T)", storage=True)
    p = Param("Pa", default=101325.0, min=0, plausible=P_ABS, min_open=True,
              doc="ambient absolute pressure")
    T = Param("K", default=293.15, min=0, plausible=(200.0, 600.0), min_open=True,
              doc="ambient temperature")
    m_flow = Var("kg/s", nominal=1e-3, start=0.0, doc="mass flow exhausted into the atmosphere")
    exhausted = Exhaust("port", ambient=True)

    def equations(self):
        self.eq(self.port.p, self.p)
        self.eq(self.port.T, self.T)
        self.eq(self.m_flow, self.port.m_flow)
