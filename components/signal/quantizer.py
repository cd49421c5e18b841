"""Quantizer: the staircase of an encoder or an analogue-to-digital converter."""
from __future__ import annotations

import casadi as ca

from sepp_net.component import Param

from .blocks import SISO


class Quantizer(SISO, type_name="signal.Quantizer"):
    """Mid-tread quantizer ``y = q·round(u/q)`` (round half up: ``q·floor(u/q + 1/2)``).

    The reading of an encoder of resolution q or of an ADC whose least significant bit
    is q, as a controller sees it. The staircase is exact: the output is always a
    multiple of q, and it jumps by q where u crosses (k + 1/2)·q. The jumps are not
    located as events: the integrator steps through them, as Simulink's variable-step
    solvers do through its Quantizer block (docs/design_notes.md, "Sensor
    quantisation"). Source: Simulink Quantizer block (``y = q·round(u/q)``); Widrow &
    Kollár, "Quantization Noise" (2008), §1.2. Reference test: a ramp is rounded to the
    nearest multiple of q, and over many steps its error has mean 0 and mean square
    q²/12 (tests/test_diagnosis_quantisation.py).
    """
    q = Param("*", default=1.0, min=0, min_open=True, doc="quantisation step (the unit of u)")

    def output(self):
        return self.q * ca.floor(self.u / self.q + 0.5)
