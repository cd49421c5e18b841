"""Parameter values: netlist-level parameters, component parameters, overrides, bounds.

Every non-structural component parameter is a CasADi symbol; its value is computed here
for each run, so changing any of them never recompiles:

* a number given in the netlist (SI);
* an expression of netlist parameters (``$kp``, ``$kp * 2``), re-evaluated when those change;
* the declared default, or the value of the parameter the default names (``default="area"``).

Overrides (``params={"kp": 8, "valve.cd": 0.6}``) name netlist parameters or component
parameters (``component.param``); subsystem parameters are ``subsystem.param``.
"""
from __future__ import annotations

import difflib

from .component import REQUIRED
from .errors import NetlistError, Problem
from .netlist import Expr, Netlist
from .units import ANY, UnitError, to_si


def display_name(internal: str) -> str:
    """Netlist parameter names of subsystems are stored as 'axis__kp'; users write 'axis.kp'."""
    return internal.replace("__", ".")


def resolve_netlist_params(net: Netlist, overrides: dict[str, float]) -> dict[str, float]:
    """Values of the netlist-level parameters (internal names), overrides applied."""
    values: dict[str, float] = {}
    visiting: set[str] = set()

    def value(name):
        if name in values:
            return values[name]
        if name in overrides:
            values[name] = overrides[name]
            return values[name]
        if name in visiting:
            p = net.parameters[name]
            raise NetlistError(f"netlist parameter '{display_name(name)}' depends on itself",
                               file=p.loc.file, line=p.loc.line)
        visiting.add(name)
        p = net.parameters[name]
        if isinstance(p.value, Expr):
            try:
                values[name] = p.value.evaluate({r: value(r) for r in p.value.refs})
            except ValueError as exc:
                raise NetlistError(f"netlist parameter '{display_name(name)}': {exc}",
                                   file=p.loc.file, line=p.loc.line) from None
        else:
            values[name] = float(p.value)
        return values[name]

    for name in net.parameters:
        value(name)
    return values


def split_overrides(net: Netlist, component_params: list[str], params: dict | None):
    """Sort user overrides into netlist-level and component-level, converting units."""
    net_over: dict[str, float] = {}
    comp_over: dict[str, float] = {}
    problems = []
    comp_set = set(component_params)
    for name, raw in (params or {}).items():
        internal = name.replace(".", "__")
        if internal in net.parameters:
            target, unit = net_over, ANY
            key = internal
        elif name in comp_set:
            cname, pname = name.rsplit(".", 1)
            decl = net.components[cname].cls.declarations[pname]
            target, unit, key = comp_over, decl.unit, name
        else:
            choices = [display_name(n) for n in net.parameters] + component_params
            close = difflib.get_close_matches(name, choices, n=1)
            problems.append(Problem(f"unknown parameter '{name}'", net.file, None,
                                    hint=f"did you mean '{close[0]}'?" if close else
                                    "see 'model.parameters' or 'sepp-net check'"))
            continue
        try:
            target[key] = to_si(raw, unit)        # finite, or UnitError
        except UnitError as exc:
            problems.append(Problem(f"parameter '{name}': {exc}", net.file, None))
    if problems:
        raise NetlistError(problems)
    return net_over, comp_over


def component_values(net: Netlist, names: list[str], net_values: dict[str, float],
                     comp_over: dict[str, float]) -> dict[str, float]:
    """SI values of the component parameters ``names`` ('comp.param'), bounds checked."""
    out: dict[str, float] = {}
    problems = []

    def value(full, stack=()):
        if full in out:
            return out[full]
        cname, pname = full.rsplit(".", 1)
        spec = net.components[cname]
        decl = spec.cls.declarations[pname]
        if full in comp_over:
            v = comp_over[full]
        elif pname in spec.values:
            raw = spec.values[pname]
            try:
                v = raw.evaluate(net_values) if isinstance(raw, Expr) else float(raw)
            except ValueError as exc:
                raise NetlistError(f"parameter '{pname}': {exc}", file=spec.loc.file,
                                   line=spec.lines.get(pname, spec.loc.line),
                                   where=cname) from None
        elif isinstance(decl.default, str):
            if decl.default in stack:
                raise NetlistError(f"defaults of '{full}' form a loop", file=spec.loc.file)
            v = value(f"{cname}.{decl.default}", stack + (pname,))
        elif decl.default is REQUIRED:
            raise NetlistError(f"parameter '{full}' has no value", file=spec.loc.file,
                               line=spec.loc.line)
        else:
            v = float(decl.default)
        msg = decl.check(v)
        if msg and full in comp_over:     # a value set for this run: not the netlist's line
            problems.append(Problem(f"parameter '{full}' (set for this run) {msg}",
                                    spec.loc.file, None, hint=decl.doc or None))
        elif msg:
            problems.append(Problem(f"parameter '{pname}' {msg}", spec.loc.file,
                                    spec.lines.get(pname, spec.loc.line), cname,
                                    decl.doc or None))
        out[full] = v
        return v

    for full in names:
        value(full)
    if problems:
        raise NetlistError(problems)
    return out
