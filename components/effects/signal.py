"""A measured signal played into a netlist (``sepp-net diagnose --drive``)."""
from __future__ import annotations

from sepp_net.diagnosis import signal_player


@signal_player
def table(t, y) -> tuple[dict, str]:
    """A linear ``signal.Table`` through the samples (t_i, y_i), 9 significant digits."""
    return ({"type": "signal.Table", "method": "linear",
             "t": [float(f"{v:.9g}") for v in t],
             "values": [float(f"{v:.9g}") for v in y]}, "y")
