"""Unit rules: how a generic block says which unit its signals have (the declaration
language; :mod:`sepp_net.signal_units` solves them over a netlist).

``Output("*", rule="k*u")``: the unit of y is that of k times that of u. A rule is a
product of the component's declaration names and units (``s``, ``V``, ``1``), ``^`` or
``**`` for whole powers, parentheses, and ``=`` between several (``"height = offset"``).
"""
from __future__ import annotations

import re
from collections import Counter

from .units import ANY, UnitError, unit

_TOKEN = re.compile(r"\s*(?:(\d+)|([A-Za-z_][A-Za-z_0-9]*)|(\*\*|[*/^()-]))")


def parse(text: str) -> list[Counter]:
    """The terms of a rule, each a product ``{name: exponent}``: ``"k*u"`` ->
    ``[{k: 1, u: 1}]``, ``"y/(u*s)"`` -> ``[{y: 1, u: -1, s: -1}]``, ``"a = b"`` -> two.
    ``1`` is the empty product. ValueError for a rule that cannot be read."""
    return [_Parser(part).product() for part in text.split("=")]


class _Parser:
    def __init__(self, text: str):
        self.text, self.tokens, pos = text, [], 0
        while pos < len(text.rstrip()):
            m = _TOKEN.match(text, pos)
            if not m:
                raise ValueError(f"unit rule '{text.strip()}': cannot read '{text[pos:]}'")
            self.tokens.append(m.group(m.lastindex))
            pos = m.end()
        self.k = 0

    def product(self) -> Counter:
        out = self._factor()
        while self._peek() in ("*", "/"):
            op = self._take()
            term = self._factor()
            for name, e in term.items():
                out[name] += e if op == "*" else -e
        if self.k < len(self.tokens) and self.tokens[self.k] != ")":
            raise ValueError(f"unit rule '{self.text.strip()}': unexpected "
                             f"'{self.tokens[self.k]}'")
        return out

    def _factor(self) -> Counter:
        tok = self._take()
        if tok == "(":
            out = self.product()
            if self._take() != ")":
                raise ValueError(f"unit rule '{self.text.strip()}': missing ')'")
        elif tok == "1":
            out = Counter()
        elif tok and (tok[0].isalpha() or tok[0] == "_"):
            out = Counter({tok: 1})
        else:
            raise ValueError(f"unit rule '{self.text.strip()}': expected a name, got "
                             f"'{tok or 'the end'}'")
        if self._peek() in ("^", "**"):
            self._take()
            sign = -1 if self._peek() == "-" and self._take() else 1
            power = self._take()
            if not (power or "").isdigit():
                raise ValueError(f"unit rule '{self.text.strip()}': an exponent is a whole "
                                 "number")
            out = Counter({n: e * sign * int(power) for n, e in out.items()})
        return out

    def _peek(self):
        return self.tokens[self.k] if self.k < len(self.tokens) else None

    def _take(self):
        tok = self._peek()
        self.k += 1
        return tok


def check_rules(cls) -> None:
    """TypeError unless every rule of component class ``cls`` reads, is on a ``"*"``
    declaration, and names only its declarations and units (checked at class creation)."""
    for key, d in cls.declarations.items():
        rule = getattr(d, "rule", None)
        if rule is None:
            continue
        if d.unit != ANY:
            raise TypeError(f"{cls.__name__}.{key}: a unit rule needs the unit '*', not "
                            f"'{d.unit}'")
        try:
            terms = parse(rule)
        except ValueError as exc:
            raise TypeError(f"{cls.__name__}.{key}: {exc}") from None
        for name in {n for t in terms for n in t if n not in cls.declarations}:
            try:
                unit(name)
            except UnitError:
                raise TypeError(f"{cls.__name__}.{key}: unit rule '{rule}' names '{name}', "
                                "which is neither a declaration of the component nor a "
                                "unit") from None


def show(rule: str) -> str:
    """A rule as the docs print it: ``k*u`` -> ``k·u``."""
    return re.sub(r"\s*\*\s*", "·", rule.strip())
