"""The Component base class, its declarations, and the registry of component types.

A component is a small class that reads like the physics::

    class Orifice(Component, type_name="pneumatic.Orifice"):
        '''Compressible orifice, thesis eq. (4.4).'''
        a = Port("pneumatic", doc="inlet")
        b = Port("pneumatic", doc="outlet")
        area = Param("m^2", default=7e-6, min=0, doc="geometric area")

        def equations(self):
            m_flow, H_flow = orifice_law(self.area, self.a, self.b)
            self.eq(self.a.m_flow, m_flow)        # 0 = lhs - rhs
            self.eq(self.b.m_flow, -m_flow)
            ...

Declarations (class attributes, in order):

* :class:`Port` -- an acausal port of a domain (``pneumatic``, ``translational``, ...).
  ``storage=True`` says the component sets the port's across variables from its own
  states (a volume, a mass); two storage ports of one domain in a connection set are an
  error. ``required=False`` ports may be left open: an open port has zero through
  variables (a plugged pneumatic port, a free flange).
* :class:`Input` / :class:`Output` -- causal signal ports with a unit. An open input
  takes its ``default`` (a number or the name of a Param) or is an error.
* :class:`Param` -- a parameter with unit, default, bounds and doc. Parameters are
  CasADi symbols at compile time; ``structural=True`` ones (a centre type, a table) are
  plain Python values fixed at compile time.
* :class:`State` -- a differential variable with unit, start (a number or a Param name)
  and nominal value (used to scale tolerances).
* :class:`Var` -- an algebraic variable (recorded, solved by the compiler).

In :meth:`Component.equations` attribute access gives CasADi SX symbols: ``self.area``,
``self.a.p``, ``self.x``; ``self.time`` is time. Write ``self.der(state, expr)`` for
``der(state) = expr`` and ``self.eq(lhs, rhs)`` for ``0 = lhs - rhs``;
``self.drop(state, value)`` turns a state into a plain variable in a structural mode.
"""
from __future__ import annotations

import difflib
import inspect
from dataclasses import dataclass, field
from typing import Any, ClassVar

from .domains import Domain, domain as _domain
from .guard import finite_problem

REQUIRED = object()   # marker: a Param without default must be given in the netlist


class Declaration:
    """Base of the class-level declarations; a descriptor returning the bound value."""

    kind = "declaration"

    def __set_name__(self, owner, name):
        self.name = name

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        try:
            return obj._bound[self.name]
        except (AttributeError, KeyError):
            raise AttributeError(
                f"{type(obj).__name__}.{self.name} is only available once the component "
                "is compiled (inside equations() or breakpoints())") from None


class Port(Declaration):
    kind = "port"

    def __init__(self, domain: str | Domain, doc: str = "", required: bool = True,
                 storage: bool = False):
        self.domain = _domain(domain)
        self.doc, self.required, self.storage = doc, required, storage


class Input(Declaration):
    kind = "input"

    def __init__(self, unit: str = "1", doc: str = "", default: Any = REQUIRED):
        self.unit, self.doc, self.default = unit, doc, default
        self.domain = _domain("signal")

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


class Output(Declaration):
    kind = "output"

    def __init__(self, unit: str = "1", doc: str = "", nominal: float = 1.0):
        self.unit, self.doc, self.nominal = unit, doc, nominal
        self.domain = _domain("signal")
        self.required = False


class Param(Declaration):
    kind = "param"

    def __init__(self, unit: str = "1", default: Any = REQUIRED, min: float | None = None,
                 max: float | None = None, doc: str = "", structural: bool = False,
                 choices: tuple | None = None, min_open: bool = False):
        self.unit, self.default, self.min, self.max = unit, default, min, max
        self.doc, self.structural, self.choices = doc, structural, choices
        self.min_open = min_open   # True: value must be > min, not >= min

    def check(self, value) -> str | None:
        """A message if a numeric ``value`` is NaN or infinite or breaks the bounds, else None."""
        if self.choices is not None:
            if value not in self.choices:
                return f"must be one of {', '.join(map(repr, self.choices))}"
            return None
        if isinstance(value, (list, tuple)):       # a structural table: every entry finite
            return next((f"entry {k + 1} {m}" for k, v in enumerate(value)
                         if (m := finite_problem(v))), None)
        if not isinstance(value, (int, float)):
            return None
        if finite_problem(value):
            return finite_problem(value)
        if self.min is not None and (value < self.min or (self.min_open and value == self.min)):
            return f"{value:g} is below its lower bound {'>' if self.min_open else '>='} {self.min:g}"
        if self.max is not None and value > self.max:
            return f"{value:g} is above its upper bound {self.max:g}"
        return None


class State(Declaration):
    kind = "state"

    def __init__(self, unit: str = "1", start: float | str = 0.0, nominal: float = 1.0,
                 doc: str = ""):
        self.unit, self.start, self.nominal, self.doc = unit, start, nominal, doc


class Var(Declaration):
    kind = "var"

    def __init__(self, unit: str = "1", nominal: float = 1.0, start: float | None = None,
                 doc: str = ""):
        self.unit, self.nominal, self.doc = unit, nominal, doc
        self.start = nominal if start is None else start


