"""Port domains: the across (potential) and through (flow) variables of each kind of port.

Through variables are positive *into* the component. In a connection set the across
variables are equal and the through variables sum to zero. The signal domain is causal:
every input equals the one output that drives it.

The core defines only the signal domain. A library brings its physical domains and
registers them when it is imported (the shipped one: pneumatic, translational,
rotational, thermal); a port names its domain, ``Port("hydraulic")``, and the name is
looked up here, loading the installed libraries first when it is not known yet::

    HYDRAULIC = register_domain(Domain(
        "hydraulic",
        across=(Variable("p", "Pa", 1e5, "pressure", display="bar"),),
        through=(Variable("q", "m^3/s", 1e-4, "volume flow rate"),),
        storage_hint="insert a restriction between them or merge them into one volume"))
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass


@dataclass(frozen=True)
class Variable:
    name: str
    unit: str
    nominal: float = 1.0    # its scale: solver tolerances, plausibility of unlabelled data
    doc: str = ""           # what it is, in words (the hint of a misspelt cyl.A.pressure)
    display: str = ""       # the unit it is shown in (plots, reports), e.g. "bar"; "": unit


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


SIGNAL = Domain("signal", across=(Variable("value", "1"),), through=(), causal=True)

_DOMAINS: dict[str, Domain] = {SIGNAL.name: SIGNAL}


def register_domain(d: Domain) -> Domain:
    """Make ``d`` known by its name, and its variables' display units to the plots where
    their unit has none yet (:func:`sepp_net.units.display_as` replaces one); returns
    ``d``. Registering an equal domain again (a re-imported module) is harmless; another
    domain under a taken name is an error."""
    old = _DOMAINS.get(d.name)
    if old is not None and old != d:
        raise ValueError(f"a different domain '{d.name}' is already registered "
                         f"(variables {', '.join(v.name for v in old.variables)})")
    from .units import DISPLAY_UNITS, display_as
    for v in d.variables:
        if v.display and v.unit not in DISPLAY_UNITS:
            display_as(v.unit, v.display)
    _DOMAINS[d.name] = d
    return d


def domain(name: str | Domain) -> Domain:
    """The registered domain ``name`` (the installed libraries are loaded first when it is
    not known); a Domain is returned as it is. ValueError with close matches otherwise."""
    if isinstance(name, Domain):
        return name
    if name not in _DOMAINS:
        from .libraries import load_library
        load_library()
    try:
        return _DOMAINS[name]
    except KeyError:
        close = difflib.get_close_matches(str(name), _DOMAINS, n=1)
        hint = f"did you mean '{close[0]}'? " if close else ""
        raise ValueError(f"unknown domain '{name}' ({hint}known: {', '.join(_DOMAINS)}; "
                         "a library registers its own with register_domain)") from None


def registered_domains() -> tuple[Domain, ...]:
    """Every registered domain, the signal domain first, then in registration order
    (after loading the installed libraries)."""
    from .libraries import load_library
    load_library()
    return tuple(_DOMAINS.values())


def port_variable(name: str) -> Variable | None:
    """The variable of an acausal domain that the last part of ``name`` names
    (``cylinder.A.p`` -> pneumatic p, ``x`` -> translational x), or None when no domain
    has it or two domains give it different units."""
    leaf = name.rsplit(".", 1)[-1]
    found = {v.unit: v for d in registered_domains() if not d.causal
             for v in d.variables if v.name == leaf}
    return next(iter(found.values())) if len(found) == 1 else None
