"""The node rule: capacities and resistances alternate (Amesim's sketch rule), applied to a
netlist before it is compiled (docs/netlist_format.md, Nodes; docs/physics.md, Nodes).

The rule reads only declarations, so it knows no physical domain:

* a port declared ``storage=True`` sets its node's across variables from its component's
  states (a volume, a chamber, a source);
* a port declared ``capacity=NAME`` is a restriction whose fitting brings that Param's
  capacity (a port volume) to its node; a storage port's ``capacity`` names the
  storage's own (dead) volume;
* a port declared ``probe=True`` draws no flow (a sensor, a pilot port).

Two rules follow:

1. **A node without storage joined only by restrictions** (probes aside) gets a storage:
   the component type the library declares the node storage of that domain
   (:func:`~sepp_net.component.node_storage`), connected through its first storage port,
   whose ``capacity`` Param is the sum of the ports' capacities. Its
   other parameters (initial state, heat exchange) keep the library's defaults. The
   netlist's ``nodes: {algebraic: all}`` (or a list of one port per node) keeps such
   nodes algebraic; each then gets a warning, for all its flows can vanish together.
2. **Two storages in one node** merge where all but one are *absorbable* (a component
   whose every port is a storage port naming the same capacity, e.g. a rigid volume):
   they are removed, their connections join the remaining storage's port and their
   capacities add to its capacity Param (one well-mixed volume). Names of an absorbed
   component in ``outputs:``/``record:`` that are its port variables or its across
   variables (``tank.p``) are read at the storage's port (``cyl.A.p``).

:func:`apply` returns the netlist to compile (a copy, when anything changed: the
user's netlist is never edited) and the :class:`Note` of every node it decided.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, replace

from .component import node_storage
from .errors import Problems
from .graphs import connected_sets
from .netlist import Expr
from .netlist.model import Connection, Loc, PartRef
from .units import display_unit

# capacities are shown in the unit a user writes them in (a port volume of 2e-06 m^3 is 2 cm³)
_SHOWN = {"m^3": (1e6, "cm³"), "kg": (1e3, "g")}


@dataclass
class Note:
    """What the rule did (or warns about) at one node, for ``check``."""
    kind: str                  # "volume": storage added; "merge": storages merged;
    text: str                  # "algebraic": kept algebraic by choice (a warning)
    file: str | None = None
    line: int | None = None
    component: str = ""        # the node storage added ("volume")

    def __str__(self):
        where = f"{self.file}:{self.line}: " if self.file and self.line else ""
        return where + self.text + (" [warning]" if self.kind == "algebraic" else " [note]")


def apply(net) -> tuple[object, list[Note]]:
    """(the netlist to compile, the notes): storages merged, node storages added."""
    notes: list[Note] = []
    work = _Work(net)
    while _merge_one(work, notes):
        pass
    _add_node_storages(work, notes)
    return work.result(), notes


class _Work:
    """A copy-on-write view of a netlist: copied the first time the rule changes it."""

    def __init__(self, net):
        self.net, self.copied = net, False

    def edit(self):
        if not self.copied:
            new = copy.copy(self.net)
            new.source = None            # the compiled view: edited in memory, never written
            new.compiled_from = self.net  # the user's netlist, as loaded
            new.top_level = dict(self.net.top_level)
            new.components = dict(self.net.components)
            new.connections = list(self.net.connections)
            new.outputs = dict(self.net.outputs)
            new.record = list(self.net.record) if self.net.record is not None else None
            new.plot = [list(panel) for panel in self.net.plot]
            self.net, self.copied = new, True
        return self.net

    def result(self):
        return self.net


# -- connection sets ------------------------------------------------------------------------
def _sets(net):
    """[(members sorted, (file, line) of its first connection)] of every acausal set."""
    edges, loc = [], {}
    for conn in net.connections:
        for end in conn.ends:
            loc.setdefault(end, conn.loc)
        edges.extend((conn.ends[0], other) for other in conn.ends[1:])
    out = []
    for members in connected_sets([], edges):
        members = sorted(members)
        decls = [_decl(net, m) for m in members]
        if any(d is None or d.kind != "port" or d.domain.causal for d in decls):
            continue
        first = loc[members[0]]
        out.append((members, (first.file, first.line)))
    return out


def _decl(net, port):
    spec = net.components.get(port[0])
    return spec.cls.declarations.get(port[1]) if spec is not None else None


def _label(members) -> str:
    return "–".join(f"{c}.{p}" for c, p in members)


# -- capacities -----------------------------------------------------------------------------
def _value(net, comp: str, key: str):
    """The value of parameter ``key`` of ``comp``: a float, or an Expr (netlist
    parameters), following a part's binding to its parent's parameter."""
    spec = net.components[comp]
    value = spec.values.get(key, spec.cls.declarations[key].default)
    if isinstance(value, PartRef):
        parent, pkey = value.target.rsplit(".", 1)
        return _value(net, parent, pkey)
    return value if isinstance(value, Expr) else float(value)


def _total(values):
    """Sum of floats and Exprs: a float, or an Expr of the netlist parameters."""
    if all(isinstance(v, float) for v in values):
        return float(sum(values))
    return Expr(" + ".join(f"({v.text})" if isinstance(v, Expr) else repr(v) for v in values))


def _shown(value, unit: str) -> str:
    if isinstance(value, Expr):
        return f"{value.text} [{unit}]"
    factor, label = _SHOWN.get(unit) or display_unit(unit)
    return f"{value * factor:.3g} {label}".rstrip()


# -- rule 2: storages merge -----------------------------------------------------------------
def _absorbable(net, comp: str) -> str | None:
    """The capacity Param of a component every port of which is a storage port naming
    it (a rigid volume), else None. Parts of a composite are never absorbed."""
    parent = comp.rpartition(".")[0]
    if parent in net.components and net.components[parent].cls.of_kind("part"):
        return None
    ports = [d for d in net.components[comp].cls.declarations.values()
             if d.kind in ("port", "input", "output")]
    caps = {d.capacity if d.kind == "port" and d.storage else None for d in ports}
    return caps.pop() if len(caps) == 1 and None not in caps else None


def _merge_one(work: _Work, notes: list[Note]) -> bool:
    """Merge the storages of the first node that has several and can merge; True if so."""
    net = work.net
    for members, (file, line) in _sets(net):
        storages = [m for m in members if _decl(net, m).storage]
        if len(storages) < 2:
            continue
        kept = [m for m in storages if _absorbable(net, m[0]) is None]
        if len(kept) > 1 or len({c for c, _ in storages}) < len(storages):
            continue                         # two chambers, or a volume's a and b: an error
        primary = kept[0] if kept else storages[0]
        cap = _decl(net, primary).capacity
        if cap is None:
            continue                         # a source: nothing to add a volume to
        absorbed = [c for c, _ in storages if c != primary[0]]
        _absorb(work, primary, cap, absorbed, members, notes, file, line)
        return True
    return False


def _absorb(work: _Work, primary, cap: str, absorbed: list[str], members, notes, file, line):
    net = work.edit()
    pc, pp = primary
    spec = net.components[pc]
    parts = [_value(net, pc, cap)] + [_value(net, c, _absorbable(net, c)) for c in absorbed]
    unit = spec.cls.declarations[cap].unit
    net.components[pc] = replace(spec, values={**spec.values, cap: _total(parts)})
    types = ", ".join(f"{c} ({net.components[c].type})" for c in absorbed)
    gone = set(absorbed)
    net.connections = [Connection(ends, conn.loc) for conn in net.connections
                       if len(ends := _dedup([primary if e[0] in gone else e
                                              for e in conn.ends])) > 1]
    for c in absorbed:
        _rename(net, c, primary)
        del net.components[c]
    shown = " + ".join(_shown(v, unit) for v in parts)
    notes.append(Note("merge", f"node {_label(members)}: two storages; {types} merged into "
                      f"{pc}.{pp}: one well-mixed volume, {pc}.{cap} = {shown} (the merged "
                      f"volume keeps {pc}'s initial state and heat exchange)", file, line))


def _dedup(ends):
    out = []
    for e in ends:
        if e not in out:
            out.append(e)
    return out


def _rename(net, comp: str, primary) -> None:
    """Outputs, record and plot names of an absorbed component read at the storage's port:
    ``tank.a.p`` and ``tank.p`` (an across variable) become ``cyl.A.p``."""
    cls = net.components[comp].cls
    domain = next(d.domain for d in cls.declarations.values() if d.kind == "port")
    ports = {k for k, d in cls.declarations.items() if d.kind == "port"}
    across = {v.name for v in domain.across}
    target = f"{primary[0]}.{primary[1]}"

    def moved(name: str) -> str:
        if not name.startswith(comp + "."):
            return name
        rest = name[len(comp) + 1:]
        port, _, var = rest.partition(".")
        if port in ports and var:
            return f"{target}.{var}"
        return f"{target}.{rest}" if rest in across else name
    net.outputs = {a: (moved(t), loc) for a, (t, loc) in net.outputs.items()}
    if net.record is not None:
        net.record = [moved(n) for n in net.record]
    net.plot = [[moved(n) for n in panel] for panel in net.plot]


# -- rule 1: node storages ------------------------------------------------------------------
def _add_node_storages(work: _Work, notes: list[Note]) -> None:
    net = work.net
    keep = getattr(net, "algebraic_nodes", None)
    named = set(keep) if isinstance(keep, (set, list, tuple)) else set()
    used = set()
    kinds: dict = {}                       # domain -> its node storage type (or None)
    for members, (file, line) in _sets(net):
        decls = [_decl(net, m) for m in members]
        flows = [(m, d) for m, d in zip(members, decls) if not d.probe]
        if (len(members) < 2 or not flows or any(d.storage for d in decls)
                or any(d.capacity is None for _, d in flows)):
            continue
        domain = decls[0].domain.name
        cls = kinds[domain] if domain in kinds else kinds.setdefault(domain,
                                                                     node_storage(domain))
        if cls is None:
            continue
        total = _total([_value(net, c, d.capacity) for (c, _), d in flows])
        chosen = keep is True or bool(named & set(members))
        used |= named & set(members)
        if chosen or total == 0.0:
            notes.append(_kept_algebraic(members, flows, "nodes: algebraic" if chosen else
                                         "its port volumes are 0", file, line))
        else:
            notes.append(_add_storage(work, cls, members, flows, total, file, line))
    _no_unused_names(net, named - used)


def _kept_algebraic(members, flows, why: str, file, line) -> Note:
    ports = ", ".join(f"{c}.{p}" for (c, p), _ in flows)
    return Note("algebraic", f"node {_label(members)}: no storage, kept algebraic ({why}); "
                f"every flow at it ({ports}) can vanish together (all are restrictions), and "
                "then only leakage fixes its across variables: the solver may fail there",
                file, line)


def _add_storage(work: _Work, cls, members, flows, total, file, line) -> Note:
    """Add the node storage ``cls`` of capacity ``total`` at the node ``members``."""
    port, cap = next((k, d.capacity) for k, d in cls.declarations.items()
                     if d.kind == "port" and d.storage)
    name = _free_name(work.net, "node_" + "_".join(members[0]).replace(".", "_"))
    net = work.edit()
    spec = net.add(name, cls.type_name, _loc=Loc(file, line),
                   **{cap: total if isinstance(total, float) else total.text})
    spec.bare.discard(cap)         # the rule's sum, not a bare number a user wrote
    net.connections.append(Connection([(name, port), members[0]], Loc(file, line)))
    ports = ", ".join(f"{c}.{p} {d.capacity}" for (c, p), d in flows)
    return Note("volume", f"node {_label(members)}: no storage; a "
                f"{_shown(total, cls.declarations[cap].unit)} port volume is added as "
                f"'{name}' ({cls.type_name}; ports: {ports})", file, line, name)


def _no_unused_names(net, unused) -> None:
    """``nodes: algebraic`` names only nodes the rule would give a storage."""
    problems = Problems()
    for c, p in sorted(unused):
        problems.add(f"nodes: algebraic names '{c}.{p}', whose node has a storage or is "
                     "not joined only by restrictions: there is no port volume to leave out",
                     net.file, getattr(net, "nodes_line", None), f"{c}.{p}",
                     "name one port of a node that check reports as getting a port volume")
    problems.raise_if_any()


def _free_name(net, base: str) -> str:
    name, k = base, 1
    while name in net.components:
        k += 1
        name = f"{base}_{k}"
    return name

