"""Parameter expressions: ``$kp``, ``$kp * 2``, checked when they are made."""
from __future__ import annotations

import ast
import functools
import math
import operator
from dataclasses import dataclass
from typing import Any

import casadi as ca

from .. import guard
from ..dimensions import FUNCS as DIM_FUNCS, Dim


# -- parameter expressions ---------------------------------------------------------------
_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv, ast.Pow: operator.pow, ast.USub: operator.neg,
        ast.UAdd: operator.pos}
_FUNCS = {"sqrt": math.sqrt, "pi": math.pi, "sin": math.sin, "cos": math.cos,
          "exp": math.exp, "log": math.log, "abs": abs, "min": min, "max": max}


@dataclass(frozen=True)
class Expr:
    """A parameter value written with netlist parameters: ``$kp``, ``$kp * 2``.

    Parsed and checked when it is made, so a malformed expression is a netlist error at
    its line, not a failure at run time.
    """
    text: str

    def __post_init__(self):
        tree = guard.expression_tree(self.text)     # bounded: length, depth, exponents
        for n in ast.walk(tree):
            ok = (isinstance(n, (ast.Expression, ast.Name, ast.Load, ast.BinOp, ast.UnaryOp))
                  or type(n) in _OPS
                  or (isinstance(n, ast.Constant) and isinstance(n.value, (int, float))
                      and not isinstance(n.value, bool))
                  or (isinstance(n, ast.Call) and isinstance(n.func, ast.Name)
                      and n.func.id in _FUNCS and not n.keywords))
            if not ok:
                raise ValueError(f"{guard.quote(self.text)}: only numbers, $names, "
                                 f"+ - * / ** and {', '.join(_FUNCS)} are allowed")
        object.__setattr__(self, "_tree", tree)

    @property
    def refs(self) -> set[str]:
        return {n.id for n in ast.walk(self._tree)
                if isinstance(n, ast.Name) and n.id not in _FUNCS}

    def evaluate(self, values: dict[str, float]) -> float:
        """The value for netlist parameter ``values``; ValueError if it cannot be computed."""
        try:
            return float(self.build(values, _FUNCS))
        except (ArithmeticError, ValueError, TypeError) as exc:
            raise ValueError(f"'{self.text}' cannot be evaluated: {exc}") from None

    def to_sx(self, symbols: dict[str, Any]):
        """The expression in CasADi SX of ``symbols`` (one per referenced parameter)."""
        return self.build(symbols, _SX_FUNCS)

    def dimension(self, dims: dict[str, Dim]) -> Dim:
        """The :class:`~sepp_net.dimensions.Dim` of the expression; UnitError if it adds
        unlike dimensions. A name missing from ``dims`` is a bare number (any)."""
        out = self.build({r: dims.get(r, Dim()) for r in self.refs}, DIM_FUNCS)
        return out if isinstance(out, Dim) else Dim.literal(out)

    def build(self, values: dict[str, Any], funcs: dict[str, Any]):
        """The expression evaluated on ``values`` with the function table ``funcs`` (numbers
        with ``math``, SX with ``casadi``, dimensions with :mod:`sepp_net.dimensions`)."""
        def ev(n):
            if isinstance(n, ast.Expression):
                return ev(n.body)
            if isinstance(n, ast.Constant):
                return n.value
            if isinstance(n, ast.Name):
                return values[n.id] if n.id in values else funcs[n.id]
            if isinstance(n, ast.BinOp):
                return _OPS[type(n.op)](ev(n.left), ev(n.right))
            if isinstance(n, ast.UnaryOp):
                return _OPS[type(n.op)](ev(n.operand))
            return funcs[n.func.id](*[ev(a) for a in n.args])
        return ev(self._tree)


_SX_FUNCS = {"sqrt": ca.sqrt, "pi": math.pi, "sin": ca.sin, "cos": ca.cos, "exp": ca.exp,
             "log": ca.log, "abs": ca.fabs, "min": lambda *a: functools.reduce(ca.fmin, a),
             "max": lambda *a: functools.reduce(ca.fmax, a)}


def _is_expr(value) -> bool:
    return isinstance(value, str) and "$" in value


