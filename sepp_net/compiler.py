"""Netlist -> one flat semi-explicit DAE in CasADi SX.

Stages (each a function returning a dataclass):

1. :func:`instantiate` -> :class:`Instantiated`: SX symbols for every component's
   parameters, states, variables and port variables (a composite's own ports are its
   parts' ports).
2. :func:`assemble` -> :class:`Assembled`: every component's ``equations()``
   (:meth:`Component.build`), then the connection sets (connected components of
   the port graph): across variables equal, through variables sum to zero; signal inputs
   equal their one driving output. Two storage ports of one domain in a set are an error
   (unless the node rule of :mod:`sepp_net.nodes`, applied first, merged them).
3. :func:`causalize` -> :class:`Causalized`: a full bipartite matching of equations to unknowns (preferring
   equations that are linear with a constant coefficient in their variable), block
   ordering (strongly connected components) and tearing. Explicit assignments are
   substituted away (alias elimination included); only tearing variables remain as
   algebraic states ``z`` with their residuals ``alg``.
4. :func:`build_dae` -> :class:`DAE`, with the netlist parameters as symbols ``q`` and
   the component parameters ``p`` as expressions of them (:mod:`sepp_net.values`).

The result, :class:`DAE`, holds ``der(x) = ode(t, x, z, p)``, ``0 = alg(t, x, z, p)``, and
an expression of every named variable, so any of them can be recorded.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import casadi as ca
import numpy as np

from .balance import BALANCE_HINT, defined_at, imbalances
from .component import REQUIRED, Component, Equations, Every, PortVars, When, storage_hint
from .dimensions import check_bindings, parameter_dims
from .errors import NetlistError, Problems, nearest
from .graphs import condensation, connected_sets, strongly_connected, topological_order
from .matching import min_weight_full_matching
from .names import display_name
from .nodes import apply as node_rule
from .netlist import Expr, Netlist
from .signal_units import LENIENT, infer
from .units import ANY, si_unit_of
from .values import Bindings, build_bindings, resolve_netlist_params


@dataclass
class Symbol:
    sym: Any
    name: str
    nominal: float = 1.0
    start: Any = 0.0          # number, or a param name (states), or guess (unknowns)
    unit: str = "1"
    owner: str = ""


@dataclass
class DAE:
    """The compiled system. Vectors are CasADi SX; names are 'component.item[.var]'."""
    t: Any
    x: Any
    z: Any
    p: Any
    ode: Any
    alg: Any
    states: list[Symbol]
    algebraics: list[Symbol]
    params: list[Symbol]                      # name 'comp.param'; start = component spec
    x0: Any                                   # start values of x as an expression of p
    var_names: list[str]
    var_exprs: Any                            # every named variable, functions of t, x, z, p
    var_units: dict[str, str]
    alg_owners: list[str]
    instances: dict[str, Component]
    counts: dict[str, int] = field(default_factory=dict)
    aliases: dict[str, str] = field(default_factory=dict)
    # the unit of every component parameter, as inferred for "*" ones (var_units likewise)
    param_units: dict[str, str] = field(default_factory=dict)
    # netlist-level parameters: one symbol each; every component parameter (p) as an
    # expression of them; ``bindings`` resolves a run's overrides to the vectors (q, p)
    q: Any = None
    netlist_params: list[Symbol] = field(default_factory=list)   # names as users write
    p_of_q: Any = None
    bindings: Bindings | None = None
    # discrete events (docs/design_notes.md): the discrete states are the last entries of
    # p (after ``params``), constant between events; ``events`` their When/Every clauses
    # with every expression a function of t, x, z, p; d0 their start values (of p)
    discretes: list[Symbol] = field(default_factory=list)
    events: list = field(default_factory=list)
    d0: Any = None
    # the node rule (sepp_net/nodes.py): the netlist compiled (the given one, or a copy
    # with node storages added and storages merged) and what it did at each node
    netlist: Any = None
    node_notes: list = field(default_factory=list)


def _loc(spec):
    return spec.loc.file, spec.loc.line


# -- stage 1: instantiate -------------------------------------------------------------------
@dataclass
class Instantiated:
    """Symbols of every declaration of every component (stage 1)."""
    t: Any
    params: list[Symbol]
    states: list[Symbol]
    unknowns: list[Symbol]
    nodes: dict[tuple[str, str], Any]          # (component, port) -> declaration
    bound_of: dict[str, dict]                  # component -> declaration name -> value
    discretes: list[Symbol] = field(default_factory=list)


_SYMBOL_KINDS = ("param", "state", "var", "port", "input", "output", "discrete")


def instantiate(net: Netlist) -> Instantiated:
    """SX symbols for the parameters, states, variables and port variables; structural
    parameters get their values. A composite's own ports are its parts' (no symbols)."""
    out = Instantiated(ca.SX.sym("time"), [], [], [], {}, {})
    structural_values = _structural_defaults(net)
    for spec in net.components.values():
        bound: dict[str, Any] = {}
        for key, d in spec.cls.declarations.items():
            full = f"{spec.name}.{key}"
            if d.kind == "param" and d.structural:
                value = spec.values.get(key, d.default)
                bound[key] = value.evaluate(structural_values) if isinstance(value, Expr) \
                    else value
            elif d.kind in ("port", "input", "output") and full in net.ports:
                continue                       # bound to the part's port below
            elif d.kind in _SYMBOL_KINDS:      # other kinds (parts, accounts) have none
                bound[key] = _symbols(out, spec.name, full, d)
                if d.kind in ("port", "input", "output"):
                    out.nodes[(spec.name, key)] = d
        out.bound_of[spec.name] = bound
    for spec in net.components.values():       # composites see their parts
        bound = out.bound_of[spec.name]
        for key, d in spec.cls.declarations.items():
            full = f"{spec.name}.{key}"
            if d.kind == "part":
                bound[key] = SimpleNamespace(**out.bound_of[full])
            elif d.kind in ("port", "input", "output") and full in net.ports:
                c, p = net.ports[full]
                bound[key] = out.bound_of[c][p]
    return out


def _symbols(out: Instantiated, owner: str, full: str, d):
    """The symbol(s) of one declaration, recorded in ``out``'s lists."""
    if d.kind == "port":
        pv = PortVars(d.domain)
        for v in d.domain.variables:
            s = ca.SX.sym(f"{full}.{v.name}")
            pv.symbols[v.name] = s
            out.unknowns.append(Symbol(s, f"{full}.{v.name}", v.nominal, v.nominal, v.unit,
                                       owner))
        return pv
    s = ca.SX.sym(full)
    if d.kind == "param":
        out.params.append(Symbol(s, full, unit=d.unit, owner=owner))
    elif d.kind == "state":
        out.states.append(Symbol(s, full, d.nominal, d.start, d.unit, owner))
    elif d.kind == "discrete":
        out.discretes.append(Symbol(s, full, 1.0, d.start, d.unit, owner))
    elif d.kind == "var":
        out.unknowns.append(Symbol(s, full, d.nominal, d.start, d.unit, owner))
    else:                                      # a signal input or output
        out.unknowns.append(Symbol(s, full, getattr(d, "nominal", 1.0), 0.0, d.unit, owner))
    return s


