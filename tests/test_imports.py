"""sepp_net's modules import each other without cycles, and each imports on its own.

The graph is read from the source (every ``import`` of a sepp_net module, at module level
or deferred inside a function): a cycle there is a design fault even when Python happens
to resolve it, because importing one module then depends on which was imported first.
An ``if TYPE_CHECKING:`` block is not an import (it never runs: annotations only).
"""
import ast
import subprocess
import sys
from pathlib import Path

import networkx as nx

import sepp_net

ROOT = Path(sepp_net.__file__).resolve().parent


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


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
            base = node.module or ""
            if node.level:
                pkg = package.split(".")
                pkg = pkg[:len(pkg) - node.level + 1]
                base = ".".join(pkg + ([base] if base else []))
            if not base.startswith("sepp_net"):
                continue
            for alias in node.names:     # 'from . import x' may name a module
                sub = f"{base}.{alias.name}"
                out.add(sub if sub in MODULES else base)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("sepp_net"))
    return {m for m in out if m in MODULES and m != name}


FILES = sorted(p for p in ROOT.rglob("*.py") if "components" not in p.relative_to(ROOT).parts)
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
