"""Dimension inference for ``$expressions`` of netlist parameters.

A netlist parameter written with a unit (``p_s: 6 bar``) has that quantity's dimension;
a bare number (``kp: 5``) means SI of whatever it is used for, so its dimension is *any*.
A number literal inside an expression (``$kp * 2``, ``$p_s + 1e5``) is a pure number
that takes the dimension of what it is added to. The dimension of an expression follows
from its operands by the rules of :class:`Dim`; it is checked against the unit of the
component parameter the expression is bound to (:func:`check_bindings`).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from .units import ANY, UnitError, is_gauge, unit


@dataclass(frozen=True)
class Dim:
    """The dimension of a value in an expression.

    ``dims`` is a pint dimensionality, or None for *any* (a bare netlist number);
    ``flex`` marks a pure number literal (dimensionless, but adopting the dimension of a
    term it is added to); ``value`` is the literal's value (for exponents).
    """
    dims: Any = None
    flex: bool = False
    value: float | None = None

    @staticmethod
    def literal(value: float) -> "Dim":
        return Dim(unit("1").dimensionality, True, float(value))

    @property
    def any(self) -> bool:
        return self.dims is None

    def join(self, other: "Dim", op: str) -> "Dim":
        """The dimension of ``self (op) other`` for a sum or comparison: like dimensions,
        or whatever the other is when one is any or a literal; UnitError otherwise."""
        if self.any or other.flex:
            return other if self.any else self
        if other.any or self.flex:
            return self
        if self.dims != other.dims:
            raise UnitError(f"cannot {op} {_show(self.dims)} and {_show(other.dims)}")
        return self

    def __add__(self, other):
        return self.join(_dim(other), "add")

    __radd__ = __add__

    def __sub__(self, other):
        return self.join(_dim(other), "subtract")

    def __rsub__(self, other):
        return _dim(other).join(self, "subtract")

    def _product(self, other: "Dim", sign: int) -> "Dim":
        if self.any or other.any:
            return Dim()
        dims = self.dims * other.dims if sign > 0 else self.dims / other.dims
        value = None
        if self.value is not None and other.value is not None and (sign > 0 or other.value):
            value = self.value * other.value if sign > 0 else self.value / other.value
        return Dim(dims, self.flex and other.flex, value)

    def __mul__(self, other):
        return self._product(_dim(other), 1)

    __rmul__ = __mul__

    def __truediv__(self, other):
        return self._product(_dim(other), -1)

    def __rtruediv__(self, other):
        return _dim(other)._product(self, -1)

    def __pow__(self, other):
        exponent = _dim(other)
        exponent.require_number("an exponent")
        if self.any:
            return Dim()
        if exponent.value is None:          # a symbolic exponent: only of a pure number
            self.require_number("the base of a symbolic exponent")
            return Dim(self.dims, self.flex)
        value = self.value ** exponent.value if self.value is not None else None
        return Dim(self.dims ** exponent.value, self.flex, value)

    def __rpow__(self, other):
        return _dim(other) ** self

    def __neg__(self):
        return Dim(self.dims, self.flex, None if self.value is None else -self.value)

    def __pos__(self):
        return self

    def require_number(self, what: str) -> None:
        if not (self.any or self.flex or self.dims == unit("1").dimensionality):
            raise UnitError(f"{what} must be a pure number, not {_show(self.dims)}")

    def matches(self, expected: str) -> bool:
        """Whether a value of this dimension may be bound to a parameter of unit
        ``expected`` (any and pure numbers always may: they are SI)."""
        return expected == ANY or self.any or self.flex or \
            self.dims == unit(expected).dimensionality


def _dim(x) -> Dim:
    return x if isinstance(x, Dim) else Dim.literal(x)


def _show(dims) -> str:
    text = str(dims)
    return "a pure number" if text == "dimensionless" else text


def _number_fn(*args):
    for a in args:
        _dim(a).require_number("the argument of sin, cos, exp and log")
    return Dim(unit("1").dimensionality, True)


def _extreme(*args):
    out = _dim(args[0])
    for a in args[1:]:
        out = out.join(_dim(a), "compare")
    return out


# the $expression functions (netlist._FUNCS) on dimensions
FUNCS = {"sqrt": lambda a: _dim(a) ** 0.5, "pi": Dim.literal(3.141592653589793),
         "sin": _number_fn, "cos": _number_fn, "exp": _number_fn, "log": _number_fn,
         "abs": lambda a: _dim(a), "min": _extreme, "max": _extreme}


def parameter_dims(net, overrides: dict[str, Dim] | None = None) -> dict[str, Dim]:
    """The dimension of every netlist parameter (internal names), ``overrides`` applied."""
    overrides = overrides or {}
    out: dict[str, Dim] = {}

    def dim(name, stack=()):
        if name in out:
            return out[name]
        p = net.parameters[name]
        if name in overrides:
            out[name] = overrides[name]
        elif hasattr(p.value, "dimension") and name not in stack:
            try:
                out[name] = p.value.dimension({r: dim(r, stack + (name,))
                                               for r in p.value.refs})
            except UnitError:
                out[name] = Dim()          # reported where the expression is bound
        else:
            out[name] = Dim(p.dim)
        return out[name]

    for name in net.parameters:
        dim(name)
    return out


def check_bindings(net, dims: dict[str, Dim], problems) -> None:
    """Add a problem (file, line of the binding) for every component parameter bound to
    an expression whose dimension is not that of the parameter's unit."""
    for spec in net.components.values():
        params = spec.cls.of_kind("param")
        for key, value in spec.values.items():
            decl = params.get(key)
            if decl is None or decl.structural or not hasattr(value, "dimension"):
                continue
            gauge = [r for r in sorted(value.refs) if getattr(decl, "delta", False)
                     and r in net.parameters and is_gauge(net.parameters[r].text)]
            if gauge:
                problems.add(f"parameter '{key}' is a difference, but ${gauge[0]} is the "
                             f"gauge pressure {net.parameters[gauge[0]].text} (an absolute "
                             "level)", spec.loc.file, spec.lines.get(key, spec.loc.line),
                             spec.name, "write the difference without the g, e.g. '0.5 bar'")
                continue
            try:
                got = value.dimension({r: dims[r] for r in value.refs if r in dims})
                if got.matches(decl.unit):
                    continue
                msg = (f"'{value.text}' has dimension {_show(got.dims)}, expected "
                       f"[{decl.unit}] ({_show(unit(decl.unit).dimensionality)})")
            except UnitError as exc:
                msg = f"'{value.text}': {exc}"
            problems.add(f"parameter '{key}': {msg}", spec.loc.file,
                         spec.lines.get(key, spec.loc.line), spec.name,
                         _where_defined(net, value.refs))


