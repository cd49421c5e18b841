"""Names of netlist parameters of subsystems.

A subsystem ``axis`` flattens its netlist parameter ``kp`` into the parent as the
parameter users write ``axis.kp``; inside ``$expressions`` (which are Python syntax) it is
stored as ``axis__kp``. These two functions are the only translation between the forms.
"""
from __future__ import annotations

SEP = "__"


def internal_name(name: str) -> str:
    """``axis.kp`` -> ``axis__kp`` (the name usable in a ``$expression``)."""
    return name.replace(".", SEP)


def display_name(internal: str) -> str:
    """``axis__kp`` -> ``axis.kp`` (the name users write and see)."""
    return internal.replace(SEP, ".")
