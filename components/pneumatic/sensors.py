"""Pneumatic sensors: pneumatic.FlowSensor, pneumatic.PressureSensor (docs/physics.md
§Sources and sensors)."""
from __future__ import annotations

from sepp_net.component import Component, Output, Param, Port, State


class FlowSensor(Component, type_name="pneumatic.FlowSensor"):
    """Ideal in-line mass-flow meter a -> b with a first-order lag.

    The gas passes unchanged: p_a = p_b, T_a = T_b, ṁ_a = -ṁ_b, Ḣ_a = -Ḣ_b. The reading
    obeys τ dm_meas/dt = ṁ(a -> b) - m_meas (τ = 0.2 s proposed) and is the Output
    ``m_flow`` [kg/s]. Being a zero-length joint, it may not sit between two storages
    (source, volume) directly: put it next to a restriction (orifice, valve, pipe).
    """
    a = Port("pneumatic", doc="inlet (flow a -> b is positive)")
    b = Port("pneumatic", doc="outlet")
    tau = Param("s", default=0.2, min=0, min_open=True, doc="time constant of the meter")
    m_flow = Output("kg/s", doc="measured mass flow a -> b", nominal=0.1)
    m_meas = State("kg/s", start=0.0, nominal=0.1, doc="meter state (the reading)")

    def equations(self):
        a, b = self.a, self.b
        self.eq(b.p, a.p)
        self.eq(b.T, a.T)
        self.eq(b.m_flow, -a.m_flow)
        self.eq(b.H_flow, -a.H_flow)
        self.der(self.m_meas, (a.m_flow - self.m_meas) / self.tau)
        self.eq(self.m_flow, self.m_meas)


class PressureSensor(Component, type_name="pneumatic.PressureSensor"):
    """Ideal absolute-pressure sensor: draws no flow, Output ``p`` = a.p [Pa] (no lag).

    Add a signal lag (e.g. signal.FirstOrder) for transducer dynamics.
    """
    a = Port("pneumatic", probe=True, doc="measured node")
    p = Output("Pa", doc="absolute pressure", nominal=1e5)

    def equations(self):
        self.eq(self.a.m_flow, 0.0)
        self.eq(self.a.H_flow, 0.0)
        self.eq(self.p, self.a.p)