# -- stage 2: equations and connection sets -------------------------------------------------
@dataclass
class Assembled:
    """Every equation of the flat system (stage 2), before structural analysis."""
    residuals: list
    owners: list[str]                          # who wrote each residual
    states: list[Symbol]
    unknowns: list[Symbol]
    ode: list                                  # der() of each state, in order of states
    instances: dict[str, Component]
    n_sets: int
    events: list = field(default_factory=list)   # (component, When | Every)
    sets: list = field(default_factory=list)     # each connection set's (component, port)s
    units: dict = field(default_factory=dict)    # inferred signal units (signal_units.py)


def assemble(net: Netlist, inst: Instantiated) -> Assembled:
    """Components' equations, then the connection-set equations (across variables equal,
    through variables summing to zero; a signal input equals its one driving output)."""
    edges, edge_loc = _port_edges(net)
    connected = {n for e in edges for n in e}
    out = Assembled([], [], list(inst.states), list(inst.unknowns), [], {}, 0)
    written = _component_equations(net, inst, connected, out)
    problems = Problems()
    signals, locs = [], []
    for members in connected_sets(inst.nodes, edges):
        out.n_sets += 1
        members = sorted(members)
        out.sets.append(members)
        _connection_set(members, net, inst, edge_loc, out, problems)
        if all(inst.nodes[m].domain.causal for m in members):
            signals.append(sorted(members, key=lambda m: inst.nodes[m].kind != "output"))
            locs.append(_set_loc(members, net, edge_loc))
    out.units = infer(net, signals, locs, parameter_dims(net), problems)
    problems.raise_if_any()
    out.ode = _derivatives(net, out.states, written)
    _no_nan_constants(net, out)
    return out


