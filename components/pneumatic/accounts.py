"""What a component contributes to the mass and energy accounts of a run.

A component declares, next to its ports and parameters, what the air report
(:func:`.air.air_consumption`, ``report(res, "air")``) should sum for it; the report
knows no component type and no gas constant::

    class Source(Component, type_name="example.Source"):
        port = Port("pneumatic", storage=True)
        ...
        drawn = Supply("port", gas_constant=R_AIR)

Declarations (each names variables of its own component, as the Result reads them):

* :class:`Supply` -- mass drawn from a supply through a port (``-port.m_flow``), the
  enthalpy it carries and the isothermal compression work ``∫ ṁ R T ln(p/p_amb) dt``
  with the ``gas_constant`` R the component gives;
* :class:`Exhaust` -- mass leaving the network through a port (``port.m_flow``), or
  through a variable (``Exhaust(m_flow="m_leak")``); ``ambient=True`` makes its port's
  pressure the ambient pressure of the isothermal work;
* :class:`Stored` -- variables [kg] of stored gas mass (``Stored("m_A", "m_B")``);
* :class:`Work` -- mechanical power delivered through a flange, ``-force·velocity``
  (``Work("rod.f", "rod.v")``; rotational: ``Work("flange.tau", "flange.w")``);
* :class:`Heat` -- a heat flow variable [W] into the component (``Heat("Q_flow")``).

The compiler ignores these declarations (their kind is ``"account"``, a kind of its
own like the core's excitation declarations); they are read from the class with
:func:`accounts`. A user's component imports them from here like the library's.
"""
from __future__ import annotations

from sepp_net.component import Declaration

P_AMBIENT = 101325.0        # Pa: ambient pressure when no Exhaust declares the ambient


class Account(Declaration):
    """Base of the accounting declarations (kind ``"account"``)."""

    kind = "account"
    role = "account"

    def __get__(self, obj, objtype=None):
        return self                      # a declaration, never a symbol


class Supply(Account):
    """Mass drawn from a supply through ``port`` (positive out of the component)."""

    role = "supply"

    def __init__(self, port: str, gas_constant: float, p_ambient: float = P_AMBIENT):
        self.port, self.gas_constant, self.p_ambient = port, gas_constant, p_ambient
        self.m_flow, self.H_flow = f"{port}.m_flow", f"{port}.H_flow"
        self.p, self.T = f"{port}.p", f"{port}.T"


class Exhaust(Account):
    """Mass leaving the network: through ``port`` (``port.m_flow``, positive into the
    component) or a mass-flow variable ``m_flow`` [kg/s] (positive out of the network)."""

    role = "exhaust"

    def __init__(self, port: str | None = None, m_flow: str | None = None,
                 ambient: bool = False):
        if (port is None) == (m_flow is None):
            raise TypeError("Exhaust() takes a port or a m_flow variable, not both")
        self.m_flow = m_flow if port is None else f"{port}.m_flow"
        self.p = None if port is None else f"{port}.p"
        self.ambient = ambient and port is not None


class Stored(Account):
    """Variables [kg] whose sum is the gas mass stored in the component."""

    role = "stored"

    def __init__(self, *masses: str):
        self.masses = masses


class Work(Account):
    """Mechanical power delivered through a flange: ``-force * velocity`` [W] (through
    variables are positive into the component)."""

    role = "work"

    def __init__(self, force: str, velocity: str):
        self.force, self.velocity = force, velocity


class Heat(Account):
    """A heat flow variable [W] into the component (from its walls)."""

    role = "heat"

    def __init__(self, q_flow: str):
        self.q_flow = q_flow


def accounts(cls) -> list[Account]:
    """The accounting declarations of a component class, in declaration order."""
    return [d for d in cls.declarations.values() if isinstance(d, Account)]
