"""Parameter values: netlist-level parameters, component parameters, overrides, bounds.

Every netlist parameter is a CasADi symbol (``q``) and every non-structural component
parameter an SX expression of them, built once at compile time (:class:`Bindings`):

* a number given in the netlist (SI);
* an expression of netlist parameters (``$kp``, ``$kp * 2``): one SX of the symbol ``kp``;
* the declared default, or the value of the parameter the default names (``default="area"``).

A run hands the overrides (``params={"kp": 8, "valve.cd": 0.6}``) to one CasADi Function
that returns the vectors ``q`` and ``p``; nothing is re-evaluated in Python. Overrides
name netlist parameters (``kp``, a subsystem's ``axis.kp``) or component parameters
(``component.param``); a quantity of the wrong dimension is an error at the line where the
parameter is defined (or bound).
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from .component import REQUIRED
from .dimensions import Dim, check_bindings, parameter_dims
from .errors import NetlistError, Problem, Problems
from .names import display_name, internal_name
from .netlist import Expr, Netlist, PartRef
from .units import ANY, UnitError, described, dimension_of, to_si


@dataclass
class Bindings:
    """The parameters of a netlist as CasADi expressions.

    ``q`` holds one symbol per netlist parameter (``net_names``, internal names);
    ``p_of_q`` each component parameter (``comp_names``) as an expression of ``q``;
    ``function(q_value, q_set, p_value, p_set) -> (q, p)`` applies a run's overrides
    (``*_set`` is 1 where a value is given) and every default and expression in one call.
    """
    net: Netlist
    net_names: list[str]
    comp_names: list[str]
    q: Any
    p_of_q: Any
    function: ca.Function

    def resolve(self, net_over: dict[str, float], comp_over: dict[str, float]):
        """(q, p) as numpy vectors for SI overrides; NetlistError (file, line) for a value
        that cannot be computed or breaks its bounds."""
        q, p = self.function(*_masked(self.net_names, net_over),
                             *_masked(self.comp_names, comp_over))
        q, p = np.array(q).ravel(), np.array(p).ravel()
        self._check(q, p, net_over or {}, comp_over or {})
        return q, p

    def jacobian(self, name: str, net_over: dict, comp_over: dict) -> np.ndarray:
        """d p / d (parameter ``name``, internal or 'comp.param'), the others as given:
        exact (CasADi), through every expression and default that uses it."""
        oq, mq = _masked(self.net_names, net_over)
        op, mp = _masked(self.comp_names, comp_over)
        q_val, q_set = ca.SX.sym("q", len(oq)), ca.SX.sym("q_set", len(oq))
        p_val, p_set = ca.SX.sym("p", len(op)), ca.SX.sym("p_set", len(op))
        _, p = self.function(q_val, q_set, p_val, p_set)
        wrt = q_val if name in self.net_names else p_val
        k = (self.net_names if name in self.net_names else self.comp_names).index(name)
        (mq if wrt is q_val else mp)[k] = 1.0
        jac = ca.Function("dp", [q_val, q_set, p_val, p_set], [ca.jacobian(p, wrt[k])])
        return np.array(jac(oq, mq, op, mp)).ravel()

    def __post_init__(self):
        """Bounds as arrays, so that a run checks them in one vector operation."""
        self._decls = []
        for full in self.comp_names:
            cname, pname = full.rsplit(".", 1)
            spec = self.net.components[cname]
            self._decls.append((spec, pname, spec.cls.declarations[pname]))
        netp = [self.net.parameters[n] for n in self.net_names]
        self._q_bounds = _bounds([(p.min, p.max, False) for p in netp])
        self._p_bounds = _bounds([(d.min, d.max, d.min_open) for _, _, d in self._decls])
        self._orders = _orders(self.comp_names, self._decls)
        self._choices = [(j, d.choices) for j, (_, _, d) in enumerate(self._decls)
                         if d.choices is not None and not d.structural]

    def _check(self, q, p, net_over, comp_over):
        """Every value that is not finite or breaks its bounds, each at its netlist line;
        a value set for this run (``*_over``) is not the netlist's mistake: no line."""
        bad_q, bad_p = _outside(q, *self._q_bounds), _outside(p, *self._p_bounds)
        problems = Problems()
        if bad_q.any() or bad_p.any():
            self._bound_problems(q, p, bad_q, bad_p, net_over, comp_over, problems)
        self._order_problems(p, comp_over, problems)
        problems.raise_if_any()

    def _bound_problems(self, q, p, bad_q, bad_p, net_over, comp_over, problems):
        qv = dict(zip(self.net_names, q))
        for i in np.flatnonzero(bad_q):
            name, v = self.net_names[i], q[i]
            np_ = self.net.parameters[name]
            msg = _not_finite(np_.value, v, qv) or np_.check(v)
            if name in net_over:
                problems.add(f"netlist parameter '{display_name(name)}' (set for this run) "
                             f"{msg}", np_.loc.file, None,
                             hint=_joined(np_.doc, f"declared on line {np_.loc.line}"))
            else:
                problems.add(f"netlist parameter '{display_name(name)}' {msg}", np_.loc.file,
                             np_.loc.line, hint=np_.doc or None)
        for j in np.flatnonzero(bad_p):
            spec, pname, decl = self._decls[j]
            full = self.comp_names[j]
            msg = _not_finite(spec.values.get(pname), p[j], qv) or decl.check(float(p[j]))
            if full in comp_over:
                problems.add(f"parameter '{full}' (set for this run) {msg}", spec.loc.file,
                             None, hint=_joined(decl.doc, f"component on line {spec.loc.line}"))
            else:
                problems.add(f"parameter '{pname}' {msg}", spec.loc.file,
                             spec.lines.get(pname, spec.loc.line), spec.name,
                             decl.doc or None)

    def _order_problems(self, p, comp_over, problems):
        """Parameters ordered with a sibling (``hi > lo``, ``on >= off``) and
        numeric choices (a boolean start state is 0 or 1), on this run's values."""
        if self._orders[0].size:
            j, k, strict = self._orders
            for i in np.flatnonzero((p[j] < p[k]) | (strict & (p[j] == p[k]))):
                self._order_problem(j[i], k[i], strict[i], p, comp_over, problems)
        for j, choices in self._choices:
            if float(p[j]) not in choices:
                self._add_at(j, f"is {p[j]:g}: must be one of "
                             f"{', '.join(f'{c:g}' for c in choices)}", comp_over, problems)

    def _order_problem(self, j, k, strict, p, comp_over, problems):
        pname, other = self._decls[j][1], self._decls[k][1]
        self._add_at(j, f"= {p[j]:g} must be {'>' if strict else '>='} '{other}' = "
                     f"{p[k]:g}", comp_over, problems,
                     hint=f"swap the values of '{pname}' and '{other}'?"
                     if p[j] < p[k] else None)

    def _add_at(self, j, text, comp_over, problems, hint=None):
        """'parameter NAME TEXT' at the line of component parameter ``j`` (a value set
        for this run is not the netlist's mistake: no line)."""
        spec, pname, decl = self._decls[j]
        hint = hint or decl.doc or None
        if self.comp_names[j] in comp_over:
            problems.add(f"parameter '{self.comp_names[j]}' (set for this run) {text}",
                         spec.loc.file, None, hint=hint)
        else:
            problems.add(f"parameter '{pname}' {text}", spec.loc.file,
                         spec.lines.get(pname, spec.loc.line), spec.name, hint)


