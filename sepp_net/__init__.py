"""sepp-net: acausal component networks for electro-pneumatic servo systems.

    import sepp_net
    net = sepp_net.load("netlists/closed_loop.yaml")   # raises NetlistError on mistakes
    model = sepp_net.compile(net)                        # compiles once
    res = model.simulate(t_end=5.0, params={"kp": 8})    # no recompilation
    d = sepp_net.diagnose(model, "measured.csv")         # a Diagnosis: d.verdict, d.added
"""
from .component import (Component, Discrete, Input, Output, Param, Part, Port, State, Var,
                        lookup, register)
from .errors import NetlistError, SolverError
from .netlist import Netlist, load, load_document
from .result import Result
from .simulate import Model, compile

__all__ = ["Component", "Port", "Input", "Output", "Param", "State", "Var", "Part", "Discrete",
           "register",
           "lookup", "Netlist", "load", "load_document", "compile", "Model", "Result",
           "NetlistError", "SolverError", "diagnose", "Diagnosis"]
__version__ = "0.1.0"

def __getattr__(name):
    """``diagnose`` and ``Diagnosis``, imported on first use (PEP 562): a script that
    only simulates does not import the diagnosis engine."""
    if name == "diagnose":
        from .diagnosis.diagnose import diagnose as value
    elif name == "Diagnosis":
        from .diagnosis.diagnosis import Diagnosis as value
    else:
        raise AttributeError(f"module 'sepp_net' has no attribute '{name}'")
    globals()[name] = value
    return value
