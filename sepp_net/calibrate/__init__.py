"""Model-vs-measurement diagnosis (docs/diagnosis.md).

The effect declaration API, for component libraries and users' own effects::

    from sepp_net.calibrate import Effect, EffectParam
"""
from .effect import (NETLIST, Effect, EffectError, EffectParam, Placement, members,
                     reroute, signal_player, unique_name)
from .measure import sensors

__all__ = ["NETLIST", "Effect", "EffectError", "EffectParam", "Placement", "members",
           "reroute", "sensors", "signal_player", "unique_name"]
