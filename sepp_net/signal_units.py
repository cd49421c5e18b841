"""Units of signals: the unit rules of the blocks (:mod:`sepp_net.unit_rules`) solved over
a netlist.

A declaration of unit ``"*"`` (a signal port, a parameter, a state, a variable) may say
which unit it has with a *rule*, a product of the component's declarations and units::

    y = Output("*", rule="k*u")          # a gain: y has the unit of k times that of u
    I = State("*", rule="y")             # the integral part is in output units
    ki = Param("*", rule="y/(u*s)")      # an integral gain: output per input per second
    offset = Param("*", rule="height")   # a source's offset: the unit of its height

``rule="a = b"`` says both. Names are the component's declarations; any other word is a
unit (``s``, ``V``, ``1``). :func:`infer` solves every rule of a netlist, with the
declared units (``V``, ``m``, ``Pa``), to a fixpoint over the connection sets (every
member of a signal set holds the same quantity), Modelica-style and in both directions:
an input declared in V makes the output that feeds it V. What a parameter says:

* a value written with a unit (``25 V/m``, ``$u_ref`` of a ``10 V``) has that unit;
* a bare number given to a parameter without a rule (a gain ``k: 5``) is a pure number;
* a bare number given to a parameter with a rule (``ki: 2``), and every default, is SI
  of whatever unit the rules give it; left undecided, a parameter without a rule is a
  pure number.

A unit that nothing decides stays ``"1"``; a port declared ``"1"`` (the default of
:class:`~sepp_net.component.Input` and ``Output``) says nothing and agrees with any unit.
Rules that contradict each other, or a declared unit, are a netlist error at the line of
the connection (docs/netlist_format.md, Signal units).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .errors import Problems
from .netlist import Expr, PartRef
from .unit_rules import parse
from .units import ANY, UnitError, named_unit_of, unit

LENIENT = ("1", "", "-")          # a port unit that says nothing (the declarations' default)


# -- inference ----------------------------------------------------------------------------
DIMENSIONLESS = unit("1").dimensionality


@dataclass
class _Equation:
    """``lhs = Π terms^exponent · const``, written by ``owner``'s rule ``text``;
    ``names`` shows each key (the port or parameter, not its connection set)."""
    lhs: tuple
    terms: dict
    const: object
    owner: str
    text: str
    names: dict = field(default_factory=dict)


class _Solver:
    """Unknowns are keys: ``("set", k)`` for signal connection set k, ``(comp, name)``
    for a declaration of a component; ``value`` holds those decided."""

    def __init__(self, problems, where_of, diagnose: bool = True):
        """``where_of(key)`` -> (file, line) of a key, for the messages; ``diagnose``:
        look for the bare gains that would explain a contradiction."""
        self.value: dict = {}
        self.equations: list[_Equation] = []
        self.problems, self.where_of = problems, where_of
        self.failed: set = set()
        self.facts: list = []        # (key, dims, text, loc) as given
        self.bare: set = set()       # keys given as bare numbers (pure numbers)
        self.diagnose = diagnose

    def fact(self, key, dims, text: str, loc, bare: bool = False) -> None:
        """``key`` has ``dims`` (a declared unit or a value's; ``bare``: a bare number's);
        a second, different fact of the same key is a problem at ``loc``."""
        self.facts.append((key, dims, text, loc))
        if bare:
            self.bare.add(key)
        if key not in self.value:
            self.value[key] = (dims, text)
        elif self.value[key][0] != dims and key not in self.failed:     # report it once
            self.failed.add(key)
            prev = self.value[key][1]
            self.problems.add(f"signal units do not match: {prev} feeds {text}", *loc,
                              hint=_HINT)

    def dims(self, key):
        return self.value[key][0] if key in self.value else None

    def run(self) -> None:
        """Solve every equation with one unknown left, check those with none, until
        nothing changes."""
        pending = list(self.equations)
        while pending:
            left = [eq for eq in pending if not self._step(eq)]
            if len(left) == len(pending):
                return
            pending = left

    def _step(self, eq: _Equation) -> bool:
        """Solve or check ``eq``; False while it has two unknowns or more."""
        unknown = [k for k, e in eq.terms.items() if e and k not in self.value]
        lhs_known = eq.lhs in self.value
        if len(unknown) + (not lhs_known) > 1:
            return False
        rhs = eq.const
        for k, e in eq.terms.items():
            if e and k not in unknown:
                rhs = rhs * self.dims(k) ** e
        by = f"by {eq.owner}'s {eq.text}"
        tainted = bool({eq.lhs, *eq.terms} & self.failed)   # follows from a contradiction
        if not lhs_known and not unknown:
            self.value[eq.lhs] = (rhs, by)
            self.failed |= {eq.lhs} if tainted else set()
        elif unknown:                                # lhs = rhs · x^e  ->  x
            (k,) = unknown
            e = eq.terms[k]
            self.value[k] = ((self.dims(eq.lhs) / rhs) ** (e if abs(e) == 1 else 1 / e), by)
            self.failed |= {k} if tainted else set()
        elif self.dims(eq.lhs) != rhs:
            self._conflict(eq, rhs, tainted)
        return True

    def _conflict(self, eq: _Equation, rhs, tainted: bool) -> None:
        """Report a contradiction, once: not those that follow from one reported."""
        self.failed |= {eq.lhs, *eq.terms}
        if tainted:
            return
        given = ", ".join(f"{eq.names[k]} [{named_unit_of(self.dims(k))}]"
                          for k in eq.terms if k in self.value)
        name, why = eq.names[eq.lhs], self.value[eq.lhs][1]
        why = ("as given" if why.split(" [")[0] == name else why if why.startswith("by ")
               else f"set by {why}")
        self.problems.add(f"signal units do not match: {eq.text} gives "
                          f"[{named_unit_of(rhs)}]{f' ({given})' if given else ''}, but "
                          f"{name} is [{named_unit_of(self.dims(eq.lhs))}] ({why})",
                          *self._line(eq), eq.owner, self._bare_hint(eq) or _HINT)

    def _bare_hint(self, eq: _Equation) -> str | None:
        """The likely culprits of a contradiction: the gains given as bare numbers (pure
        numbers, which convert no unit) each of which, given a unit, would remove it."""
        if not self.diagnose:
            return None
        culprits = [k for k in sorted(self.bare) if self._explains(k)]
        if not culprits:
            return None
        named = ", ".join(f"{c}.{n} (line {self.where_of((c, n))[1]})" for c, n in culprits)
        return (f"a bare number is a pure number and converts no unit: give "
                f"{'one of ' if len(culprits) > 1 else ''}{named} its unit, e.g. a "
                f"transducer from m to V as k: 25 V/m")

    def _explains(self, key) -> bool:
        """Whether the facts without ``key``'s bare number have no contradiction."""
        trial = _Solver(Problems(), self.where_of, diagnose=False)
        for k, dims, text, loc in self.facts:
            if k != key:
                trial.fact(k, dims, text, loc)
        trial.equations = self.equations
        trial.run()
        return not trial.problems.items

    def _line(self, eq: _Equation) -> tuple:
        """(file, line) of an equation: the connection of its left side, else of a term,
        else the line of its left side (a parameter's) or its component's."""
        keys = sorted((eq.lhs, *eq.terms), key=lambda k: k[0] != "set")
        places = [self.where_of(k) for k in keys]
        return next((p for p in places if p[1] is not None), self.where_of(eq.lhs))


