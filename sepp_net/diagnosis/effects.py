"""Applying effects to netlists: a :class:`~sepp_net.netlist.Netlist` in, a new one out.

The effect declaration API is :mod:`.effect`; the catalogue is in the component libraries
(the shipped one: ``sepp_net.components.effects``). :func:`apply_effect` places an effect
in a copy of a netlist (the structure, with the netlist's edit methods) and writes its
values into the components (:func:`write_values`) and the readings it changes into
``measured:`` (:func:`write_measured`); the result is written with ``Netlist.write``,
the user's comments and layout kept.
"""
from __future__ import annotations

import difflib

from ..units import to_si
from .effect import EFFECTS, NETLIST, Effect, EffectError, EffectParam, Placement, get

# the registry and the declaration, here too: ``effects.get(id)`` is the documented API
__all__ = ["EFFECTS", "NETLIST", "Effect", "EffectError", "EffectParam", "Placement", "get",
           "write_values", "param_units", "base_values", "check_values", "parse_values",
           "apply_effect", "write_measured"]


def _format_value(value: float, unit: str):
    if unit in ("1", "*", ""):
        return float(f"{value:.8g}")
    return f"{value:.8g} {unit}"


def write_values(net, overrides: dict[str, float], units: dict[str, str]) -> None:
    """Write ``{'comp.param': SI}`` into the netlist's components, each in its unit
    (8 significant digits)."""
    net.set_values({full: _format_value(v, units.get(full, "1"))
                    for full, v in overrides.items()})


def write_measured(net, changes: dict[str, dict]) -> None:
    """Write reading changes ({column: {"step": SI}}, :meth:`Placement.measurement`)
    into the netlist's ``measured:`` block, in SI numbers."""
    for col, ch in changes.items():
        net.set_measured(col, **{k: float(f"{v:.10g}") for k, v in ch.items()})


def param_units(net) -> dict[str, str]:
    """{'comp.param': unit} of every numeric component parameter of a Netlist (of a
    ``*`` one, the unit its value is written in: a gain of 25 V/m stays V/m)."""
    out = {}
    for cname, spec in net.components.items():
        for pname, decl in spec.cls.of_kind("param").items():
            if not decl.structural:
                out[f"{cname}.{pname}"] = spec.written_unit(pname)
    return out


def base_values(net) -> dict[str, float]:
    """SI values of every numeric component parameter, without compiling."""
    from ..values import component_values, resolve_netlist_params
    return component_values(net, list(param_units(net)), resolve_netlist_params(net, {}), {})


def check_values(effect: Effect, values: dict[str, float]) -> None:
    problems = []
    for k, v in values.items():
        if k not in effect.params:
            close = difflib.get_close_matches(k, list(effect.params), n=1)
            raise EffectError(f"effect '{effect.id}' has no parameter '{k}'",
                               hint=f"did you mean '{close[0]}'?" if close else
                               f"its parameters are {', '.join(effect.params)}")
        p = effect.params[k]
        if not (p.min <= v <= p.max):
            problems.append(f"{k} = {v:g} {p.unit} is outside [{p.min:g}, {p.max:g}]")
    if problems:
        raise EffectError(f"effect '{effect.id}': " + "; ".join(problems))


def parse_values(effect: Effect, items: dict[str, object]) -> dict[str, float]:
    """``--set`` values (numbers or quantity strings) -> SI floats, checked."""
    out = {}
    for k, raw in items.items():
        if k not in effect.params:
            check_values(effect, {k: 0.0})
        unit = effect.params[k].unit
        try:
            out[k] = to_si(raw, unit) if isinstance(raw, str) else float(raw)
        except ValueError as exc:
            raise EffectError(f"effect '{effect.id}': --set {k}: {exc}") from None
    check_values(effect, out)
    return out


def apply_effect(net, effect: Effect | str, *, at: str | None = None,
                 values: dict[str, float] | None = None) -> tuple:
    """Insert ``effect`` (an :class:`Effect` or its id) into a copy of the netlist ``net``
    with ``values`` (SI; defaults for the rest), at component ``at`` (None: where the
    effect finds its place).

    Returns the new netlist (values written into its components), the placement and the
    component overrides; ``net`` is unchanged.
    """
    effect = get(effect) if isinstance(effect, str) else effect
    values = values or {}
    at = effect.resolve_at(net, at)
    base = base_values(net)
    new = net.copy()
    pl = effect.place(new, at)
    over = pl.overrides(values, {**base, **base_values(new)} if effect.structural else base)
    write_values(new, over, param_units(new))
    write_measured(new, pl.measurement(values))
    return new, pl, over
