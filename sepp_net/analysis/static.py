"""Static characteristic: a slow triangle of an input parameter against an output.

The input parameter θ (a netlist parameter such as ``u_ref`` or a component parameter
such as ``valve.u_bias``) becomes ``θ(t) = a + (b − a) · tri(t / period)`` by
substitution in the compiled DAE: it rises from ``a`` to ``b`` in half a period and
returns to ``a`` (the corners are breakpoints). The run starts from the steady state at
``θ = a``. With a period long against the system's time constants the curve is the
quasi-static characteristic, and the gap between the rising and falling branches is the
hysteresis (friction, valve overlap: thesis Fig. 5.4, a 0.05 Hz triangle, i.e.
``period = 20 s``).
"""
from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import NetlistError, SolverError
from ..netlist import Expr
from ..result import pandas, write_atomic
from ..simulate import Model
from ._common import InjectedModel, TriangleWave, output_name, sensitivity
from .steady import steady_state
from .sweep import check_spec, resolve_spec


@dataclass
class StaticResult:
    """``u`` (input) and ``y`` (output) against ``time``; ``rising`` marks the samples of
    the rising branches; ``ideal`` is (u, y) of the ideal characteristic, the output the
    input commands, when one was given (``meta["ideal"]`` says how)."""
    time: np.ndarray
    u: np.ndarray
    y: np.ndarray
    rising: np.ndarray
    input: str
    output: str
    units: tuple[str, str] = ("1", "1")
    meta: dict = field(default_factory=dict)
    ideal: tuple[np.ndarray, np.ndarray] | None = None

    def branches(self):
        """((u, y) rising, (u, y) falling) of the last cycle."""
        period = self.meta.get("period")
        t_last = self.time[-1] - period if period else self.time[0]
        last = self.time > t_last + 1e-9 * (period or 1.0)
        if period and t_last <= 0:
            last |= self.time <= 0
        r = last & self.rising
        f = last & ~self.rising
        return (self.u[r], self.y[r]), (self.u[f], self.y[f])

    def hysteresis(self, points: int = 200) -> float:
        """Largest gap in y between the rising and the falling branch of the last cycle,
        on a common grid of u (in output units; 0 for a single-valued characteristic)."""
        (ur, yr), (uf, yf) = self.branches()
        if len(ur) < 2 or len(uf) < 2:
            return float("nan")
        lo = max(ur.min(), uf.min())
        hi = min(ur.max(), uf.max())
        if not hi > lo:
            return float("nan")
        grid = np.linspace(lo, hi, points)[1:-1]
        ir = np.argsort(ur)
        jf = np.argsort(uf)
        return float(np.max(np.abs(np.interp(grid, ur[ir], yr[ir])
                                   - np.interp(grid, uf[jf], yf[jf]))))

    def to_csv(self, path: str | Path | None = None) -> str:
        """``time,<input>,<output>,direction`` (direction +1 rising, -1 falling)."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["time", self.input, self.output, "direction"])
        for t, u, y, r in zip(self.time, self.u, self.y, self.rising):
            w.writerow([f"{t:.10g}", f"{u:.10g}", f"{y:.10g}", "1" if r else "-1"])
        text = buf.getvalue()
        if path is not None:
            write_atomic(path, text)
        return text

    def to_dataframe(self):
        """The columns of :meth:`to_csv` (input, output, direction) indexed by time;
        needs the ``pandas`` extra."""
        pd = pandas()
        return pd.DataFrame({self.input: self.u, self.output: self.y,
                             "direction": np.where(self.rising, 1, -1)},
                            index=pd.Index(self.time, name="time"))

    def plot(self, path=None, *, title: str = ""):
        from .plots import plot_static
        return plot_static(self, path, title)


def commanded(model: Model, ideal, input: str, values, *, params: dict | None = None
              ) -> np.ndarray:
    """The ideal response: the output the input commands at each of ``values`` (SI), from
    ``ideal``: a ``$expression`` of netlist parameters that uses the input
    (``"$u_ref / 25"``: 25 V/m transducer), or a callable ``f(value) -> output``."""
    values = np.asarray(values, dtype=float)
    if callable(ideal):
        return np.array([float(ideal(v)) for v in values])
    text = str(ideal).strip()
    check_spec(model, text, "ideal")
    if "$" not in text or input not in Expr(text).refs:
        raise NetlistError(f"ideal '{ideal}' does not use the input '{input}'",
                           file=model.netlist.file,
                           hint=f"the output the input commands, e.g. '${input} / 25'"
                           if input in model.netlist.parameters else
                           "the input is a component parameter: give the ideal as a "
                           "Python function")
    params = dict(params or {})
    return np.array([float(resolve_spec(model, text, params={**params, input: float(v)}))
                     for v in values])


def static_characteristic(model: Model, input: str, output: str, lo: float, hi: float, *,
                          period: float = 20.0, cycles: int = 1, params: dict | None = None,
                          points_per_period: int = 2000, start_steady: bool = True,
                          rtol: float | None = None, atol: float | None = None,
                          ideal=None) -> StaticResult:
    """Triangle of ``input`` between ``lo`` and ``hi`` (SI) over ``cycles`` periods of
    ``period`` seconds, and ``output`` against it (module docstring). ``ideal``: the
    output the input commands, a ``$expression`` using the input (``"$u_ref / 25"``) or
    a function of it (:func:`commanded`); the figure draws it
    as the ideal line."""
    if not np.isfinite(lo) or not np.isfinite(hi) or lo == hi:
        raise NetlistError(f"static range {lo:g}:{hi:g} must be two different numbers")
    if period <= 0 or cycles < 1:
        raise NetlistError("period must be positive and cycles >= 1")
    params = dict(params or {})
    out_var = output_name(model, output)
    u_ideal = np.linspace(lo, hi, 51)
    y_ideal = None if ideal is None else commanded(model, ideal, input, u_ideal, params=params)
    base = {**params, input: lo}
    _, s = sensitivity(model, input, params=base)
    injected = InjectedModel(model, input, s, TriangleWave())
    x0 = None
    if start_steady:
        try:
            x0 = steady_state(model, params=base, t=0.0).x
            x0 = x0 if len(x0) == model.nx else None
        except SolverError:
            x0 = None
    n = int(cycles * points_per_period)
    grid = np.linspace(0.0, cycles * period, n + 1)
    sim = {k: v for k, v in dict(rtol=rtol, atol=atol).items() if v is not None}
    res = injected.simulate(t_grid=grid, x0=x0, max_step=period / 200.0,
                            params={**base, "~span": hi - lo, "~period": period}, **sim)
    t = res.time
    ph = (t / period + 1e-12) % 1.0
    ph[(ph < 1e-9) & (t > 0.5 * period)] = 1.0      # the end of a cycle closes it
    u = lo + (hi - lo) * (1 - np.abs(2 * ph - 1))
    rising = ph < 0.5
    return StaticResult(t, u, np.asarray(res[out_var]), rising, input, output,
                        (model.unit(input), model.unit(output)),
                        {"period": period, "cycles": cycles, "range": (lo, hi),
                         "steps": res.meta.get("steps"), "model": model.netlist.name,
                         "ideal": None if ideal is None else getattr(ideal, "__name__",
                                                                     str(ideal))},
                        None if y_ideal is None else (u_ideal, y_ideal))
