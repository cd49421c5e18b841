"""FMI 2.0 export of a compiled model: Model Exchange and Co-Simulation (docs/fmu.md).

``export_fmu(model, "model.fmu")`` (or ``sepp-net export NETLIST -o model.fmu``) writes
an FMU whose binary is compiled from the CasADi C code of the model's DAE, its outputs and
its initial values, with a C wrapper implementing the FMI 2.0 Model Exchange and
Co-Simulation interfaces and the embedded solver of
Co-Simulation (``c/fmu.c``). Modules:

* :mod:`.params` -- which parameters are tunable, calculated, or inputs;
* :mod:`.layout` -- the FMU's variables, value references and CasADi Functions;
* :mod:`.description` -- modelDescription.xml;
* :mod:`.build` -- code generation, compilation and the zip file.

The FMI 2.0 headers in ``c/`` are the Modelica Association's (2-Clause BSD License, as
stated in each of them), copied unchanged.
"""
from __future__ import annotations

from .build import export_fmu

__all__ = ["export_fmu"]