def _no_nan_constants(net, out: Assembled) -> None:
    """A math-module function or float() of a CasADi symbol returns NaN without an error
    (math.sqrt(p) is nan), and the NaN then sits in the equations as a constant: name the
    component that wrote it, before a solver fails far from it."""
    def holds_nan(exprs) -> bool:
        v = ca.vertcat(*exprs)
        f = ca.Function("scan", [ca.vertcat(*ca.symvar(v))], [v])
        return any(f.instruction_id(k) == ca.OP_CONST and np.isnan(f.instruction_constant(k))
                   for k in range(f.n_instructions()))
    if not holds_nan(out.residuals + out.ode):
        return
    problems = Problems()
    for spec in net.components.values():
        mine = [r for r, o in zip(out.residuals, out.owners) if o == spec.name]
        mine += [d for d, st in zip(out.ode, out.states) if st.owner == spec.name]
        if mine and holds_nan(mine):
            bad = next(r for r in mine if holds_nan([r]))
            problems.add(f"an equation of '{spec.name}' ({spec.type}{defined_at(spec.cls)}) "
                         f"holds NaN: 0 = {str(bad)[:120]}", *_loc(spec), spec.name,
                         "a math-module function (math.sqrt, math.exp, ...) or float() of a "
                         "CasADi symbol gives NaN without an error; use casadi.sqrt, "
                         "casadi.exp, ... or sepp_net.smooth (docs/custom_components.md)")
    problems.raise_if_any()


def _raised_at(exc: Exception) -> str:
    """`` at FILE:LINE`` of the last Python line that raised in the component's code: not
    in CasADi, nor in the core (``self.a.pp`` raises in the port's ``__getattr__``; the
    culprit is the line of equations() that asked for it)."""
    import traceback
    core = Path(__file__).resolve().parent
    frames = [f for f in traceback.extract_tb(exc.__traceback__)
              if "casadi" not in Path(f.filename).parts]
    own = [f for f in frames if core not in Path(f.filename).resolve().parents
           or core / "components" in Path(f.filename).resolve().parents]   # installed library
    frames = own or frames
    return f" at {Path(frames[-1].filename).name}:{frames[-1].lineno}" if frames else ""


def _casadi_text(exc: Exception) -> str:
    """The message of an exception without CasADi's source-file prefix."""
    return str(exc).split(": ", 1)[-1] if ".cpp:" in str(exc) else str(exc)


def _code_hint(exc: Exception) -> str | None:
    """What a failed equations() most likely did wrong."""
    if "truth value" in str(exc):
        return ("parameters and variables are CasADi symbols: a Python 'if', 'and', 'or', "
                "min() or max() on them cannot be decided; use casadi.if_else(cond, a, b) or "
                "sepp_net.smooth (docs/custom_components.md)")
    return None


def _port_edges(net):
    """The connections as port pairs (a star from each connection's first end)."""
    edges = []
    edge_loc = {}
    for conn in net.connections:
        first = conn.ends[0]
        for other in conn.ends[1:]:
            edges.append((first, other))
            edge_loc[frozenset((first, other))] = conn.loc
        for end in conn.ends:
            edge_loc.setdefault(end, conn.loc)
    return edges, edge_loc