def _joined(*notes) -> str | None:
    return "; ".join(n for n in notes if n) or None


def _orders(comp_names, decls):
    """(j, k, strict) index arrays: component parameter j must be > (strict) or >= k."""
    index = {full: i for i, full in enumerate(comp_names)}
    rows = []
    for j, (spec, _, decl) in enumerate(decls):
        order = getattr(decl, "ordered", None)
        if order and f"{spec.name}.{order[0]}" in index:
            rows.append((j, index[f"{spec.name}.{order[0]}"], order[1]))
    j, k, strict = zip(*rows) if rows else ((), (), ())
    return np.array(j, dtype=int), np.array(k, dtype=int), np.array(strict, dtype=bool)


def _bounds(triples):
    lo = np.array([-np.inf if a is None else a for a, _, _ in triples], dtype=float)
    hi = np.array([np.inf if b is None else b for _, b, _ in triples], dtype=float)
    return lo, hi, np.array([bool(o) for _, _, o in triples], dtype=bool)


def _outside(v, lo, hi, lo_open):
    """Where ``v`` is not finite or breaks its bounds (``lo_open``: must be > lo)."""
    return ~np.isfinite(v) | (v < lo) | (lo_open & (v == lo)) | (v > hi)


def _masked(names, over):
    value, given = np.zeros(len(names)), np.zeros(len(names))
    if over:
        for i, n in enumerate(names):
            if n in over:
                value[i], given[i] = float(over[n]), 1.0
    return value, given