def _where_defined(net, refs) -> str | None:
    found = [f"${r} = {net.parameters[r].text} ({net.parameters[r].loc.file}:"
             f"{net.parameters[r].loc.line})" for r in sorted(refs)
             if r in net.parameters and net.parameters[r].dim is not None]
    return "; ".join(found) or None


# -- a bare netlist parameter's dimension, from its uses -----------------------------------
def bare_ref(value) -> str | None:
    """The netlist parameter (internal name) a value is bound to alone (``$kp``), else
    None (a number, an expression)."""
    if hasattr(value, "refs") and len(value.refs) == 1 and _BARE_REF.fullmatch(value.text):
        return next(iter(value.refs))
    return None


def direct_uses(net, name: str) -> list:
    """(spec, key) of every component parameter bound to netlist parameter ``name``
    (internal name) alone: ``kp: $kp``."""
    return [(spec, key) for spec in net.components.values()
            for key, v in spec.values.items() if bare_ref(v) == name]


def use_dims(net, name: str, param_units: dict | None = None):
    """The dimension a netlist parameter written as a bare number takes from the component
    parameters it feeds (``kp: 5`` bound to a PID's gain: the gain's unit, inferred for a
    ``*`` parameter, ``param_units``), through expressions of it alone (``$kp * 2``);
    None when no use, or disagreeing uses, decide it."""
    found = set()
    for spec in net.components.values():
        params = spec.cls.of_kind("param")
        for key, value in spec.values.items():
            decl = params.get(key)
            if decl is None or decl.structural or not hasattr(value, "refs") \
                    or value.refs != {name}:
                continue
            target = decl.unit if decl.unit != ANY else \
                (param_units or {}).get(f"{spec.name}.{key}")
            dims = _solved(value, name, unit(target).dimensionality) if target else None
            if dims is not None:
                found.add(dims)
    return found.pop() if len(found) == 1 else None


def _solved(expr, name: str, target):
    """The dimension of ``name`` that gives ``expr`` the dimension ``target``, or None."""
    try:
        rest = expr.dimension({name: Dim(DIMENSIONLESS)})
        if rest.any:
            return None
        dims = target / rest.dims
        return dims if expr.dimension({name: Dim(dims)}).dims == target else None
    except UnitError:
        return None


_BARE_REF = re.compile(r"\s*\$\s*[A-Za-z_][\w.]*\s*")
DIMENSIONLESS = unit("1").dimensionality
