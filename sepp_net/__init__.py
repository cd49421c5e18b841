"""sepp-net: acausal component networks for electro-pneumatic servo systems.

    import sepp_net
    net = sepp_net.load("netlists/closed_loop.yaml")   # raises NetlistError on mistakes
    model = sepp_net.compile(net)                        # compiles once
    res = model.simulate(t_end=5.0, params={"kp": 8})    # no recompilation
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
           "NetlistError", "SolverError"]
__version__ = "0.1.0"