def _component_equations(net, inst, connected, out: Assembled) -> dict[str, Equations]:
    """Call every component's equations(); dropped states become unknowns."""
    problems = Problems()
    written: dict[str, Equations] = {}
    for spec in net.components.values():
        ports = {p for (c, p) in connected if c == spec.name}
        comp = spec.cls(spec.name, inst.bound_of[spec.name], inst.t, ports)
        try:
            eqs = comp.build()
        except NetlistError as exc:
            problems.items.extend(exc.problems)
            continue
        except Exception as exc:  # a component's own code failed: name it
            problems.add(f"{spec.type}.equations() failed{_raised_at(exc)}: "
                         f"{type(exc).__name__}: {_casadi_text(exc)}", *_loc(spec), spec.name,
                         _code_hint(exc))
            continue
        out.instances[spec.name] = comp
        written[spec.name] = eqs
        out.events.extend((spec.name, e) for e in eqs.events)
        for r in eqs.residuals:
            out.residuals.append(ca.SX(r))
            out.owners.append(spec.name)
        for s, value in eqs.dropped:       # a state that is a plain variable in this mode
            k = next((k for k, st in enumerate(out.states) if st.sym is s or
                      (st.owner == spec.name and str(st.sym) == str(s))), None)
            if k is None:
                problems.add(f"drop() of '{s}' which is not a State of this component",
                             *_loc(spec), spec.name)
                continue
            out.unknowns.append(out.states.pop(k))
            out.residuals.append(s - value)
            out.owners.append(spec.name)
    problems.raise_if_any()
    return written


def _set_loc(members, net, edge_loc) -> tuple:
    """(file, line) of a connection set: the first connection naming one of its ports."""
    loc = next((edge_loc[m] for m in members if m in edge_loc), None)
    return (loc.file, loc.line) if loc else (net.file, None)


def _connection_set(members, net, inst, edge_loc, out: Assembled, problems) -> None:
    decls = [inst.nodes[m] for m in members]
    names = [f"{c}.{p}" for c, p in members]
    file, line = _set_loc(members, net, edge_loc)
    doms = {d.domain.name for d in decls}
    if len(doms) > 1:
        kinds = ", ".join(f"{n} ({d.domain.name})" for n, d in zip(names, decls))
        problems.add(f"ports of different domains are connected: {kinds}", file, line,
                     hint=f"connect ports of one domain only; between {' and '.join(sorted(doms))}"
                     " goes a component with a port of each")
        return
    if decls[0].domain.causal:        # units: signal_units.infer, after every set
        _signal_set(members, decls, names, inst.bound_of, net, out.residuals, out.owners,
                    problems, file, line)
        return
    if len(members) == 1:
        (c, p), d = members[0], decls[0]
        if d.required:
            spec = net.components[c]
            problems.add(f"required port '{c}.{p}' ({d.domain.name}) is not connected",
                         *_loc(spec), f"{c}.{p}",
                         d.doc or "connect it; only optional ports may be left open")
            return
    storages = [n for n, d in zip(names, decls) if d.storage]
    if len(storages) > 1:
        types = [f"'{n}' ({net.components[n.rsplit('.', 1)[0]].type})" for n in storages]
        problems.add(f"two storages in one connection set: {' and '.join(types)} both set "
                     f"the node's {'/'.join(v.name for v in decls[0].domain.across)}",
                     file, line, hint=storage_hint(decls[0].domain))
        return
    pvs = [inst.bound_of[c][p] for c, p in members]
    where = f"node {' '.join(names)}"
    for v in decls[0].domain.across:
        for pv in pvs[1:]:
            out.residuals.append(pv.symbols[v.name] - pvs[0].symbols[v.name])
            out.owners.append(where)
    for v in decls[0].domain.through:
        out.residuals.append(ca.sum1(ca.vertcat(*[pv.symbols[v.name] for pv in pvs])))
        out.owners.append(where)


def _derivatives(net, states, written) -> list:
    """The der() expression of each state; every state needs exactly one."""
    problems = Problems()
    state_index = {str(s.sym): i for i, s in enumerate(states)}
    ode = [None] * len(states)
    for name, eqs in written.items():
        for s, expr in eqs.derivatives:
            key = str(s) if isinstance(s, ca.SX) and s.is_symbolic() else None
            if key not in state_index:
                problems.add(f"der() of '{s}' which is not a State of this component",
                             *_loc(net.components[name]), name)
                continue
            i = state_index[key]
            if ode[i] is not None:
                problems.add(f"der({key}) is given twice", *_loc(net.components[name]), name)
            ode[i] = ca.SX(expr)
    for i, s in enumerate(states):
        if ode[i] is None:
            problems.add(f"state '{s.name}' has no der() equation",
                         *_loc(net.components[s.owner]), s.owner)
    problems.raise_if_any()
    return ode