_HINT = ("write gains and sources with their units, e.g. a transducer from m to V as "
         "k: 25 V/m; or convert with a gain block")


def infer(net, sets: list, locs: list, pdims: dict, problems) -> dict[str, str]:
    """The unit of every signal port (``comp.port``) and ``"*"`` declaration
    (``comp.name``) the rules and declared units decide, as named units (``V``, ``V/m``).

    ``sets``: the signal connection sets, lists of (component, port), outputs first;
    ``locs``: the (file, line) of each; ``pdims``: the :class:`~sepp_net.dimensions.Dim`
    of every netlist parameter. Contradictions go to ``problems``."""
    net_ports = _NetPorts(net, sets, locs)
    solver = _Solver(problems, net_ports.where)
    for k, members in enumerate(sets):
        for c, p in members:
            d = net.components[c].cls.declarations[p]
            if d.unit not in LENIENT and d.unit != ANY:
                solver.fact(("set", k), unit(d.unit).dimensionality, f"{c}.{p} [{d.unit}]",
                            locs[k])
    sources = []
    for spec in net.components.values():
        sources += _component(spec, net_ports, solver, pdims, problems)
    solver.run()
    for key in sources:                    # what nothing decided: a pure number
        solver.value.setdefault(key, (DIMENSIONLESS, "a default"))
    solver.run()
    return net_ports.units(solver)


