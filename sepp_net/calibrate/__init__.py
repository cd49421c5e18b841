"""Model-vs-measurement diagnosis (docs/diagnosis.md).

A diagnosis is run by ``sepp_net.diagnose(model_or_netlist, data, ...)``, which returns a
:class:`~.diagnosis.Diagnosis` (not imported here: the effect API below stays light).
The effect declaration API, for component libraries and users' own effects::

    from sepp_net.calibrate import Effect, EffectParam
"""
from .effect import (NETLIST, Effect, EffectError, EffectParam, Placement, members,
                     reroute, signal_player, unique_name)
from .measure import sensors

__all__ = ["NETLIST", "Effect", "EffectError", "EffectParam", "Placement", "members",
           "reroute", "sensors", "signal_player", "unique_name"]
