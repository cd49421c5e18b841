"""Which component is short of equations, or has too many: the per-component count a
Modelica tool makes ("component X has N equations for M unknowns") when a system is
structurally singular (docs/design_notes.md §API and messages).

A component's unknowns are its ``Var``\\ s, its signal inputs and outputs, the variables of
its ports and its dropped states (a state has its ``der()``, not a residual). Its
connections determine some of them, and ``equations()`` must determine the rest, one
equation each:

* a signal input is its driving output (the connection gives 1);
* a storage port sets its node's across variables from the component's states, so the
  connection set gives the through variables (their sum); so does an open port (its
  through variables are zero), where the component must set the across ones;
* a port in a node with a storage gets the node's across variables from that storage,
  so the connection gives the across variables and the component sets the through ones;
* a port in a node without a storage: in a domain with as many across as through
  variables the same count; in one with more (x and v, one force) one port of the node
  sets its across variables (a linkage passing them on), so the count is only bounded.

Only read when the matching has failed (:func:`imbalances`), so a count never rejects a
system that compiles.
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca


BALANCE_HINT = ("equations() needs one equation for each of its unknowns the connections "
                "do not give: each Var, signal output and dropped state, and the port "
                "variables its node does not set (docs/custom_components.md)")


@dataclass
class Imbalance:
    """One component whose equation count is outside what its connections allow."""
    name: str
    type: str
    cls: type
    equations: int
    unknowns: int
    need: tuple[int, int]                 # the fewest and the most equations it may write
    undetermined: list[str] = field(default_factory=list)   # its unknowns nothing sets
    spare: list[str] = field(default_factory=list)          # equations with nothing to set

    @property
    def missing(self) -> int:
        """Equations short (> 0) or in excess (< 0)."""
        lo, hi = self.need
        return lo - self.equations if self.equations < lo else hi - self.equations

    def message(self) -> str:
        lo, hi = self.need
        need = f"{lo}" if lo == hi else f"{lo} to {hi}"
        n = abs(self.missing)
        what = (f"{n} equation{'s' * (n > 1)} missing" if self.missing > 0 else
                f"{n} equation{'s' * (n > 1)} too many")
        text = (f"component '{self.name}' ({self.type}{defined_at(self.cls)}) has "
                f"{self.equations} equation{'s' * (self.equations != 1)} for "
                f"{self.unknowns} unknowns, of which its connections give "
                f"{self.unknowns - hi}{'' if lo == hi else f' to {self.unknowns - lo}'}: "
                f"it needs {need} ({what})")
        if self.undetermined:
            text += "; nothing determines " + ", ".join(self.undetermined[:8])
        if self.spare:
            text += "; nothing is left to determine for 0 = " + self.spare[0]
        return text


def defined_at(cls) -> str:
    """``, FILE:LINE`` of a component's class, when Python knows it."""
    try:
        lines = inspect.getsourcelines(cls)
        return f", {Path(inspect.getsourcefile(cls)).name}:{lines[1]}"
    except (OSError, TypeError):
        return ""


def imbalances(net, residuals, owners, unknowns, sets) -> list[Imbalance]:
    """The components of ``net`` whose equation count their connections do not allow.

    ``residuals``/``owners`` are the flat equations and who wrote each, ``unknowns`` the
    flat unknowns (``Symbol`` with ``owner``), ``sets`` the connection sets (lists of
    ``(component, port)``), as the compiler's assembly stage builds them."""
    set_of = {m: members for members in sets for m in members}
    out = []
    for spec in net.components.values():
        eqs = [i for i, o in enumerate(owners) if o == spec.name]
        own = [u for u in unknowns if u.owner == spec.name]
        lo, hi, given = _given(net, spec, set_of)
        need = (len(own) - hi, len(own) - lo)
        if need[0] <= len(eqs) <= need[1]:
            continue
        imb = Imbalance(spec.name, spec.type, spec.cls, len(eqs), len(own), need)
        if lo == hi:
            _name_the_variables(imb, [residuals[i] for i in eqs],
                                [u for u in own if u.name not in given])
        out.append(imb)
    return out


def _given(net, spec, set_of):
    """(fewest, most, names) of the component's unknowns its connections determine; the
    names only where the count is exact."""
    lo = hi = 0
    given: set[str] = set()
    for key, d in spec.cls.declarations.items():
        full = f"{spec.name}.{key}"
        if full in net.ports:                    # a composite's port is its part's
            continue
        if d.kind == "input":
            lo, hi = lo + 1, hi + 1
            given.add(full)
        elif d.kind == "port":
            dom = d.domain
            vars_ = _port_given(net, d, (spec.name, key), set_of.get((spec.name, key), []))
            if vars_ is None:
                lo += min(len(dom.across), len(dom.through))
                hi += max(len(dom.across), len(dom.through))
                continue
            lo, hi = lo + len(vars_), hi + len(vars_)
            given.update(f"{full}.{v.name}" for v in vars_)
    return lo, hi, given


def _port_given(net, d, port, members):
    """The variables of ``port`` (a declaration ``d``) its connection set gives; None
    when only their number is bounded."""
    dom = d.domain
    if d.storage or len(members) <= 1:
        return dom.through
    if len(dom.across) == len(dom.through) or any(
            net.components[c].cls.declarations[p].storage for c, p in members if (c, p) != port):
        return dom.across
    return None


def _name_the_variables(imb: Imbalance, eqs, candidates) -> None:
    """A maximum matching of the component's equations to the unknowns it must set: the
    unknowns left over are undetermined, the equations left over spare."""
    import networkx as nx      # only to explain a failed compile
    index = {u.name: k for k, u in enumerate(candidates)}
    graph = nx.Graph()
    graph.add_nodes_from(("e", i) for i in range(len(eqs)))
    graph.add_nodes_from(("v", k) for k in range(len(candidates)))
    for i, r in enumerate(eqs):
        graph.add_edges_from((("e", i), ("v", index[str(s)])) for s in ca.symvar(r)
                             if str(s) in index)
    matched = nx.bipartite.hopcroft_karp_matching(graph, [("e", i) for i in range(len(eqs))])
    imb.undetermined = [u.name for k, u in enumerate(candidates) if ("v", k) not in matched]
    imb.spare = [str(r) for i, r in enumerate(eqs) if ("e", i) not in matched]