class _NetPorts:
    """Which connection set each signal port is in, and where it is written."""

    def __init__(self, net, sets, locs):
        self.net, self.sets, self.locs = net, sets, locs
        self.set_of = {m: k for k, members in enumerate(sets) for m in members}

    def key(self, comp: str, name: str):
        full = f"{comp}.{name}"
        if full in self.net.ports:                      # a composite's own port: its part's
            return self.key(*self.net.ports[full])
        k = self.set_of.get((comp, name))
        return ("set", k) if k is not None else (comp, name)

    def is_open(self, comp, name) -> bool:
        k = self.set_of.get((comp, name))
        return k is not None and len(self.sets[k]) == 1

    def where(self, key) -> tuple:
        """(file, line) of a key: its connection's, or its component's (parameter's)."""
        if key[0] == "set":
            return self.locs[key[1]]
        spec = self.net.components[key[0]]
        return spec.loc.file, spec.lines.get(key[1], spec.loc.line)

    def units(self, solver) -> dict[str, str]:
        out = {}
        for key, (dims, _) in solver.value.items():
            names = [f"{c}.{p}" for c, p in self.sets[key[1]]] if key[0] == "set" \
                else [f"{key[0]}.{key[1]}"]
            out.update(dict.fromkeys(names, named_unit_of(dims)))
        return out


def _component(spec, ports: _NetPorts, solver: _Solver, pdims, problems) -> list:
    """The facts and equations of one component; returns its parameters that only a
    default decides (pure numbers when nothing else does)."""
    decls, c = spec.cls.declarations, spec.name
    sources = []
    for key, d in decls.items():
        if d.kind == "param" and d.unit == ANY:
            sources += _param(spec, key, d, ports, solver, pdims)
        elif d.kind == "input" and isinstance(d.default, str) and d.default in decls \
                and ports.is_open(c, key):                      # open: takes a parameter
            _rule(spec, key, d.default, ports, solver)
        if getattr(d, "rule", None):
            _rule(spec, key, d.rule, ports, solver)
    return sources


def _param(spec, key, d, ports, solver, pdims) -> list:
    """Facts of a ``"*"`` parameter from its value; ``[key]`` if only a default decides."""
    c, raw = spec.name, spec.values.get(key)
    line = (spec.loc.file, spec.lines.get(key, spec.loc.line))
    if key not in spec.values:
        if isinstance(d.default, str) and d.default in spec.cls.declarations:
            _rule(spec, key, d.default, ports, solver)
            return []
        return [] if d.rule else [(c, key)]
    if isinstance(raw, PartRef):                          # a part: its parent's parameter
        parent, pname = raw.target.rsplit(".", 1)
        solver.equations.append(_Equation((c, key), {(parent, pname): 1}, DIMENSIONLESS, c,
                                          f"{key} = {raw.target}",
                                          {(c, key): f"{c}.{key}",
                                           (parent, pname): raw.target}))
        return []
    dims = _stated(spec, key, raw, pdims)
    if dims is not None:
        solver.fact((c, key), dims, f"{c}.{key} [{named_unit_of(dims)}]", line)
    elif not d.rule:                                      # a bare gain: a pure number
        solver.fact((c, key), DIMENSIONLESS, f"{c}.{key} [1]", line, bare=True)
    return []


def _stated(spec, key, raw, pdims):
    """The dimensionality a given value states, or None (a bare number, an expression of
    bare numbers)."""
    if isinstance(raw, Expr):                             # a $expression
        try:
            got = raw.dimension({r: pdims[r] for r in raw.refs if r in pdims})
        except UnitError:
            return None                                   # reported where it is bound
        return None if got.any or got.flex else got.dims
    return spec.dims.get(key)


def _rule(spec, key, rule: str, ports: _NetPorts, solver: _Solver) -> None:
    """One equation per term of ``key``'s rule."""
    c, decls = spec.name, spec.cls.declarations
    lhs = _key(spec, key, ports)
    for term in parse(rule):
        terms, const, names = {}, DIMENSIONLESS, {lhs: f"{c}.{key}"}
        for name, e in term.items():
            d = decls.get(name)
            fixed = d is None or (d.unit != ANY and d.kind not in ("input", "output"))
            if fixed:                     # a unit, or a declaration of a fixed unit
                const = const * unit(name if d is None else d.unit).dimensionality ** e
            else:
                k = _key(spec, name, ports)
                terms[k] = terms.get(k, 0) + e
                names[k] = f"{c}.{name}"
        solver.equations.append(_Equation(lhs, terms, const, c, f"{key} = {rule.strip()}",
                                          names))


def _key(spec, name, ports: _NetPorts):
    d = spec.cls.declarations[name]
    return ports.key(spec.name, name) if d.kind in ("input", "output") else (spec.name, name)