# -- stage 3: matching, block ordering, tearing ---------------------------------------------
@dataclass
class Causalized:
    """Which variable each equation solves (stage 3)."""
    explicit: list          # (unknown index, expression): substituted away
    tears: list             # (unknown index, residual index): algebraic states z, alg


def causalize(net: Netlist, system: Assembled) -> Causalized:
    problems = Problems()
    order, tears = _causalize(system, net, problems)
    problems.raise_if_any()
    return Causalized(order, tears)


# -- stage 4: the DAE -------------------------------------------------------------------------
def compile_netlist(net: Netlist) -> DAE:
    """Compile a :class:`Netlist`; raises :class:`NetlistError` for structural mistakes."""
    problems = Problems()
    check_bindings(net, parameter_dims(net), problems)     # netlists built in Python too
    problems.raise_if_any()
    net, notes = node_rule(net)
    inst = instantiate(net)
    system = assemble(net, inst)
    dae = build_dae(net, inst, system, causalize(net, system))
    dae.netlist, dae.node_notes = net, notes
    return dae


def build_dae(net: Netlist, inst: Instantiated, system: Assembled, causal: Causalized) -> DAE:
    """Substitute the explicit assignments away and collect the DAE (stage 4)."""
    unknowns, states = system.unknowns, system.states
    solved_vars = [unknowns[j].sym for j, _ in causal.explicit]
    solved_defs = [expr for _, expr in causal.explicit]
    z_syms = [unknowns[j].sym for j, _ in causal.tears]
    alg = [system.residuals[i] for _, i in causal.tears]
    ex = [_vec(system.ode), _vec(alg), _vec([u.sym for u in unknowns])]
    ex += _event_expressions(system.events)          # nothing without events
    if solved_vars:
        _, ex = ca.substitute_inplace(solved_vars, solved_defs, ex, False)
    ex = ca.cse(ex)          # merge equal subexpressions built separately by the components
    ode_v, alg_v, var_v = ex[:3]
    x0 = _start_values(net, states, inst.params)
    var_names = [s.name for s in states] + [u.name for u in unknowns]
    var_units = {s.name: s.unit for s in states}
    var_units.update({u.name: u.unit for u in unknowns})
    aliases = _outputs(net, set(var_names) | {d.name for d in inst.discretes},
                       _variable_docs(system.instances))
    bindings = build_bindings(net, [s.name for s in inst.params])
    dae = DAE(t=inst.t, x=_vec([s.sym for s in states]), z=_vec(z_syms),
              p=_vec([s.sym for s in inst.params]), ode=ode_v, alg=alg_v, states=states,
              algebraics=[unknowns[j] for j, _ in causal.tears], params=inst.params,
              x0=_vec(x0), var_names=var_names,
              var_exprs=ca.vertcat(*[s.sym for s in states], var_v), var_units=var_units,
              alg_owners=[system.owners[i] for _, i in causal.tears],
              instances=system.instances, aliases=aliases, q=bindings.q,
              netlist_params=_netlist_symbols(net, bindings), p_of_q=bindings.p_of_q,
              bindings=bindings)
    if inst.discretes or system.events:
        _add_discretes(dae, net, inst, system.events, ex[3:])
    dae.var_units = {n: _shown(u, system.units.get(n)) for n, u in dae.var_units.items()}
    dae.param_units = {s.name: _shown(s.unit, system.units.get(s.name)) for s in inst.params}
    dae.counts = {"components": len(net.components), "connection sets": system.n_sets,
                  "states": len(states), "algebraic variables": len(causal.tears),
                  "equations": len(system.residuals) + len(states),
                  "eliminated variables": len(causal.explicit)}
    return dae


def _shown(declared: str, inferred: str | None) -> str:
    """The unit of a variable: as declared, or as inferred where it is declared ``*`` (a
    generic block's) or says nothing (``1``); ``1`` where nothing decided it."""
    if declared != ANY and declared not in LENIENT:
        return declared
    return inferred or "1"


def _event_expressions(events) -> list:
    """Every expression of the event clauses, one vector per clause (substituted with
    the DAE): When -> [condition, values...], Every -> [period, start, values...]."""
    out = []
    for _, e in events:
        head = [e.condition] if isinstance(e, When) else [e.period, e.start]
        out.append(_vec([ca.SX(v) for v in head + [v for _, v in e.updates]]))
    return out


