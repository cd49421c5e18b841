"""YAML netlist -> validated :class:`Netlist`; every component, parameter and connection
keeps its file and line.

Format (see docs/netlist_format.md)::

    name: closed_loop
    description: SEPP position loop, thesis section 5.4
    imports: [my_parts.py]              # optional Python files with custom components
    parameters: {kp: 5, u_ref: 10 V}    # netlist-level values, used as $kp or $kp * 2
    components:
      valve: {type: example.Valve, area: 7 mm^2, cd: 0.72}
      axis:  {type: subsystem, file: axis.yaml, kp: $kp}   # another netlist as a component
    connections:
      - [supply.port, valve.P]          # two or more ports joined in one node
    outputs: {x: cylinder.x}            # short names, recorded first
    plot: [[x_V, ref], [pA, pB]]        # optional: the panels of ``simulate --plot``
    record: [cylinder.A.p]              # optional: what the CSV holds besides outputs
    simulation: {t_end: 10 s, output_step: 1 ms, rtol: 1e-6}

A subsystem netlist lists the ports it exposes under ``ports: {name: component.port}``;
its ``parameters`` become the subsystem component's parameters.
"""
from __future__ import annotations

import ast
import difflib
import functools
import importlib.util
import math
import operator
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi as ca
import yaml

from . import guard
from .component import REQUIRED, Component, Param, PathParam, lookup
from .dimensions import FUNCS as DIM_FUNCS, Dim, check_bindings, parameter_dims
from .errors import NetlistError, Problems
from .names import internal_name
from .units import ANY, UnitError, described, dimension_of, named_unit_of, to_si


# -- YAML with line numbers ---------------------------------------------------------------
class Node:
    """A YAML value with its line (1-based)."""
    __slots__ = ("value", "line")

    def __init__(self, value, line):
        self.value, self.line = value, line


def _convert(node, file, problems):
    """The YAML node as Nodes; its size and depth were bounded by ``guard.compose``."""
    line = node.start_mark.line + 1
    if isinstance(node, (yaml.MappingNode, yaml.SequenceNode)):
        bad_tag = guard.tag_problem(node)
        if bad_tag:
            problems.add(bad_tag, file, line)
            return Node(None, line)
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Node] = {}
        for knode, vnode in node.value:
            kline = knode.start_mark.line + 1
            if guard.is_merge_key(knode):
                problems.add("merge keys '<<' are not supported", file, kline,
                             hint="write the keys out")
                continue
            key = _convert(knode, file, problems).value if isinstance(
                knode, yaml.ScalarNode) else None
            if not isinstance(key, (str, int, float)):
                problems.add("a key must be a plain name", file, kline)
                continue
            key = str(key)
            if key in out:
                problems.add(f"'{key}' is given twice (the first is on line {out[key].line})",
                             file, kline, hint="names must be unique")
            out[key] = _convert(vnode, file, problems)
            out[key].line = kline
        return Node(out, line)
    if isinstance(node, yaml.SequenceNode):
        return Node([_convert(n, file, problems) for n in node.value], line)
    try:
        return Node(guard.scalar(node), line)
    except ValueError as exc:
        problems.add(str(exc), file, line)
        return Node(None, line)


def parse_yaml(text: str, file: str | None) -> Node:
    problems = Problems()
    root = guard.compose(text, file)      # syntax, nesting, alias budget, recursive anchors
    if root is None:
        raise NetlistError("the netlist is empty", file=file, line=1)
    node = _convert(root, file, problems)
    problems.raise_if_any()
    return node


def plain(node):
    """Strip the line information from a parsed YAML value."""
    if isinstance(node, Node):
        node = node.value
    if isinstance(node, dict):
        return {k: plain(v) for k, v in node.items()}
    if isinstance(node, list):
        return [plain(v) for v in node]
    return node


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


# -- the netlist --------------------------------------------------------------------------
@dataclass
class Loc:
    file: str | None = None
    line: int | None = None


@dataclass
class ComponentSpec:
    name: str
    type: str
    cls: type[Component]
    values: dict[str, Any] = field(default_factory=dict)   # SI float, structural value, or Expr
    lines: dict[str, int] = field(default_factory=dict)
    loc: Loc = field(default_factory=Loc)
    # pint dimensionality of each value of a "*" parameter written with a unit ("25 V/m");
    # absent: a bare number (sepp_net/signal_units.py)
    dims: dict[str, Any] = field(default_factory=dict)
    bare: set = field(default_factory=set)      # values written as bare numbers (SI)

    def written_unit(self, key: str) -> str:
        """The SI unit parameter ``key``'s value is written in: its declared unit, or for
        one of unit ``*`` that of the quantity given (``25 V/m`` -> ``V/m``), else ``*``."""
        unit = self.cls.declarations[key].unit
        return named_unit_of(self.dims[key]) if unit == ANY and key in self.dims else unit


