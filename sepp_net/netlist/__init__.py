"""The netlist: YAML -> validated :class:`Netlist`; every component, parameter and connection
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

The modules: :mod:`.read` (YAML with lines), :mod:`.expr` (``$`` expressions),
:mod:`.model` (:class:`Netlist` and its specs), :mod:`.load` (text -> validated model),
:mod:`.edit` (the edit methods of a Netlist: they change its text and validate it again)
and :mod:`.write` (a Netlist as YAML; a user's comments and layout kept).
"""

from .expr import Expr
from .load import SIM_DEFAULTS, import_parts, load, load_document, load_text
from .model import (ComponentSpec, Connection, Import, Loc, NetParam, Netlist, PartRef,
                    net_param)
from .read import Node, parse_yaml, plain

__all__ = ["Expr", "SIM_DEFAULTS", "import_parts", "load", "load_document", "load_text",
           "ComponentSpec",
           "Connection", "Import", "Loc", "NetParam", "Netlist", "PartRef", "net_param",
           "Node", "parse_yaml", "plain"]
