"""A user's own component: a laminar leak between two pneumatic ports.

Loaded by a netlist with ``imports: [leaky_parts.py]``; written exactly as the library
writes its components (see docs/custom_components.md).
"""
from sepp_net import Component, Param, Port, Var
from sepp_net.components.pneumatic.flow import upwind_enthalpy


class LaminarLeak(Component, type_name="custom.LaminarLeak"):
    """Laminar leak a -> b: ṁ = K (p_a − p_b), upwind enthalpy flow ṁ cp T_up.

    Units: K [kg/(s·Pa)], ṁ [kg/s]. Source: docs/physics.md §Cylinder (seal leakage, laminar form).
    """
    a = Port("pneumatic", doc="high-pressure side")
    b = Port("pneumatic", doc="low-pressure side")
    K = Param("kg/(s*Pa)", default=1e-9, min=0, doc="leak conductance")
    m_flow = Var("kg/s", nominal=1e-4, start=0.0, doc="leak flow a -> b")

    def equations(self):
        m = self.K * (self.a.p - self.b.p)
        H = upwind_enthalpy(m, self.a.T, self.b.T)
        self.eq(self.m_flow, m)
        self.eq(self.a.m_flow, m)          # through variables are positive into the component
        self.eq(self.b.m_flow, -m)
        self.eq(self.a.H_flow, H)
        self.eq(self.b.H_flow, -H)
