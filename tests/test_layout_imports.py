"""sepp_net's modules import each other without cycles, each imports on its own, and the
layers look down: no module outside ``sepp_net.cli`` (core or library) imports the command.

The graph is read from the source (every ``import`` of a sepp_net module, at module level
or deferred inside a function, and every ``importlib.import_module("...")`` or
``__import__("...")`` of a literal name): a cycle there is a design fault even when Python
happens to resolve it, because importing one module then depends on which was imported
first. A string import the graph cannot read (a name computed at run time) is refused.
An ``if TYPE_CHECKING:`` block is not an import (it never runs: annotations only). The
library (``components/``, installed as ``sepp_net.components``) is part of the graph.
"""
import ast
import subprocess
import sys
from pathlib import Path

import networkx as nx

import sepp_net

ROOT = Path(sepp_net.__file__).resolve().parent
LIBRARY = ROOT.parent / "components"          # the package sepp_net.components
STRING_IMPORTS = ("importlib.import_module", "import_module", "__import__")


def module_name(path: Path) -> str:
    if path.is_relative_to(LIBRARY):
        parts = ["sepp_net", "components", *path.relative_to(LIBRARY).with_suffix("").parts]
    else:
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def absolute(base: str, level: int, package: str) -> str:
    """The absolute name of ``from <level dots><base> import``, in ``package``."""
    if not level:
        return base
    pkg = package.split(".")
    pkg = pkg[:len(pkg) - level + 1]
    return ".".join(pkg + ([base] if base else []))


def string_imports(tree, package: str):
    """(line, name or None) of every importlib.import_module / __import__ call: the
    absolute module name when it is a literal, None when computed at run time."""
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Call) and ast.unparse(node.func) in STRING_IMPORTS):
            continue
        args = list(node.args) + [k.value for k in node.keywords if k.arg == "package"]
        if not args or not (isinstance(args[0], ast.Constant) and isinstance(args[0].value, str)):
            yield node.lineno, None
            continue
        name = args[0].value
        level = len(name) - len(name.lstrip("."))
        if level and len(args) > 1 and isinstance(args[1], ast.Constant):
            package = args[1].value
        yield node.lineno, absolute(name.lstrip("."), level, package)


def imports_of(path: Path, deferred: bool) -> set[str]:
    """The sepp_net modules ``path`` imports (its package __init__ files excluded)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):                  # drop the annotation-only imports
        if isinstance(node, ast.If) and ast.unparse(node.test).endswith("TYPE_CHECKING"):
            node.body = []
    nodes = ast.walk(tree) if deferred else tree.body
    out = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom):
            base = absolute(node.module or "", node.level, package)
            if not base.startswith("sepp_net"):
                continue
            for alias in node.names:     # 'from . import x' may name a module
                sub = f"{base}.{alias.name}"
                out.add(sub if sub in MODULES else base)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("sepp_net"))
    if deferred:
        out.update(m for _, m in string_imports(tree, package) if m)
    return {m for m in out if m in MODULES and m != name}


FILES = sorted([p for p in ROOT.rglob("*.py") if "components" not in p.relative_to(ROOT).parts]
               + list(LIBRARY.rglob("*.py")))
MODULES = {module_name(p) for p in FILES}


def graph(deferred: bool) -> nx.DiGraph:
    g = nx.DiGraph()
    for p in FILES:
        for m in imports_of(p, deferred):
            g.add_edge(module_name(p), m)
    return g


def test_no_import_cycle_at_module_level():
    cycles = list(nx.simple_cycles(graph(deferred=False)))
    assert cycles == [], cycles


def test_no_import_cycle_with_deferred_imports():
    """Also through imports inside functions, the graph of sepp_net has no cycle."""
    g = graph(deferred=True)
    cycles = list(nx.simple_cycles(g))
    assert cycles == [], cycles


def test_the_core_modules_import_alone_in_a_fresh_interpreter():
    """Each core module is importable first (no order-dependent partial imports)."""
    core = ["sepp_net.names", "sepp_net.units", "sepp_net.dimensions", "sepp_net.component",
            "sepp_net.netlist", "sepp_net.values", "sepp_net.compiler", "sepp_net.simulate"]
    code = ";".join(f"import {m}" for m in core)
    procs = [subprocess.Popen([sys.executable, "-c", c], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)     # side by side
             for c in [f"import {m}" for m in core] + [code]]
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err


def test_string_imports_are_followed():
    """The graph reads ``importlib.import_module("...")`` and ``__import__("...")`` as
    imports (absolute and relative names): a file of such calls gets those edges."""
    tree = ast.parse("import importlib\n"
                     "def f():\n"
                     "    importlib.import_module('sepp_net.units')\n"
                     "    importlib.import_module('.fit', 'sepp_net.diagnosis')\n"
                     "    __import__('sepp_net.errors')\n")
    found = {m for _, m in string_imports(tree, "sepp_net.cli")}
    assert found == {"sepp_net.units", "sepp_net.diagnosis.fit", "sepp_net.errors"}


def test_every_string_import_names_its_module():
    """No import_module / __import__ of a name computed at run time (the graph could not
    see it, and a cycle could hide behind it)."""
    computed = []
    for p in FILES:
        name = module_name(p)
        package = name if p.name == "__init__.py" else name.rpartition(".")[0]
        computed += [f"{p}:{line}" for line, m in string_imports(ast.parse(p.read_text()),
                                                                 package) if m is None]
    assert computed == []


def test_nothing_below_the_command_imports_it():
    """No module outside sepp_net.cli (core or library) imports the command package,
    at module level, deferred or by a string: the layers look down."""
    g = graph(deferred=True)
    up = sorted((a, b) for a, b in g.edges
                if b.startswith("sepp_net.cli") and not a.startswith("sepp_net.cli"))
    assert up == []
    assert any(b.startswith("sepp_net.cli.") for _, b in g.edges)   # the graph sees cli