@dataclass(frozen=True)
class PartRef:
    """A part's parameter bound to a parameter of its enclosing component (``act.V0``)."""
    target: str


@dataclass
class Connection:
    ends: list[tuple[str, str]]          # (component, port)
    loc: Loc = field(default_factory=Loc)


@dataclass(frozen=True)
class Import:
    """A Python file a netlist ran (``imports:``): where it is, and which line asked."""
    path: Path                           # resolved
    loc: Loc
    outside: bool                        # not inside the folder of the netlist that asked


@dataclass
class NetParam:
    """A netlist-level parameter: ``kp: 5``, ``p_s: 6 bar``, ``$p_s * 0.9`` or the mapping
    ``{value: 6 bar, min: 1 bar, max: 10 bar, doc: supply pressure}``."""
    value: Any                           # SI float or Expr
    loc: Loc = field(default_factory=Loc)
    doc: str = ""
    min: float | None = None             # SI bounds, checked on every value a run takes
    max: float | None = None
    dim: Any = None                      # pint dimensionality of the quantity; None: bare number
    text: str = ""                       # as written (for messages)

    def check(self, value: float) -> str | None:
        """A message if ``value`` breaks the bounds, else None."""
        if self.min is not None and value < self.min:
            return f"{value:g} is below its lower bound {self.min:g}"
        if self.max is not None and value > self.max:
            return f"{value:g} is above its upper bound {self.max:g}"
        return None

    def __post_init__(self):
        msg = guard.finite_problem(self.value)
        if msg:
            raise ValueError(msg)