def _add_discretes(dae: DAE, net, inst: Instantiated, events, exprs) -> None:
    """The discrete states become the last entries of p (the compiled functions keep their
    shape), named variables that can be recorded; the clauses get their substituted
    expressions and the indices of the discrete states they set."""
    problems = Problems()
    index = {str(d.sym): k for k, d in enumerate(inst.discretes)}
    clauses = []
    for (owner, e), vec in zip(events, exprs):
        targets = [index.get(str(s)) for s, _ in e.updates]
        if None in targets:
            problems.add(f"an event of '{owner}' sets something that is not a Discrete of "
                         "it", *_loc(net.components[owner]), owner,
                         "declare it with Discrete(...) and update only discrete states")
            continue
        head = 1 if isinstance(e, When) else 2
        values = [vec[head + k] for k in range(len(targets))]
        if isinstance(e, When):
            clauses.append((owner, When(vec[0], list(zip(targets, values)), e.direction,
                                        e.name)))
        else:
            clauses.append((owner, Every(vec[0], vec[1], list(zip(targets, values)), e.name)))
    dae.d0 = _vec(_start_values(net, inst.discretes, inst.params))
    problems.raise_if_any()
    d = [s.sym for s in inst.discretes]
    dae.discretes, dae.events = list(inst.discretes), clauses
    dae.p = ca.vertcat(dae.p, *d)
    dae.var_names = dae.var_names + [s.name for s in inst.discretes]
    dae.var_exprs = ca.vertcat(dae.var_exprs, *d)
    dae.var_units.update({s.name: s.unit for s in inst.discretes})


def _vec(items):
    return ca.vertcat(*items) if items else ca.SX(0, 1)


def _start_values(net, states, params) -> list:
    """x0 of each state: a number or the symbol of the parameter its start names."""
    problems = Problems()
    x0 = []
    pindex = {s.name: s.sym for s in params}
    for s in states:
        if isinstance(s.start, str):
            key = f"{s.owner}.{s.start}"
            if key not in pindex:
                problems.add(f"state '{s.name}' starts at unknown parameter '{s.start}'",
                             *_loc(net.components[s.owner]), s.owner)
                continue
            x0.append(pindex[key])
        else:
            x0.append(ca.SX(float(s.start)))
    problems.raise_if_any()
    return x0


def _variable_docs(instances: dict[str, Component]) -> dict[str, str]:
    """``component.variable``: doc of every documented state and variable, and
    ``component.port.variable``: its domain's word for it (``cyl.A.p``: pressure), for
    hints."""
    docs = {}
    for name, comp in instances.items():
        for k, d in type(comp).declarations.items():
            if d.kind in ("state", "var") and d.doc:
                docs[f"{name}.{k}"] = d.doc
            elif d.kind == "port":
                docs.update({f"{name}.{k}.{v.name}": v.doc for v in d.domain.variables
                             if v.doc})
    return docs


def _outputs(net, known: set[str], docs: dict[str, str]) -> dict[str, str]:
    """Output aliases resolved to variable names; every output and record name checked."""
    problems = Problems()
    aliases = {}
    for alias, (target, loc) in net.outputs.items():
        seen = {alias}
        while target in net.outputs and target not in seen:   # an alias of an alias
            seen.add(target)
            target = net.outputs[target][0]
        if target not in known:
            close = nearest(target, known, docs)
            problems.add(f"output '{alias}' refers to unknown variable '{target}'", loc.file,
                         loc.line, hint=f"did you mean '{close}'?" if close else
                         "use component.variable or component.port.variable")
        aliases[alias] = target
    for k, name in enumerate(net.record or []):
        if name not in known and name not in net.outputs:
            close = nearest(name, known, docs)
            line = net.record_lines[k] if k < len(net.record_lines) else None
            problems.add(f"record names unknown variable '{name}'", net.file, line,
                         hint=f"did you mean '{close}'?" if close else
                         "use component.variable or component.port.variable")
    problems.raise_if_any()
    return aliases


