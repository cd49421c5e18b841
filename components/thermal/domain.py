"""The thermal domain: temperature across, heat flow through (positive into the
component), for heat ports of walls and bodies (Modelica.Thermal.HeatTransfer's
HeatPort)."""
from sepp_net.domains import Domain, Variable, register_domain

THERMAL = register_domain(Domain(
    "thermal",
    across=(Variable("T", "K", 300.0, "temperature"),),
    through=(Variable("Q_flow", "W", 10.0, "heat flow rate"),),
    storage_hint="insert a thermal conductance between them or merge them"))