class Netlist:
    """A validated netlist: the input of :func:`sepp_net.compile`.

    Built by :func:`load` from YAML or by hand::

        net = Netlist("tank")
        net.add("src", "example.Source", p="8 bar")
        net.connect("src.port", "orf.a")
    """

    def __init__(self, name: str = "netlist", description: str = "", file: str | None = None):
        self.name, self.description, self.file = name, description, file
        self.parameters: dict[str, NetParam] = {}
        self.components: dict[str, ComponentSpec] = {}
        self.connections: list[Connection] = []
        self.outputs: dict[str, tuple[str, Loc]] = {}
        self.inputs: dict[str, tuple[str, Loc]] = {}     # alias -> 'component.param'
        self.record: list[str] | None = None
        self.plot: list[list[str]] = []        # panels of outputs/variables (``plot:``)
        self.plot_lines: dict[str, int] = {}   # the line of each ``plot:`` entry
        self.record_lines: list[int | None] = []
        self.simulation: dict[str, float] = {}
        self.ports: dict[str, tuple[str, str]] = {}      # exposed ports of a subsystem
        self.sim_lines: dict[str, int] = {}
        # relative file parameters (PathParam) are relative to this folder
        self.base_dir = Path(file).parent if file else Path.cwd()
        self.source_files: list[Path] = []   # files read: netlist, subsystems, imports
        self.imports: list[Import] = []   # Python files the netlist and its subsystems ran

    # -- building by hand ------------------------------------------------------------------
    def add(self, name: str, type: str, *, _loc: Loc | None = None, **values) -> ComponentSpec:
        """Add a component; values are numbers (SI), quantity strings or ``$expr``."""
        problems = Problems()
        loc = _loc or Loc(self.file)
        spec = self._make_component(name, type, {k: Node(v, loc.line) for k, v in values.items()},
                                    loc, problems)
        problems.raise_if_any()
        return spec

    def connect(self, *refs: str, _loc: Loc | None = None) -> None:
        problems = Problems()
        loc = _loc or Loc(self.file)
        ends = [self._resolve_ref(r, loc, problems) for r in refs]
        problems.raise_if_any()
        self.connections.append(Connection(ends, loc))

    def parameter(self, name: str, value, *, doc: str = "", min=None, max=None) -> None:
        """A netlist parameter: a number (SI), a quantity string or ``$expr``; optional
        bounds (numbers or quantities of the same dimension)."""
        raw = {"value": value, "doc": doc, "min": min, "max": max}
        self.parameters[name] = net_param({k: v for k, v in raw.items() if v is not None},
                                          Loc(self.file))

    # -- internals -------------------------------------------------------------------------
    def _make_component(self, name, type_name, raw: dict[str, Node], loc, problems):
        if name in self.components:
            problems.add(f"component '{name}' is defined twice", loc.file, loc.line)
            return None
        try:
            cls = lookup(type_name)
        except KeyError as exc:
            close = exc.args[1] if len(exc.args) > 1 else []
            problems.add(f"unknown component type '{type_name}'", loc.file, loc.line, name,
                         f"did you mean {' or '.join(repr(c) for c in close)}?" if close
                         else "run 'sepp-net components' for the list")
            return None
        spec = ComponentSpec(name, type_name, cls, loc=loc)
        params = cls.of_kind("param")
        for key, node in raw.items():
            line = node.line if node.line is not None else loc.line
            if key not in params:
                close = difflib.get_close_matches(key, params, n=1, cutoff=0.5)
                problems.add(f"{type_name} has no parameter '{key}'", loc.file, line, name,
                             f"did you mean '{close[0]}'?" if close else
                             f"its parameters are {', '.join(params) or 'none'}")
                continue
            decl = params[key]
            try:
                value = _component_value(decl, plain(node))
                if isinstance(decl, PathParam):
                    value = _existing_file(value, self.base_dir)
                dims = _stated_dims(plain(node)) if decl.unit == ANY else None
            except (UnitError, ValueError) as exc:
                problems.add(f"parameter '{key}': {exc}", loc.file, line, name)
                continue
            if isinstance(value, Expr):
                unknown = value.refs - set(self.parameters)
                if unknown:
                    close = difflib.get_close_matches(sorted(unknown)[0], self.parameters, n=1)
                    problems.add(f"parameter '{key}' refers to undefined netlist parameter "
                                 f"'${sorted(unknown)[0]}'", loc.file, line, name,
                                 f"did you mean '${close[0]}'?" if close else
                                 "define it under 'parameters:'")
                    continue
            else:
                msg = decl.check(value)
                if msg:
                    problems.add(f"parameter '{key}' {msg}", loc.file, line, name,
                                 decl.doc or None)
                    continue
            spec.values[key] = value
            spec.lines[key] = line
            if isinstance(plain(node), (int, float)) and not isinstance(plain(node), bool):
                spec.bare.add(key)
            if dims is not None:
                spec.dims[key] = dims
        for key, decl in params.items():
            if key not in spec.values and key not in raw and decl.default is REQUIRED:
                problems.add(f"{type_name} needs parameter '{key}' [{decl.unit}]", loc.file,
                             loc.line, name, decl.doc or None)
        self.components[name] = spec
        self._add_parts(spec, problems)
        return spec

    def _add_parts(self, spec: ComponentSpec, problems: Problems) -> None:
        """Flatten the :class:`~sepp_net.component.Part` declarations of a composite as
        components ``<name>.<part>``; its own ports become aliases of the parts' ports."""
        cls, name, loc = spec.cls, spec.name, spec.loc
        params = cls.of_kind("param")
        for pname, part in cls.of_kind("part").items():
            values = {}
            for key, v in part.values.items():
                if isinstance(v, str) and v in params:        # the parent's parameter
                    d = params[v]
                    v = spec.values.get(v, d.default) if d.structural else \
                        PartRef(f"{name}.{v}")
                values[key] = Node(v, loc.line)
            self._make_component(f"{name}.{pname}", part.type_name, values, loc, problems)
        own = {k for k, d in cls.declarations.items() if d.kind in ("port", "input", "output")}
        for conn in cls.connections:
            inner = []
            for ref in conn:
                if ref in own:
                    continue
                inner.append(self._resolve_ref(f"{name}.{ref}", loc, problems))
            for ref in conn:
                if ref not in own:
                    continue
                if not inner:
                    problems.add(f"{cls.type_name}.connections joins only its own ports "
                                 f"{conn}", loc.file, loc.line, name)
                elif f"{name}.{ref}" in self.ports:
                    inner.insert(0, self.ports[f"{name}.{ref}"])
                else:
                    self.ports[f"{name}.{ref}"] = inner[0]
            if len(inner) > 1:
                self.connections.append(Connection(inner, loc))

    def _resolve_ref(self, ref, loc, problems):
        if not isinstance(ref, str) or "." not in ref:
            problems.add(f"'{ref}' is not of the form component.port", loc.file, loc.line)
            return ("", "")
        if ref in self.ports:            # an exposed port of a flattened subsystem
            return self.ports[ref]
        comp, port = ref.rsplit(".", 1)
        if comp not in self.components:
            close = difflib.get_close_matches(comp, self.components, n=1)
            problems.add(f"connection names unknown component '{comp}'", loc.file, loc.line,
                         ref, f"did you mean '{close[0]}'?" if close else
                         "define it under 'components:'")
            return ("", "")
        cls = self.components[comp].cls
        ports = {k: d for k, d in cls.declarations.items()
                 if d.kind in ("port", "input", "output")}
        if port not in ports:
            close = difflib.get_close_matches(port, ports, n=1, cutoff=0.4)
            problems.add(f"{cls.type_name} '{comp}' has no port '{port}'", loc.file, loc.line,
                         ref, f"did you mean '{comp}.{close[0]}'?" if close else
                         f"its ports are {', '.join(ports)}")
            return ("", "")
        return (comp, port)