def _netlist_symbols(net, bindings) -> list[Symbol]:
    """One Symbol per netlist parameter: its name as users write it, its default value."""
    q0, _ = bindings.function(*[[0.0] * len(bindings.net_names)] * 2,
                              *[[0.0] * len(bindings.comp_names)] * 2)
    q0 = np.array(q0).ravel()
    out = []
    for k, name in enumerate(bindings.net_names):
        p = net.parameters[name]
        unit = si_unit_of(p.dim) if p.dim is not None else ANY
        out.append(Symbol(bindings.q[k], display_name(name), start=float(q0[k]), unit=unit,
                          owner=""))
    return out


def _signal_set(members, decls, names, bound_of, net, residuals, owners, problems, file, line):
    outs = [(m, n) for m, d, n in zip(members, decls, names) if d.kind == "output"]
    ins = [(m, d, n) for m, d, n in zip(members, decls, names) if d.kind == "input"]
    if len(outs) > 1:
        problems.add(f"signal node driven by {len(outs)} outputs: "
                     f"{', '.join(n for _, n in outs)}", file, line,
                     hint="a signal has exactly one source; add a summing block to combine them")
        return
    if not outs:
        for (c, p), d, n in ins:
            spec = net.components[c]
            if len(members) == 1 and d.default is not REQUIRED:
                default = d.default
                value = (bound_of[c][default] if isinstance(default, str) else float(default))
                residuals.append(bound_of[c][p] - value)
                owners.append(n)
            else:
                problems.add(f"signal input '{n}' is driven by no output", spec.loc.file,
                             spec.loc.line if len(members) == 1 else line, n,
                             "connect it to an output (e.g. a constant source's)")
        return
    (oc, op), _ = outs[0]
    for (c, p), _, n in ins:
        residuals.append(bound_of[c][p] - bound_of[oc][op])
        owners.append(n)


def _structural_defaults(net: Netlist) -> dict[str, float]:
    """Netlist parameter values at their defaults (for structural parameters)."""
    try:
        return resolve_netlist_params(net, {})
    except NetlistError:
        return {}


def _causalize(system: Assembled, net, problems):
    """Match, order and tear. Returns (explicit [(var index, expr)], tears [(var, eq)])."""
    residuals, unknowns = system.residuals, system.unknowns
    n_eq, n_var = len(residuals), len(unknowns)
    if n_eq == n_var == 0:
        return [], []
    deps, explicit_coef, edges = _incidence(residuals, unknowns)
    var_of = _full_matching(edges, n_eq, n_var) if n_eq == n_var else None
    if var_of is None:
        _report_singular(edges, system, net, problems)
        return [], []
    return _blocks_and_tears(residuals, unknowns, deps, explicit_coef, var_of)


def _incidence(residuals, unknowns):
    """Which unknowns each residual uses (deps), the constant nonzero coefficients
    (explicit_coef[(eq, var)]: solvable by substitution) and the weighted edges
    (rows, cols, weights) preferring those for the matching."""
    index = {u.name: j for j, u in enumerate(unknowns)}
    deps: list[list[int]] = []
    for r in residuals:
        deps.append(sorted({index[str(s)] for s in ca.symvar(r) if str(s) in index}))
    explicit_coef: dict[tuple[int, int], float] = {}
    rows, cols, weights = [], [], []
    for i, r in enumerate(residuals):
        if not deps[i]:
            continue
        # one Jacobian row per equation (not one call per variable)
        jac = ca.jacobian(r, ca.vertcat(*[unknowns[j].sym for j in deps[i]]))
        for k, j in enumerate(deps[i]):
            d = jac[0, k]
            w = 10.0
            if d.is_constant():
                c = float(ca.evalf(d))
                if c != 0.0:
                    explicit_coef[(i, j)] = c
                    w = 1.0
            rows.append(i); cols.append(j); weights.append(w)
    return deps, explicit_coef, (rows, cols, weights)


def _full_matching(edges, n_eq, n_var) -> dict[int, int] | None:
    """Equation -> variable of a minimum-weight full matching, or None if there is none.

    Sparse and deterministic (networkx's dense matching iterates over sets of tuple nodes
    whose order changes with PYTHONHASHSEED, and allocates n_eq x n_var); in pure Python
    (sepp_net/matching.py), as importing scipy.sparse for it costs more than the compile."""
    rows, cols, weights = edges
    return min_weight_full_matching(rows, cols, weights, n_eq, n_var)


