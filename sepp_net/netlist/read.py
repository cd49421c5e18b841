"""YAML with line numbers: every value of a netlist keeps the line it was written on."""
from __future__ import annotations


import yaml

from .. import guard
from ..errors import NetlistError, Problems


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