_NET_PARAM_KEYS = ("value", "min", "max", "doc")


def net_param(raw, loc: Loc) -> NetParam:
    """A :class:`NetParam` from its netlist form (a value, or the mapping ``{value:, min:,
    max:, doc:}``); UnitError/ValueError for a bad value or bound."""
    if not isinstance(raw, dict):
        raw = {"value": raw}
    bad = sorted(set(raw) - set(_NET_PARAM_KEYS))
    if bad or "value" not in raw:
        raise ValueError(f"unknown key '{bad[0]}'" if bad else "the mapping needs 'value:'"
                         f" (keys: {', '.join(_NET_PARAM_KEYS)})")
    value = _param_value(raw["value"])
    dim = None if isinstance(value, Expr) else dimension_of(raw["value"])
    bounds = {}
    for key in ("min", "max"):
        if raw.get(key) is not None:
            b = _param_value(raw[key])
            if isinstance(b, Expr):
                raise ValueError(f"'{key}' must be a number or a quantity")
            bdim = dimension_of(raw[key])
            if bdim is not None and dim is not None and bdim != dim:
                raise UnitError(f"'{key}: {raw[key]}' is not of the dimension of "
                                f"'{raw['value']}'")
            bounds[key] = b
    p = NetParam(value, loc, str(raw.get("doc", "")), dim=dim, text=str(raw["value"]), **bounds)
    if not isinstance(value, Expr):
        msg = p.check(value)
        if msg:
            raise ValueError(msg)
    return p


def _param_value(raw):
    if _is_expr(raw):
        return Expr(raw)
    return to_si(raw, ANY) if isinstance(raw, str) else (float(raw) if isinstance(
        raw, (int, float)) and not isinstance(raw, bool) else _raise_bad(raw))


def _existing_file(raw, base_dir: Path) -> str:
    """The absolute path of the file ``raw`` (relative to ``base_dir``); ValueError if none."""
    if not isinstance(raw, str) or not raw.strip():
        raise ValueError(f"expected a file name, got {raw!r}")
    path = (base_dir / Path(raw).expanduser()).resolve()
    if not path.is_file():
        raise ValueError(f"file '{raw}' not found (looked for {path}; a relative path is "
                         "relative to the netlist's folder)")
    return str(path)


def _raise_bad(raw):
    raise ValueError(f"a netlist parameter must be a number or a quantity, got {raw!r}")


def _stated_dims(raw):
    """The dimensionality a quantity (or a list of them: a table) is written with; None
    for bare numbers. ValueError for a table whose entries differ in dimension."""
    found = {dimension_of(v) for v in (raw if isinstance(raw, list) else [raw])
             if isinstance(v, str)} - {None}
    if len(found) > 1:
        raise ValueError("the entries are of different dimensions ("
                         + ", ".join(sorted(map(str, found))) + ")")
    return found.pop() if found else None


def _component_value(decl: Param, raw):
    if decl.structural:
        if isinstance(raw, list):
            return [to_si(v, decl.unit) if isinstance(v, str) and decl.unit != "1" else v
                    for v in raw]
        return raw
    if _is_expr(raw):
        return Expr(raw)
    if isinstance(raw, PartRef):
        return raw
    if isinstance(raw, list):
        raise ValueError("expected one number or quantity, got a list")
    return to_si(raw, decl.unit)


# -- loading ------------------------------------------------------------------------------
_TOP_KEYS = ("name", "description", "imports", "parameters", "components", "connections",
             "outputs", "inputs", "record", "simulation", "ports", "plot",
             "measured")        # read by the diagnosis: sepp_net/calibrate/measure.py
_SIM_KEYS = {"t_end": "s", "output_step": "s", "rtol": "1", "atol": "1", "max_step": "s"}
# the values of the settings a netlist leaves out (docs/netlist_format.md, simulation)
SIM_DEFAULTS = {"t_end": 1.0, "output_step": 1e-3, "rtol": 1e-6, "atol": 1e-6, "max_step": 0.0}