def _not_finite(raw, v, qv) -> str | None:
    if np.isfinite(v):
        return None
    if isinstance(raw, Expr):          # say why, in the words of Python's arithmetic
        try:
            raw.evaluate({r: float(qv[r]) for r in raw.refs})
        except ValueError as exc:
            return f": {exc}"
    return f"is {v} (not a finite number)"


def build_bindings(net: Netlist, comp_names: list[str]) -> Bindings:
    """Symbols for the netlist parameters and SX expressions for the component parameters
    ``comp_names``; NetlistError for a parameter that depends on itself or has no value."""
    order = _netlist_order(net)
    n, m = len(order), len(comp_names)
    q = {name: ca.SX.sym(display_name(name)) for name in order}
    q_val, q_set = ca.SX.sym("q_value", n), ca.SX.sym("q_set", n)
    p_val, p_set = ca.SX.sym("p_value", m), ca.SX.sym("p_set", m)
    resolved: dict[str, Any] = {}
    for i, name in enumerate(order):
        resolved[name] = ca.if_else(q_set[i], q_val[i], _default(net.parameters[name].value,
                                                                 resolved))
    index = {full: j for j, full in enumerate(comp_names)}
    p_free = _component_exprs(net, comp_names, q, lambda j, d: d)
    p_run = _component_exprs(net, comp_names, resolved,
                             lambda j, d: ca.if_else(p_set[j], p_val[j], d), index)
    qv = ca.vertcat(*[resolved[nm] for nm in order]) if order else ca.SX(0, 1)
    function = ca.Function("parameters", [q_val, q_set, p_val, p_set],
                           [qv, ca.vertcat(*p_run) if p_run else ca.SX(0, 1)],
                           ["q_value", "q_set", "p_value", "p_set"], ["q", "p"])
    return Bindings(net, order, list(comp_names),
                    ca.vertcat(*q.values()) if q else ca.SX(0, 1),
                    ca.vertcat(*p_free) if p_free else ca.SX(0, 1), function)


def _default(value, symbols):
    return value.to_sx({r: symbols[r] for r in value.refs}) if isinstance(value, Expr) \
        else ca.SX(float(value))


def _netlist_order(net: Netlist) -> list[str]:
    """Netlist parameters in netlist order, each after those its expression uses."""
    order: list[str] = []
    visiting: set[str] = set()

    def visit(name):
        if name in order:
            return
        p = net.parameters[name]
        if name in visiting:
            raise NetlistError(f"netlist parameter '{display_name(name)}' depends on itself",
                               file=p.loc.file, line=p.loc.line)
        visiting.add(name)
        for r in sorted(p.value.refs) if isinstance(p.value, Expr) else ():
            visit(r)
        order.append(name)

    for name in net.parameters:
        visit(name)
    return order


def _component_exprs(net, names, symbols, override, index=None) -> list:
    """Each component parameter as SX of the netlist ``symbols``; ``override(j, default)``
    wraps parameter j (``index``) so that a run may replace it."""
    index = index or {full: j for j, full in enumerate(names)}
    out: dict[str, Any] = {}

    def value(full, stack=()):
        if full in out:
            return out[full]
        cname, pname = full.rsplit(".", 1)
        spec = net.components[cname]
        decl = spec.cls.declarations[pname]
        raw = spec.values.get(pname, decl.default)
        if isinstance(raw, PartRef):                   # the value of the parent's parameter
            raw = raw.target
        elif pname not in spec.values and isinstance(raw, str):
            raw = f"{cname}.{raw}"
        if isinstance(raw, str) and not isinstance(raw, Expr):
            if raw in stack:
                raise NetlistError(f"defaults of '{full}' form a loop", file=spec.loc.file)
            d = value(raw, stack + (full,))
        elif raw is REQUIRED:
            raise NetlistError(f"parameter '{full}' has no value", file=spec.loc.file,
                               line=spec.loc.line)
        else:
            d = _default(raw, symbols)
        out[full] = override(index[full], d) if full in index else d
        return out[full]

    return [value(full) for full in names]