def _report_singular(edges, system: Assembled, net, problems) -> None:
    """No full matching. A component whose equations its connections cannot balance is
    the culprit (sepp_net/balance.py); else a maximum matching says which variables and
    equations are left over."""
    residuals, owners, unknowns = system.residuals, system.owners, system.unknowns
    n_eq, n_var = len(residuals), len(unknowns)
    whole = f"the system is structurally singular ({n_eq} equations, {n_var} unknowns)"
    culprits = imbalances(net, residuals, owners, unknowns, system.sets)
    for imb in culprits:
        problems.add(f"{whole}: {imb.message()}", *_loc(net.components[imb.name]),
                     imb.name, hint=BALANCE_HINT)
    if culprits:
        return
    import networkx as nx      # only to explain a failed compile
    rows, cols, _ = edges
    graph = nx.Graph()
    eq_nodes = [("e", i) for i in range(n_eq)]
    graph.add_nodes_from(eq_nodes, bipartite=0)
    graph.add_nodes_from([("v", j) for j in range(n_var)], bipartite=1)
    graph.add_edges_from((("e", i), ("v", j)) for i, j in zip(rows, cols))
    mm = nx.bipartite.hopcroft_karp_matching(graph, eq_nodes)
    bad_eq = [i for i in range(n_eq) if ("e", i) not in mm]
    bad_var = [j for j in range(n_var) if ("v", j) not in mm]
    detail = []
    if bad_var:
        detail.append("variables no equation determines: "
                      + ", ".join(unknowns[j].name for j in bad_var[:8]))
    if bad_eq:
        detail.append("equations with nothing left to determine (from "
                      + ", ".join(sorted({owners[i] for i in bad_eq})[:8]) + ")")
    owner = unknowns[bad_var[0]].owner if bad_var else owners[bad_eq[0]].split()[-1]
    owner = owner.rsplit(".", 1)[0] if owner not in net.components else owner
    spec = net.components.get(owner)
    problems.add(f"{whole}: " + "; ".join(detail), spec.loc.file if spec else net.file,
                 spec.loc.line if spec else None, owner if spec else None,
                 hint="check for a missing connection, a port that should be connected, "
                      "or two components that both fix the same quantity")


def _blocks_and_tears(residuals, unknowns, deps, explicit_coef, var_of):
    """Block-lower-triangular order (strongly connected components) and, inside each
    algebraic loop, tearing until the rest is explicit."""
    eq_of = {j: i for i, j in var_of.items()}
    succ: list[dict[int, None]] = [{} for _ in residuals]   # equation -> equations using it
    for i in range(len(residuals)):
        for j in deps[i]:
            k = eq_of[j]
            if k != i:
                succ[k].setdefault(i, None)
    blocks, block_succ = condensation(succ)
    explicit: list[tuple[int, Any]] = []
    tears: list[tuple[int, int]] = []

    def solve(i):
        j = var_of[i]
        c = explicit_coef[(i, j)]
        return j, -ca.substitute(residuals[i], unknowns[j].sym, ca.SX(0.0)) / c

    for c in topological_order(block_succ):
        block = blocks[c]
        if len(block) == 1:
            (i,) = block
            if (i, var_of[i]) in explicit_coef:
                explicit.append(solve(i))
            else:
                tears.append((var_of[i], i))
            continue
        torn = {i for i in block if (i, var_of[i]) not in explicit_coef}
        while True:
            sub = sorted(i for i in block if i not in torn)
            loops = [s for s in strongly_connected(succ, sub) if len(s) > 1]
            if not loops:
                break
            degree = _degrees(succ, sub)
            for s in loops:
                torn.add(max(s, key=lambda i: (degree[i], -i)))
        for i in topological_order(succ, sub):
            explicit.append(solve(i))
        tears.extend((var_of[i], i) for i in sorted(torn))
    return explicit, tears


def _degrees(succ, nodes) -> dict[int, int]:
    """In- plus out-degree of each node in the subgraph induced on ``nodes``."""
    inside = set(nodes)
    degree = dict.fromkeys(nodes, 0)
    for v in nodes:
        for w in succ[v]:
            if w in inside:
                degree[v] += 1
                degree[w] += 1
    return degree