def _read(path: Path) -> str:
    try:
        return guard.read_text(path)          # at most guard.MAX_FILE_BYTES of UTF-8
    except FileNotFoundError:
        raise NetlistError("netlist file not found", file=str(path), line=None,
                           hint="check the path") from None
    except OSError as exc:
        raise NetlistError(f"cannot read the netlist: {exc.strerror or exc}",
                           file=str(path)) from None


def load(path: str | Path, *, _stack: tuple = ()) -> Netlist:
    """Read and validate a YAML netlist; raises :class:`NetlistError` listing every mistake."""
    path = Path(path)
    net = _load_text(_read(path), path, str(path), _stack)
    net.source_files.insert(0, path)
    return net


def load_document(doc: dict, base_dir: str | Path, name: str = "document") -> Netlist:
    """Validate a netlist given as a Python mapping (e.g. one a program generated).

    ``imports:`` and subsystem files are relative to ``base_dir``; errors name the file
    ``<name>`` and the line of the document as YAML would print it.
    """
    text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)
    return _load_text(text, Path(base_dir) / f"{name}.yaml", f"<{name}>", ())


def _load_text(text: str, path: Path, file: str, _stack: tuple) -> Netlist:
    root = parse_yaml(text, file)
    if not isinstance(root.value, dict):
        raise NetlistError("a netlist is a mapping with 'components:' and 'connections:'",
                           file=file, line=root.line)
    top = root.value
    problems = Problems()
    for key, node in top.items():
        if key not in _TOP_KEYS:
            close = difflib.get_close_matches(key, _TOP_KEYS, n=1)
            problems.add(f"unknown top-level key '{key}'", file, node.line,
                         hint=f"did you mean '{close[0]}'?" if close else
                         f"allowed: {', '.join(_TOP_KEYS)}")
    net = Netlist(_text(top.get("name", Node(path.stem, 1)), "'name'", file, problems) or "",
                  _text(top.get("description", Node("", 1)), "'description'", file, problems)
                  or "", file)
    net.base_dir = path.parent
    _read_imports(net, top.get("imports"), path, problems)
    _check_names(top.get("parameters"), "netlist parameter", file, problems)

    params = top.get("parameters")
    if params is not None:
        if not isinstance(params.value, dict):
            problems.add("'parameters' must be a mapping name: value", file, params.line)
        else:
            for key, node in params.value.items():
                try:
                    net.parameters[key] = net_param(plain(node), Loc(file, node.line))
                except (UnitError, ValueError) as exc:
                    problems.add(f"netlist parameter '{key}': {exc}", file, node.line)
            for key, p in net.parameters.items():
                if isinstance(p.value, Expr):
                    bad = p.value.refs - set(net.parameters)
                    if bad:
                        problems.add(f"netlist parameter '{key}' refers to undefined "
                                     f"'${sorted(bad)[0]}'", file, p.loc.line)

    comps = top.get("components")
    if comps is None or not isinstance(comps.value, dict) or not comps.value:
        problems.add("the netlist has no 'components:' mapping", file,
                     comps.line if comps else 1, hint="components: {name: {type: ...}}")
    else:
        for name, node in comps.value.items():
            loc = Loc(file, node.line)
            bad_name = guard.name_problem(name, "the component name")
            if bad_name:
                problems.add(bad_name, file, node.line)
                continue
            if not isinstance(node.value, dict) or "type" not in node.value:
                problems.add("a component needs a 'type:'", file, node.line, name,
                             "e.g. {type: domain.Name, param: value}")
                continue
            raw = dict(node.value)
            type_name = _text(raw.pop("type"), "'type'", file, problems, name)
            if type_name is None:
                continue
            if type_name == "subsystem":
                _add_subsystem(net, name, raw, loc, path, _stack, problems)
            else:
                net._make_component(name, type_name, raw, loc, problems)

    problems.raise_if_any()     # connections need valid components

    conns = top.get("connections")
    if conns is not None:
        if not isinstance(conns.value, list):
            problems.add("'connections' must be a list of [a.port, b.port, ...]", file,
                         conns.line)
        else:
            for node in conns.value:
                loc = Loc(file, node.line)
                if not isinstance(node.value, list) or len(node.value) < 2:
                    problems.add("a connection is a list of two or more ports", file, node.line,
                                 hint="- [valve.A, cylinder.A]")
                    continue
                ends = [net._resolve_ref(plain(e), loc, problems) for e in node.value]
                net.connections.append(Connection(ends, loc))

    _read_outputs(net, top.get("outputs"), problems)
    _read_plot(net, top.get("plot"), problems)
    _read_inputs(net, top.get("inputs"), problems)
    _read_record(net, top.get("record"), problems)
    _read_ports(net, top.get("ports"), problems)
    _read_simulation(net, top.get("simulation"), problems)
    check_bindings(net, parameter_dims(net), problems)
    problems.raise_if_any()
    return net


