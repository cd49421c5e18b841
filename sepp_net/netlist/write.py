"""Writing a netlist: :meth:`Writing.to_yaml` and :meth:`Writing.write`.

A netlist read from YAML is written as its text (edited by :mod:`.edit`), so loading
what was written gives the same model and the user's comments and layout stay. A
netlist built by hand in Python is written in the compact style of the library's
netlists: block style at the top level, one line per component, connection and output.
Files a netlist names relative to its folder (``imports:``, a subsystem's ``file:``, a
file parameter such as a table's CSV) are rewritten relative to the folder the text is
written to, so a netlist written elsewhere still finds them.
"""
from __future__ import annotations

import os
import textwrap
from pathlib import Path

import yaml

from ..units import P_ATM
from .edit import Text, flow, scalar
from .expr import Expr


class Writing:
    """The writers of a :class:`~.model.Netlist`."""

    def to_yaml(self, *, header: str = "", folder: str | Path | None = None) -> str:
        """The netlist as YAML text; ``header``: comment lines put first; ``folder``: the
        folder the text is for (relative file names rewritten; None: as written, relative
        to the netlist's own folder)."""
        text = self.source if self.source is not None else _generated(self)
        if folder is not None:
            text = _relocated(self, text, Path(folder))
        if header:
            text = "".join(f"# {h}".rstrip() + "\n" for h in header.splitlines()) + text
        return text

    def write(self, path: str | Path, *, header: str = "") -> None:
        """Write :meth:`to_yaml` to ``path`` (through a temporary file and a rename)."""
        from ..outputs import write_atomic
        write_atomic(path, self.to_yaml(header=header, folder=Path(path).parent))


# -- file names --------------------------------------------------------------------------
def _file_nodes(net, t: Text) -> list[tuple]:
    """The keys of every file name the netlist's text ``t`` writes."""
    from ..component import PathParam
    imports = t.get("imports")
    found = [("imports",)] if isinstance(imports, yaml.ScalarNode) else \
        [("imports", i) for i in range(len(getattr(imports, "value", None) or []))]
    for name, type_name in net.top_level.items():
        if type_name == "subsystem":
            found.append(("components", name, "file"))
            continue
        spec = net.components[name]
        found += [("components", name, key) for key, decl in spec.cls.of_kind("param").items()
                  if isinstance(decl, PathParam) and key in spec.written]
    return found


def _relocated(net, text: str, folder: Path) -> str:
    """``text`` with the netlist's relative file names made relative to ``folder``."""
    base, folder = net.base_dir.resolve(), folder.resolve()
    if base == folder:
        return text
    t = Text(text)
    for keys in _file_nodes(net, t):
        node = t.get(*keys)
        name = str(getattr(node, "value", ""))
        if not name or name.startswith("~") or Path(name).is_absolute():
            continue
        t.replace(node, scalar(os.path.relpath((base / name).resolve(), folder)))
    return t.text


# -- a netlist built by hand -------------------------------------------------------------
def _generated(net) -> str:
    """YAML text of a netlist built in Python (the values as they were given)."""
    doc = {"name": net.name}
    if net.description:
        doc["description"] = net.description
    if net.ambient != P_ATM:
        doc["ambient"] = {"p": net.ambient}
    if net.parameters:
        doc["parameters"] = {k: p.written if p.written is not None else
                             (p.value.text if isinstance(p.value, Expr) else p.value)
                             for k, p in net.parameters.items()}
    doc["components"] = {n: {"type": t, **net.components[n].written}
                         for n, t in net.top_level.items()}
    conns = [list(c.written) or [f"{a}.{b}" for a, b in c.ends] for c in net.connections
             if c.written or all(a in net.top_level for a, _ in c.ends)]
    if conns:
        doc["connections"] = conns
    for key in ("outputs", "inputs"):
        if getattr(net, key):
            doc[key] = {a: t for a, (t, _) in getattr(net, key).items()}
    ports = {p: f"{c}.{port}" for p, (c, port) in net.ports.items() if "." not in p}
    extra = {"ports": ports, "plot": net.plot, "record": net.record,
             "simulation": net.simulation, "measured": net.measured}
    doc.update({k: v for k, v in extra.items() if v})
    return compact(doc)


def compact(doc: dict) -> str:
    """YAML text of a netlist mapping: block style at the top level, one line per
    component, connection and output, like the library netlists."""
    lines = []
    for key, value in doc.items():
        if key == "description" and isinstance(value, str):
            lines.append("description: >")
            lines.extend("  " + ln for ln in textwrap.wrap(" ".join(value.split()),
                                                           width=88) or [""])
        elif isinstance(value, dict) and value:
            lines.append(f"{key}:")
            width = max(len(scalar(k)) for k in value) + 1
            lines.extend(f"  {(scalar(k) + ':').ljust(width)} {flow(v)}" for k, v in value.items())
        elif isinstance(value, list) and value:
            lines.append(f"{key}:")
            lines.extend(f"  - {flow(v)}" for v in value)
        else:
            lines.append(f"{key}: {flow(value)}")
    return "\n".join(lines) + "\n"
