"""The pneumatic domain: absolute pressure and temperature across, mass and enthalpy flow
through (positive into the component), and how pneumatic quantities are shown.

Pressures are absolute everywhere in sepp-net, so "bar" is bar absolute. A valve's
volume flow is shown in l/min, as data sheets give it; gas masses in g.
"""
from sepp_net.domains import Domain, Variable, register_domain
from sepp_net.units import display_as

PNEUMATIC = register_domain(Domain(
    "pneumatic",
    across=(Variable("p", "Pa", 1e5, "pressure", display="bar"),
            Variable("T", "K", 300.0, "temperature")),
    through=(Variable("m_flow", "kg/s", 1e-3, "mass flow rate", display="g/s"),
             Variable("H_flow", "W", 300.0, "enthalpy flow rate")),
    storage_hint="insert a restriction between them or merge them into one volume"))

display_as("m^3/s", "l/min")        # valve data sheets
display_as("kg", "g")               # stored gas, air drawn