def _text(node: Node | None, what: str, file, problems, where=None) -> str | None:
    """The one-line text of a scalar ``node`` (numbers are written out); None, with a
    problem, for a list, a mapping or null."""
    if node is None:
        return None
    value = node.value
    if isinstance(value, (str, int, float)) and not isinstance(value, bool):
        return str(value)
    kind = "null" if value is None else type(plain(node)).__name__.replace("dict", "mapping")
    problems.add(f"{what} must be a text, not a {kind}", file, node.line, where)
    return None


def _section(node: Node | None, kind: type, message: str, file, problems, hint=None):
    """The value of a top-level section of the right kind, else None (with a problem)."""
    if node is None:
        return None
    if not isinstance(node.value, kind):
        problems.add(message, file, node.line, hint=hint)
        return None
    return node.value


def _check_names(node: Node | None, what: str, file, problems):
    for key, item in (node.value.items() if node and isinstance(node.value, dict) else ()):
        msg = guard.name_problem(key, what)
        if msg:
            problems.add(msg, file, item.line)


def _read_inputs(net: Netlist, node, problems):
    """``inputs:`` -- signal inputs of an exported FMU (docs/fmu.md): alias -> a numeric
    component parameter the FMU replaces by an input variable."""
    if node is None:
        return
    if not isinstance(node.value, dict):
        problems.add("'inputs' must be a mapping alias: component.param", net.file, node.line)
        return
    for alias, item in node.value.items():
        target = str(item.value)
        comp, _, pname = target.rpartition(".")
        decl = net.components[comp].cls.of_kind("param").get(pname) \
            if comp in net.components else None
        if decl is None or decl.structural:
            problems.add(f"input '{alias}': '{target}' is not a numeric parameter of "
                         "a component", net.file, item.line,
                         hint="e.g. inputs: {u_ref: ref.k}, k a numeric parameter of ref")
            continue
        net.inputs[alias] = (target, Loc(net.file, item.line))


def _read_outputs(net: Netlist, node, problems):
    outs = _section(node, dict, "'outputs' must be a mapping alias: component.variable",
                    net.file, problems, "outputs: {x: cylinder.x}")
    if outs is None:
        return
    own = {}
    for alias, item in outs.items():
        msg = guard.alias_problem(alias)
        target = _text(item, f"output '{alias}'", net.file, problems)
        if msg:
            problems.add(msg, net.file, item.line, hint="write e.g. x: cylinder.x")
        elif target is not None:
            own[alias] = (target, Loc(net.file, item.line))
    # the netlist's own outputs first, then those of its subsystems
    net.outputs = {**own, **{k: v for k, v in net.outputs.items() if k not in own}}


def _read_plot(net: Netlist, node, problems):
    """``plot:`` -- the panels of ``simulate --plot`` and ``Result.plot()``: a list of
    panels, each a list of output aliases or component variables (a single name is a panel
    of one curve). A variable's component is checked here, the variable itself once the
    model is compiled (:func:`sepp_net.plot.check_panels`)."""
    panels = _section(node, list, "'plot' must be a list of panels, each a list of output "
                      "aliases", net.file, problems, "plot: [[x_V, ref], [pA, pB], [u]]")
    seen: dict[str, str] = {}            # variable -> the name that draws it
    for panel in panels or []:
        items = panel.value if isinstance(panel.value, list) else [panel]
        names = [_text(n, "a 'plot' entry", net.file, problems) for n in items]
        if not items:
            problems.add("a 'plot' panel is empty", net.file, panel.line,
                         hint="list the output aliases it shows, e.g. [pA, pB]")
        for item, name in zip(items, names):
            if name is None:
                continue
            target = _plot_target(net, name, item.line, problems)
            if target is None:
                continue
            if target in seen:
                problems.add(f"plot: '{name}' is drawn twice ({target}, as "
                             f"'{seen[target]}' already)", net.file, item.line,
                             hint="show each output once")
                continue
            seen[target] = name
            net.plot_lines[name] = item.line
        net.plot.append([n for n in names if n is not None])


def _plot_target(net: Netlist, name: str, line: int, problems) -> str | None:
    """The variable a ``plot:`` entry draws: an output alias's target, or the entry
    itself when it is a variable of a component of the netlist (``transducer.y``)."""
    if name in net.outputs:
        return net.outputs[name][0]
    parts = name.split(".")
    if any(".".join(parts[:k]) in net.components for k in range(1, len(parts))):
        return name
    close = difflib.get_close_matches(name, list(net.outputs) + list(net.components), n=1)
    problems.add(f"plot: '{name}' is not an output alias or a component's variable",
                 net.file, line, hint=f"did you mean '{close[0]}'?" if close else
                 "name an alias of 'outputs:' or component.variable")
    return None


