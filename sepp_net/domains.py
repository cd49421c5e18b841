"""Port domains: the across (potential) and through (flow) variables of each kind of port.

Through variables are positive *into* the component. In a connection set the across
variables are equal and the through variables sum to zero. The signal domain is causal:
every input equals the one output that drives it.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Variable:
    name: str
    unit: str
    nominal: float = 1.0
    doc: str = ""           # what it is, in words (the hint of a misspelt cyl.A.pressure)


@dataclass(frozen=True)
class Domain:
    name: str
    across: tuple[Variable, ...]
    through: tuple[Variable, ...]
    storage_hint: str = ""      # what to insert between two storages of this domain
    causal: bool = False

    @property
    def variables(self) -> tuple[Variable, ...]:
        return self.across + self.through


PNEUMATIC = Domain(
    "pneumatic",
    across=(Variable("p", "Pa", 1e5, "pressure"), Variable("T", "K", 300.0, "temperature")),
    through=(Variable("m_flow", "kg/s", 1e-3, "mass flow rate"),
             Variable("H_flow", "W", 300.0, "enthalpy flow rate")),
    storage_hint="insert a restriction between them or merge them into one volume")
TRANSLATIONAL = Domain(
    "translational",
    across=(Variable("x", "m", 0.1, "position"), Variable("v", "m/s", 0.1, "velocity speed")),
    through=(Variable("f", "N", 100.0, "force"),),
    storage_hint="insert a compliance between them or merge them into one mass")
ROTATIONAL = Domain(
    "rotational",
    across=(Variable("phi", "rad", 1.0, "angle"),
            Variable("w", "rad/s", 1.0, "angular velocity speed")),
    through=(Variable("tau", "N*m", 10.0, "torque"),),
    storage_hint="insert a torsional compliance between them or merge them into one inertia")
THERMAL = Domain(
    "thermal",
    across=(Variable("T", "K", 300.0, "temperature"),),
    through=(Variable("Q_flow", "W", 10.0, "heat flow rate"),),
    storage_hint="insert a thermal conductance between them or merge them")
SIGNAL = Domain("signal", across=(Variable("value", "1"),), through=(), causal=True)

DOMAINS: dict[str, Domain] = {d.name: d for d in
                              (PNEUMATIC, TRANSLATIONAL, ROTATIONAL, THERMAL, SIGNAL)}


def domain(name: str | Domain) -> Domain:
    if isinstance(name, Domain):
        return name
    try:
        return DOMAINS[name]
    except KeyError:
        raise ValueError(f"unknown domain '{name}' (known: {', '.join(DOMAINS)})") from None
