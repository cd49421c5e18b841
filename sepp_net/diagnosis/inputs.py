"""What :func:`sepp_net.diagnose` accepts as the model: a netlist path, a :class:`Netlist`
or a :class:`Model` (the data: :func:`.data.measured`).

A Netlist or a Model stands for the netlist file it was loaded from: the diagnosis
edits and writes that file's document. One built in Python (no file) or changed since
it was loaded is refused with a UserError that says so, never diagnosed as something
else.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import UserError
from ..netlist import Netlist, load


def netlist_file(model_or_netlist) -> Path:
    """The netlist file to diagnose: a path as given, or the file a Netlist or a Model's
    netlist was loaded from, unchanged since."""
    if isinstance(model_or_netlist, (str, Path)):
        return Path(model_or_netlist)
    net = getattr(model_or_netlist, "netlist", model_or_netlist)
    net = getattr(net, "compiled_from", None) or net    # a Model's: before the node rule
    if not isinstance(net, Netlist):
        raise UserError(f"diagnose: the model is a netlist path, a Netlist or a Model, not "
                        f"{type(model_or_netlist).__name__}")
    if not net.file or not Path(net.file).is_file():
        raise UserError(f"diagnose: netlist '{net.name}' was not loaded from a file (the "
                        "diagnosis edits and writes the netlist's file: save the netlist "
                        "as YAML and give its path)")
    if _summary(load(net.file)) != _summary(net):
        raise UserError(f"diagnose: netlist '{net.name}' was changed after it was loaded "
                        f"from {net.file} (the diagnosis reads the file: save the changed "
                        "netlist and give its path)")
    return Path(net.file)


def _summary(net: Netlist) -> tuple:
    """What a change of a netlist in Python would change: components with their values,
    connections, netlist parameters, outputs, simulation settings, record."""
    comps = sorted((n, c.type, sorted((k, repr(v)) for k, v in c.values.items()))
                   for n, c in net.components.items())
    params = sorted((k, repr(p.value)) for k, p in net.parameters.items())
    return (comps, [c.ends for c in net.connections], params,
            sorted((k, v[0]) for k, v in net.outputs.items()),
            sorted(net.simulation.items()), net.record)
