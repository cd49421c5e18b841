"""YAML netlist -> validated :class:`Netlist`; every component, parameter and connection
keeps its file and line.

Format (see docs/netlist_format.md)::

    name: closed_loop
    description: SEPP position loop, thesis section 5.4
    imports: [my_parts.py]              # optional Python files with custom components
    parameters: {kp: 5, u_ref: 10 V}    # netlist-level values, used as $kp or $kp * 2
    components:
      valve: {type: pneumatic.ProportionalValve43, area: 7 mm^2, cd: 0.72}
      axis:  {type: subsystem, file: axis.yaml, kp: $kp}   # another netlist as a component
    connections:
      - [supply.port, valve.P]          # two or more ports joined in one node
    outputs: {x: cylinder.x}            # short names, recorded first
    record: [cylinder.A.p]              # optional: what the CSV holds besides outputs
    simulation: {t_end: 10 s, output_step: 1 ms, rtol: 1e-6}

A subsystem netlist lists the ports it exposes under ``ports: {name: component.port}``;
its ``parameters`` become the subsystem component's parameters.
"""
from __future__ import annotations

import ast
import difflib
import importlib.util
import math
import operator
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .component import REQUIRED, Component, Param, PathParam, lookup
from .errors import NetlistError, Problems
from .units import ANY, UnitError, to_si


# -- YAML with line numbers ---------------------------------------------------------------
class Node:
    """A YAML value with its line (1-based)."""
    __slots__ = ("value", "line")

    def __init__(self, value, line):
        self.value, self.line = value, line


def _convert(node, file, problems):
    line = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Node] = {}
        for knode, vnode in node.value:
            key = _convert(knode, file, problems).value
            if not isinstance(key, (str, int, float)):
                problems.add("a key must be a plain name", file, knode.start_mark.line + 1)
                continue
            key = str(key)
            if key in out:
                problems.add(f"'{key}' is given twice (the first is on line {out[key].line})",
                             file, knode.start_mark.line + 1, hint="names must be unique")
            out[key] = _convert(vnode, file, problems)
            out[key].line = knode.start_mark.line + 1
        return Node(out, line)
    if isinstance(node, yaml.SequenceNode):
        return Node([_convert(n, file, problems) for n in node.value], line)
    value = yaml.SafeLoader("").construct_object(node, deep=True)
    return Node(value, line)


def parse_yaml(text: str, file: str | None) -> Node:
    problems = Problems()
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise NetlistError(f"YAML syntax error: {getattr(exc, 'problem', None) or exc}",
                           file=file, line=(mark.line + 1) if mark else None,
                           hint="check indentation, colons and brackets") from None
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
        try:
            tree = ast.parse(self.text.replace("$", ""), mode="eval")
        except SyntaxError:
            raise ValueError(f"cannot read the expression '{self.text}'") from None
        for n in ast.walk(tree):
            ok = (isinstance(n, (ast.Expression, ast.Name, ast.Load, ast.BinOp, ast.UnaryOp))
                  or type(n) in _OPS
                  or (isinstance(n, ast.Constant) and isinstance(n.value, (int, float))
                      and not isinstance(n.value, bool))
                  or (isinstance(n, ast.Call) and isinstance(n.func, ast.Name)
                      and n.func.id in _FUNCS and not n.keywords))
            if not ok:
                raise ValueError(f"'{self.text}': only numbers, $names, + - * / ** and "
                                 f"{', '.join(_FUNCS)} are allowed")
        object.__setattr__(self, "_tree", tree)

    @property
    def refs(self) -> set[str]:
        return {n.id for n in ast.walk(self._tree)
                if isinstance(n, ast.Name) and n.id not in _FUNCS}

    def evaluate(self, values: dict[str, float]) -> float:
        """The value for netlist parameter ``values``; ValueError if it cannot be computed."""
        def ev(n):
            if isinstance(n, ast.Expression):
                return ev(n.body)
            if isinstance(n, ast.Constant):
                return n.value
            if isinstance(n, ast.Name):
                return values[n.id] if n.id in values else _FUNCS[n.id]
            if isinstance(n, ast.BinOp):
                return _OPS[type(n.op)](ev(n.left), ev(n.right))
            if isinstance(n, ast.UnaryOp):
                return _OPS[type(n.op)](ev(n.operand))
            return _FUNCS[n.func.id](*[ev(a) for a in n.args])
        try:
            return float(ev(self._tree))
        except (ArithmeticError, ValueError, TypeError) as exc:
            raise ValueError(f"'{self.text}' cannot be evaluated: {exc}") from None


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