def _read_record(net: Netlist, node, problems):
    rec = _section(node, list, "'record' must be a list of variables", net.file, problems,
                   "record: [cylinder.A.p, valve.s]")
    if rec is not None:
        names = [_text(n, "a 'record' entry", net.file, problems) for n in rec]
        net.record = [n for n in names if n is not None]
        net.record_lines = [n.line for n, name in zip(rec, names) if name is not None]


def _read_ports(net: Netlist, node, problems):
    ports = _section(node, dict, "'ports' must be a mapping name: component.port", net.file,
                     problems, "ports: {rod: cylinder.rod}")
    for pname, item in (ports or {}).items():
        msg = guard.name_problem(pname, "the port name")
        target = _text(item, f"port '{pname}'", net.file, problems)
        if msg:
            problems.add(msg, net.file, item.line)
        elif target is not None:
            net.ports[pname] = net._resolve_ref(target, Loc(net.file, item.line), problems)


def _read_simulation(net: Netlist, node, problems):
    """The ``simulation:`` settings in SI, each finite and positive; the grid bounded."""
    sim = _section(node, dict, "'simulation' must be a mapping setting: value", net.file,
                   problems, "simulation: {t_end: 10 s, output_step: 1 ms}")
    file = net.file
    for key, item in (sim or {}).items():
        if key not in _SIM_KEYS:
            close = difflib.get_close_matches(key, _SIM_KEYS, n=1)
            problems.add(f"unknown simulation setting '{key}'", file, item.line,
                         hint=f"did you mean '{close[0]}'?" if close else
                         f"allowed: {', '.join(_SIM_KEYS)}")
            continue
        try:
            value = to_si(plain(item), _SIM_KEYS[key])
        except UnitError as exc:
            problems.add(f"simulation '{key}': {exc}", file, item.line)
            continue
        msg = guard.setting_problem(key, value)
        if msg:
            problems.add(f"simulation '{key}' {msg}", file, item.line)
            continue
        net.simulation[key] = value
        net.sim_lines[key] = item.line
    if "t_end" in net.simulation and "output_step" in net.simulation:
        msg = guard.grid_problem(net.simulation["t_end"], net.simulation["output_step"])
        if msg:
            problems.add(msg, file, net.sim_lines["output_step"],
                         hint="a larger output_step or a shorter t_end")


def _read_imports(net: Netlist, node, path: Path, problems):
    """Run the ``imports:`` files (docs/netlist_format.md, Imports): Python files, relative
    to the netlist's folder; files elsewhere are allowed and listed by ``sepp-net check``."""
    if node is None:
        return
    items = node.value if isinstance(node.value, list) else [node]
    for item in items:
        name = _text(item, "an 'imports' entry", net.file, problems)
        if name is None:
            continue
        if guard.path_problem(name):
            problems.add(guard.path_problem(name), net.file, item.line)
            continue
        if not name.endswith(".py"):
            problems.add(f"imported file '{name}' is not a Python file (.py)", net.file,
                         item.line, hint="imports run Python code; a netlist is used as "
                         "{type: subsystem, file: ...}")
            continue
        target = path.parent / name
        if _import_file(target, net.file, item.line, problems):
            resolved = target.resolve()
            net.imports.append(Import(resolved, Loc(net.file, item.line),
                                      not resolved.is_relative_to(path.parent.resolve())))
            net.source_files.append(target)


def import_parts(path: str | Path) -> None:
    """Run a Python file of custom components, as a netlist's ``imports:`` entry would
    (once per process); a missing file or one that raises is a NetlistError."""
    if not Path(path).is_file():
        raise NetlistError(f"imported file '{path}' not found", file=str(path),
                           hint="the path is relative to the current folder")
    problems = Problems()
    _import_file(Path(path), str(path), None, problems)
    problems.raise_if_any()


def _import_file(path: Path, file, line, problems) -> bool:
    """Execute the Python file once per process; False (with a problem) if it fails."""
    if not path.is_file():
        problems.add(f"imported file '{path}' not found", file, line,
                     hint="imports are relative to the netlist's folder")
        return False
    modname = f"sepp_net_user_{abs(hash(str(path.resolve())))}"
    if modname in sys.modules:
        return True
    spec = importlib.util.spec_from_file_location(modname, path)
    module = importlib.util.module_from_spec(spec)
    try:
        sys.modules[modname] = module
        spec.loader.exec_module(module)
    except (Exception, SystemExit) as exc:  # the user's code: report, don't crash
        sys.modules.pop(modname, None)
        problems.add(f"importing '{path}' failed: {type(exc).__name__}: {exc}", file, line)
        return False
    return True