@dataclass
class PortVars:
    """The symbols of one acausal port: ``port.p``, ``port.m_flow`` ..."""
    domain: Domain
    symbols: dict = field(default_factory=dict)

    def __getattr__(self, name):
        try:
            return self.__dict__["symbols"][name]
        except KeyError:
            raise AttributeError(f"a {self.domain.name} port has no variable '{name}' "
                                 f"(it has {', '.join(self.symbols)})") from None


REGISTRY: dict[str, type["Component"]] = {}


class Component:
    """Base class of every component, library or user-written."""

    type_name: ClassVar[str | None] = None
    declarations: ClassVar[dict[str, Declaration]] = {}

    def __init_subclass__(cls, type_name: str | None = None, **kw):
        super().__init_subclass__(**kw)
        decls: dict[str, Declaration] = {}
        for base in reversed(cls.__mro__[1:]):
            decls.update(getattr(base, "declarations", {}))
        decls.update({k: v for k, v in vars(cls).items() if isinstance(v, Declaration)})
        cls.declarations = decls
        cls.type_name = type_name
        if type_name is not None:
            if cls.equations is Component.equations:
                raise TypeError(f"component {cls.__name__} ({type_name}) must define "
                                "equations()")
            register(cls, type_name)

    def __init__(self, name: str, bound: dict[str, Any], time=None):
        self.name = name
        self._bound = bound
        self.time = time
        self._der: list[tuple[Any, Any]] = []
        self._eqs: list[Any] = []
        self._dropped: list[tuple[Any, Any]] = []

    # -- what components write in equations() -------------------------------------
    def der(self, state, expr) -> None:
        """``der(state) = expr``."""
        self._der.append((state, expr))

    def drop(self, state, value) -> None:
        """In this structural mode ``state`` is not a state: it is the variable ``= value``
        (e.g. an isothermal volume's T, a first-order spool's velocity)."""
        self._dropped.append((state, value))

    def eq(self, lhs, rhs=0.0) -> None:
        """The algebraic equation ``lhs = rhs`` (residual ``lhs - rhs``)."""
        self._eqs.append(lhs - rhs)

    def connected(self, port: str) -> bool:
        """Whether ``port`` is connected in the netlist (known at compile time)."""
        return port in getattr(self, "_connected", ())

    def equations(self) -> None:
        """Write the component's equations with :meth:`der` and :meth:`eq` (every
        registered component overrides it; registration checks that)."""

    def breakpoints(self, t_end: float) -> list[float]:
        """Times in [0, t_end] where the inputs this component makes jump (numeric params)."""
        return []

    # -- introspection --------------------------------------------------------------
    @classmethod
    def of_kind(cls, kind: str) -> dict[str, Declaration]:
        return {k: d for k, d in cls.declarations.items() if d.kind == kind}

    @classmethod
    def describe(cls) -> dict:
        """Ports, parameters, states and outputs, for the CLI and the generated docs."""
        def unit_default(d):
            if d.default is REQUIRED:
                return None
            return d.default
        out = {"type": cls.type_name, "doc": inspect.cleandoc(cls.__doc__ or ""), "ports": {},
               "params": {}, "states": {}, "outputs": {}}
        for k, d in cls.declarations.items():
            if d.kind == "port":
                out["ports"][k] = {"domain": d.domain.name, "doc": d.doc,
                                   "required": d.required, "storage": d.storage}
            elif d.kind in ("input", "output"):
                out["ports"][k] = {"domain": "signal " + d.kind, "unit": d.unit, "doc": d.doc,
                                   "required": d.required,
                                   "default": None if d.kind == "output" else unit_default(d)}
            elif d.kind == "param":
                out["params"][k] = {"unit": d.unit, "default": unit_default(d), "min": d.min,
                                    "max": d.max, "doc": d.doc, "structural": d.structural,
                                    "choices": d.choices}
            elif d.kind == "state":
                out["states"][k] = {"unit": d.unit, "start": d.start, "nominal": d.nominal,
                                    "doc": d.doc}
            elif d.kind == "var":
                out["outputs"][k] = {"unit": d.unit, "doc": d.doc}
        for k, d in cls.of_kind("output").items():
            out["outputs"][k] = {"unit": d.unit, "doc": d.doc}
        return out


def register(cls: type[Component], type_name: str) -> None:
    if "." not in type_name:
        raise ValueError(f"component type '{type_name}' must be named 'domain.Name'")
    REGISTRY[type_name] = cls


def lookup(type_name: str) -> type[Component]:
    """The class registered as ``type_name``; KeyError with close matches otherwise."""
    load_library()
    try:
        return REGISTRY[type_name]
    except KeyError:
        raise KeyError(type_name, difflib.get_close_matches(type_name, REGISTRY, n=3,
                                                            cutoff=0.5)) from None


_library_loaded = False


def load_library() -> None:
    """Import every installed component library once.

    Libraries announce themselves as entry points of the group ``sepp_net.libraries``
    (the shipped one is ``sepp_net.components``), so the core never imports them by name.
    """
    global _library_loaded
    if not _library_loaded:
        from importlib.metadata import entry_points
        for ep in entry_points(group="sepp_net.libraries"):
            ep.load()
        _library_loaded = True
