"""What a signal source tells the analyses about the signal it makes.

A source declares, next to its parameters, which of them the analyses may read or
drive; the core knows no source type and no parameter name::

    class Wave(Component, type_name="example.Wave"):
        y = Output(...)
        mean, amp, f, t_on = Param("*"), Param("*"), Param("Hz"), Param("s")
        ...
        wave = Harmonic(offset="mean", amplitude="amp", freq="f", start="t_on")

* :class:`Harmonic` -- the source's first output is a sine of frequency ``freq`` and
  amplitude ``amplitude`` about ``offset``, from ``start``: the large-signal frequency
  response (:func:`sepp_net.analysis.frequency.bode_sweep`) sets ``freq`` per point and
  reads the input through ``offset``;
* :class:`StepTime` -- the parameter that is the time of the source's step: the default
  ``t_step`` of :func:`sepp_net.analysis.sweep`'s step metrics.

They have their own kind (``"excitation"``), which the compiler ignores, as it ignores
any declaration kind it does not know (a library's own, like the pneumatic library's
accounts of the air report); read them with :func:`declared`.
"""
from __future__ import annotations

from .component import Declaration


class Excitation(Declaration):
    """Base of the source declarations (kind ``"excitation"``)."""

    kind = "excitation"

    def __get__(self, obj, objtype=None):
        return self                      # a declaration, never a symbol

    def params(self) -> list[str]:
        """The parameter names this declaration refers to."""
        return []

    def __set_name__(self, owner, name):
        super().__set_name__(owner, name)
        for p in self.params():          # a typo fails when the class is defined
            d = getattr(owner, p, None)
            if getattr(d, "kind", None) != "param":
                raise TypeError(f"{owner.__name__}.{name}: '{p}' is not a parameter of "
                                f"{owner.__name__}")


class Harmonic(Excitation):
    """A sine of frequency ``freq`` and amplitude ``amplitude`` about ``offset`` from time
    ``start``: each argument names a parameter of the component (``start`` None: the sine
    starts at t = 0)."""

    def __init__(self, offset: str, amplitude: str, freq: str, start: str | None = None):
        self.offset, self.amplitude, self.freq, self.start = offset, amplitude, freq, start

    def params(self) -> list[str]:
        return [p for p in (self.offset, self.amplitude, self.freq, self.start) if p]


class StepTime(Excitation):
    """``param`` is the time [s] at which the source steps."""

    def __init__(self, param: str):
        self.param = param

    def params(self) -> list[str]:
        return [self.param]


def declared(cls, kind: type[Excitation]) -> Excitation | None:
    """The declaration of type ``kind`` of a component class, or None."""
    return next((d for d in cls.declarations.values() if isinstance(d, kind)), None)