def _add_subsystem(net: Netlist, name, raw: dict[str, Node], loc, path: Path, stack, problems):
    """Flatten another netlist into ``net`` under the prefix ``name.``."""
    fnode = raw.pop("file", None)
    if fnode is None:
        problems.add("a subsystem needs 'file:'", loc.file, loc.line, name,
                     "e.g. {type: subsystem, file: axis.yaml}")
        return
    sub_file = _text(fnode, "'file'", loc.file, problems, name)
    bad_path = sub_file is not None and guard.path_problem(sub_file)
    if bad_path:
        problems.add(bad_path, loc.file, fnode.line, name)
    if sub_file is None or bad_path:
        return
    sub_path = (path.parent / sub_file).resolve()
    if not sub_path.is_file():
        problems.add(f"subsystem file '{fnode.value}' not found", loc.file, fnode.line, name,
                     f"the path is relative to the folder of {Path(path).name} ({path.parent})")
        return
    if sub_path in stack:
        problems.add(f"subsystem '{sub_path.name}' includes itself", loc.file, fnode.line, name)
        return
    try:
        sub = load(sub_path, _stack=stack + (path.resolve(),))
    except NetlistError as exc:
        problems.items.extend(exc.problems)
        problems.add(f"subsystem file '{fnode.value}' has errors (listed above)", loc.file,
                     fnode.line, name)
        return
    net.source_files.extend(sub.source_files)
    # the subsystem's parameters become parameters "name.param" of the parent
    for key, node in raw.items():
        if key not in sub.parameters:
            close = difflib.get_close_matches(key, sub.parameters, n=1)
            problems.add(f"subsystem '{sub_path.name}' has no parameter '{key}'", loc.file,
                         node.line, name, f"did you mean '{close[0]}'?" if close else
                         f"its parameters are {', '.join(sub.parameters) or 'none'}")
    prefix = name + "."
    rename = lambda s: prefix + s  # noqa: E731

    def requalify(value):
        if isinstance(value, Expr):       # whole names only: '$a' must not touch '$ab'
            return Expr(re.sub(r"\$\s*([A-Za-z_]\w*)",
                               lambda m: "$" + internal_name(prefix + m.group(1)), value.text))
        return value

    for key, p in sub.parameters.items():
        if key in raw:
            try:       # the parent's value, with the bounds and doc of the subsystem's
                given = net_param(plain(raw[key]), Loc(loc.file, raw[key].line))
                value = given.value
                new = NetParam(value, given.loc, p.doc, p.min, p.max, given.dim, given.text)
                msg = None if isinstance(value, Expr) else new.check(value)
                if given.dim is not None and p.dim is not None and given.dim != p.dim:
                    msg = (f"'{given.text}' has the dimension of {described(given.dim)}, "
                           f"but '{key}' of {sub_path.name} is {p.text} ({described(p.dim)})")
                if msg:
                    raise ValueError(msg)
            except (UnitError, ValueError) as exc:
                problems.add(f"parameter '{key}': {exc}", loc.file, raw[key].line, name)
                continue
            unknown = value.refs - set(net.parameters) if isinstance(value, Expr) else set()
            if unknown:                   # the value is written in the parent's parameters
                bad = sorted(unknown)[0]
                close = difflib.get_close_matches(bad, net.parameters, n=1)
                problems.add(f"parameter '{key}' refers to undefined netlist parameter "
                             f"'${bad}'", loc.file, raw[key].line, name,
                             f"did you mean '${close[0]}'?" if close else
                             "define it under 'parameters:' of this netlist")
                continue
            net.parameters[internal_name(prefix + key)] = new
        else:
            net.parameters[internal_name(prefix + key)] = NetParam(
                requalify(p.value), p.loc, p.doc, p.min, p.max, p.dim, p.text)
    for cname, spec in sub.components.items():
        spec.name = rename(cname)
        spec.values = {k: requalify(v) for k, v in spec.values.items()}
        net.components[spec.name] = spec
    for conn in sub.connections:
        net.connections.append(Connection([(rename(c), p) for c, p in conn.ends], conn.loc))
    for alias, (target, oloc) in sub.outputs.items():
        net.outputs[prefix + alias] = (prefix + target, oloc)
    net.imports.extend(sub.imports)
    for pname, (c, p) in sub.ports.items():
        net.ports[prefix + pname] = (rename(c), p)