# -- overrides ---------------------------------------------------------------------------
def split_overrides(net: Netlist, component_params: list[str], params: dict | None):
    """Sort user overrides into netlist-level and component-level, converting units; a
    quantity of the wrong dimension is a NetlistError at the parameter's line."""
    net_over: dict[str, float] = {}
    comp_over: dict[str, float] = {}
    dims: dict[str, Dim] = {}
    problems = Problems()
    comp_set = set(component_params)
    for name, raw in (params or {}).items():
        internal = internal_name(name)
        if internal in net.parameters:
            p = net.parameters[internal]
            try:
                net_over[internal] = _si(raw, ANY)
                dim = dimension_of(raw)
            except UnitError as exc:
                problems.add(f"parameter '{name}': {exc}", p.loc.file, p.loc.line)
                continue
            if dim is not None and p.dim is not None and dim != p.dim:
                problems.add(f"parameter '{name}': '{raw}' has the dimension of "
                             f"{described(dim)}, but '{name}' is {p.text} "
                             f"({described(p.dim)})", p.loc.file, p.loc.line)
            elif dim is not None:
                dims[internal] = Dim(dim)
        elif name in comp_set:
            cname, pname = name.rsplit(".", 1)
            spec = net.components[cname]
            try:
                comp_over[name] = _si(raw, spec.cls.declarations[pname].unit)
            except UnitError as exc:
                problems.add(f"parameter '{name}': {exc}", spec.loc.file,
                             spec.lines.get(pname, spec.loc.line), cname)
        else:
            choices = [display_name(n) for n in net.parameters] + component_params
            close = difflib.get_close_matches(name, choices, n=1)
            problems.items.append(Problem(f"unknown parameter '{name}'", net.file, None,
                                          hint=f"did you mean '{close[0]}'?" if close else
                                          "see 'model.parameters' or 'sepp-net check'"))
    if dims:                  # a quantity given for a bare-number parameter: check its uses
        check_bindings(net, parameter_dims(net, dims), problems)
    problems.raise_if_any()
    return net_over, comp_over


def _si(raw, unit: str) -> float:
    return float(raw) if isinstance(raw, (int, float)) and not isinstance(raw, bool) \
        else to_si(raw, unit)


# -- plain values (for code that has a netlist but no compiled model) --------------------
def resolve_netlist_params(net: Netlist, overrides: dict[str, float]) -> dict[str, float]:
    """Values of the netlist-level parameters (internal names), overrides applied."""
    q, _ = build_bindings(net, []).resolve(overrides, {})
    return dict(zip(_netlist_order(net), q.tolist()))


def component_values(net: Netlist, names: list[str], net_values: dict[str, float],
                     comp_over: dict[str, float]) -> dict[str, float]:
    """SI values of the component parameters ``names`` ('comp.param'), bounds checked."""
    _, p = build_bindings(net, names).resolve(net_values, comp_over)
    return dict(zip(names, p.tolist()))


# -- plausibility (sepp-net check) -------------------------------------------------------
FAR = 1e3      # a bare number this many times from its parameter's default is suspicious


def bare_number_notes(net: Netlist) -> list[Problem]:
    """Values written as bare numbers (read as SI) that lie more than :data:`FAR` times
    from their parameter's default: ``p: 7`` is 7 Pa, 10^5 times below a 6 bar default,
    and probably meant 7 bar. Each note has the value's line and, where the display unit
    of its dimension brings it near the default, the quantity probably meant."""
    from .units import display_unit, named_unit_of, unit as unit_of
    notes = []
    for name, spec in net.components.items():
        for key in sorted(spec.bare):
            decl = spec.cls.declarations[key]
            value, default = spec.values.get(key), decl.default
            if decl.unit in ("1", "", "-", ANY) or not _far(value, default):
                continue
            unit = named_unit_of(unit_of(decl.unit).dimensionality)
            factor, label = display_unit(unit)
            meant = (f"; did you mean '{value:g} {label}'?"
                     if label and label != unit and not _far(value / factor, default) else "")
            notes.append(Problem(
                f"{key} = {value:g} is read as {value:g} {unit} (a bare number is SI), "
                f"{abs(value / default):.3g} times its default {default * factor:g} "
                f"{label or unit}{meant}",
                spec.loc.file, spec.lines.get(key, spec.loc.line), name,
                "write the value with its unit"))
    return notes


def _far(value, default) -> bool:
    if not isinstance(value, (int, float)) or not isinstance(default, (int, float)) \
            or isinstance(default, bool) or default == 0 or value == 0:
        return False
    ratio = abs(value / default)
    return ratio > FAR or ratio < 1 / FAR