@dataclass
class Connection:
    ends: list[tuple[str, str]]          # (component, port)
    loc: Loc = field(default_factory=Loc)


@dataclass
class NetParam:
    value: Any                           # SI float or Expr
    loc: Loc = field(default_factory=Loc)
    doc: str = ""


class Netlist:
    """A validated netlist: the input of :func:`sepp_net.compile`.

    Built by :func:`load` from YAML or by hand::

        net = Netlist("tank")
        net.add("src", "pneumatic.PressureSource", p="8 bar")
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
        self.record_lines: list[int | None] = []
        self.simulation: dict[str, float] = {}
        self.ports: dict[str, tuple[str, str]] = {}      # exposed ports of a subsystem
        self.sim_lines: dict[str, int] = {}
        # relative file parameters (PathParam) are relative to this folder
        self.base_dir = Path(file).parent if file else Path.cwd()
        self.source_files: list[Path] = []   # files read: netlist, subsystems, imports

    # -- building by hand ------------------------------------------------------------------
    def add(self, name: str, type: str, _loc: Loc | None = None, **values) -> ComponentSpec:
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

    def parameter(self, name: str, value, doc: str = "") -> None:
        self.parameters[name] = NetParam(_param_value(value), Loc(self.file), doc)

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
        for key, decl in params.items():
            if key not in spec.values and key not in raw and decl.default is REQUIRED:
                problems.add(f"{type_name} needs parameter '{key}' [{decl.unit}]", loc.file,
                             loc.line, name, decl.doc or None)
        self.components[name] = spec
        return spec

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


def _component_value(decl: Param, raw):
    if decl.structural:
        if isinstance(raw, list):
            return [to_si(v, decl.unit) if isinstance(v, str) and decl.unit != "1" else v
                    for v in raw]
        return raw
    if _is_expr(raw):
        return Expr(raw)
    if isinstance(raw, list):
        raise ValueError("expected one number or quantity, got a list")
    return to_si(raw, decl.unit)


# -- loading ------------------------------------------------------------------------------
_TOP_KEYS = ("name", "description", "imports", "parameters", "components", "connections",
             "outputs", "inputs", "record", "simulation", "ports",
             "measured")        # read by the diagnosis: sepp_net/calibrate/measure.py
_SIM_KEYS = {"t_end": "s", "output_step": "s", "rtol": "1", "atol": "1", "max_step": "s"}


def _read(path: Path) -> str:
    try:
        return path.read_text()
    except FileNotFoundError:
        raise NetlistError("netlist file not found", file=str(path), line=None,
                           hint="check the path") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise NetlistError(f"cannot read the netlist: {exc}", file=str(path)) from None


def load(path: str | Path, _stack: tuple = ()) -> Netlist:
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
    net = Netlist(str(plain(top.get("name", Node(path.stem, 1)))),
                  str(plain(top.get("description", Node("", 1)))), file)
    net.base_dir = path.parent

    imports = top.get("imports")
    for node in (imports.value if imports and isinstance(imports.value, list) else
                 ([imports] if imports else [])):
        _import_file(path.parent / str(node.value), file, node.line, problems)
        net.source_files.append(path.parent / str(node.value))

    params = top.get("parameters")
    if params is not None:
        if not isinstance(params.value, dict):
            problems.add("'parameters' must be a mapping name: value", file, params.line)
        else:
            for key, node in params.value.items():
                try:
                    net.parameters[key] = NetParam(_param_value(plain(node)), Loc(file, node.line))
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
            if "." in name:
                problems.add(f"component name '{name}' must not contain '.'", file, node.line)
                continue
            if not isinstance(node.value, dict) or "type" not in node.value:
                problems.add("a component needs a 'type:'", file, node.line, name,
                             "e.g. {type: pneumatic.Orifice, area: 7 mm^2}")
                continue
            raw = dict(node.value)
            type_name = str(raw.pop("type").value)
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
                ends = [net._resolve_ref(e.value, loc, problems) for e in node.value]
                net.connections.append(Connection(ends, loc))

    outs = top.get("outputs")
    if outs is not None:
        if not isinstance(outs.value, dict):
            problems.add("'outputs' must be a mapping alias: component.variable", file, outs.line)
        else:       # the netlist's own outputs first, then those of its subsystems
            own = {alias: (str(node.value), Loc(file, node.line))
                   for alias, node in outs.value.items()}
            net.outputs = {**own, **{k: v for k, v in net.outputs.items() if k not in own}}
    ins = top.get("inputs")        # signal inputs of an exported FMU (docs/fmu.md)
    if ins is not None:
        if not isinstance(ins.value, dict):
            problems.add("'inputs' must be a mapping alias: component.param", file, ins.line)
        else:
            for alias, node in ins.value.items():
                target = str(node.value)
                comp, _, pname = target.rpartition(".")
                decl = net.components[comp].cls.of_kind("param").get(pname) \
                    if comp in net.components else None
                if decl is None or decl.structural:
                    problems.add(f"input '{alias}': '{target}' is not a numeric parameter of "
                                 "a component", file, node.line,
                                 hint="e.g. inputs: {u_ref: ref.k} with ref a signal.Constant")
                    continue
                net.inputs[alias] = (target, Loc(file, node.line))
    rec = top.get("record")
    if rec is not None:
        if isinstance(rec.value, list):
            net.record = [str(n.value) for n in rec.value]
            net.record_lines = [n.line for n in rec.value]
        else:
            problems.add("'record' must be a list of variables", file, rec.line,
                         hint="record: [cylinder.A.p, valve.s]")
    ports = top.get("ports")
    if ports is not None and isinstance(ports.value, dict):
        for pname, node in ports.value.items():
            end = net._resolve_ref(str(node.value), Loc(file, node.line), problems)
            net.ports[pname] = end
    sim = top.get("simulation")
    if sim is not None and isinstance(sim.value, dict):
        for key, node in sim.value.items():
            if key not in _SIM_KEYS:
                close = difflib.get_close_matches(key, _SIM_KEYS, n=1)
                problems.add(f"unknown simulation setting '{key}'", file, node.line,
                             hint=f"did you mean '{close[0]}'?" if close else
                             f"allowed: {', '.join(_SIM_KEYS)}")
                continue
            try:
                net.simulation[key] = to_si(plain(node), _SIM_KEYS[key])
                net.sim_lines[key] = node.line
            except UnitError as exc:
                problems.add(f"simulation '{key}': {exc}", file, node.line)
    problems.raise_if_any()
    return net


def _import_file(path: Path, file, line, problems):
    if not path.is_file():
        problems.add(f"imported file '{path}' not found", file, line,
                     hint="imports are relative to the netlist's folder")
        return
    modname = f"sepp_net_user_{abs(hash(str(path.resolve())))}"
    if modname in sys.modules:
        return
    spec = importlib.util.spec_from_file_location(modname, path)
    module = importlib.util.module_from_spec(spec)
    try:
        sys.modules[modname] = module
        spec.loader.exec_module(module)
    except Exception as exc:  # the user's code: report, don't crash
        sys.modules.pop(modname, None)
        problems.add(f"importing '{path}' failed: {type(exc).__name__}: {exc}", file, line)


def _add_subsystem(net: Netlist, name, raw: dict[str, Node], loc, path: Path, stack, problems):
    """Flatten another netlist into ``net`` under the prefix ``name.``."""
    fnode = raw.pop("file", None)
    if fnode is None:
        problems.add("a subsystem needs 'file:'", loc.file, loc.line, name,
                     "e.g. {type: subsystem, file: axis.yaml}")
        return
    sub_path = (path.parent / str(fnode.value)).resolve()
    if not sub_path.is_file():
        problems.add(f"subsystem file '{fnode.value}' not found", loc.file, fnode.line, name,
                     f"the path is relative to the folder of {Path(path).name} ({path.parent})")
        return
    if sub_path in stack:
        problems.add(f"subsystem '{sub_path.name}' includes itself", loc.file, fnode.line, name)
        return
    try:
        sub = load(sub_path, stack + (path.resolve(),))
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
                               lambda m: "$" + _qual(prefix + m.group(1)), value.text))
        return value

    for key, p in sub.parameters.items():
        if key in raw:
            try:
                value = _param_value(plain(raw[key]))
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
            net.parameters[_qual(prefix + key)] = NetParam(value, Loc(loc.file, raw[key].line))
        else:
            net.parameters[_qual(prefix + key)] = NetParam(requalify(p.value), p.loc, p.doc)
    for cname, spec in sub.components.items():
        spec.name = rename(cname)
        spec.values = {k: requalify(v) for k, v in spec.values.items()}
        net.components[spec.name] = spec
    for conn in sub.connections:
        net.connections.append(Connection([(rename(c), p) for c, p in conn.ends], conn.loc))
    for alias, (target, oloc) in sub.outputs.items():
        net.outputs[prefix + alias] = (prefix + target, oloc)
    for pname, (c, p) in sub.ports.items():
        net.ports[prefix + pname] = (rename(c), p)


def _qual(name: str) -> str:
    """A dotted subsystem parameter name as a $-name usable in expressions."""
    return name.replace(".", "__")

