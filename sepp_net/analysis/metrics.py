"""Step-response metrics of a servo (thesis §5.4, Table 5.2).

Definitions, with ``y0`` the value at the step (the last sample at or before ``t_step``),
``final`` the last sample of the record and ``Δ = final − y0`` the change:

=============  ===========================================================================
``T63``        time from the step until y first reaches ``y0 + 0.632 Δ`` (the thesis's
               time constant *T*; equals τ for a first-order lag)
``T90``        time until y first reaches ``y0 + 0.90 Δ`` (the thesis's rise time *Tr*)
``Td``         delay: time until y first reaches ``y0 + 0.05 Δ``
``Ts``         2 % settling time: time after which ``|y − final| ≤ 0.02 |Δ|`` for good
``overshoot``  ``100 · max(sign(Δ) (y − final)) / |Δ|`` in %, 0 if y never passes final
``final``      the last value of the record
``ss_error``   ``y_ref − final`` (NaN when no ``y_ref`` is given)
=============  ===========================================================================

Times are measured from ``t_step`` and interpolated linearly between samples. The bands
are relative to the *reached* final value (as MATLAB's ``stepinfo`` does), so a
response with a steady-state error still gets a rise time; ``ss_error`` reports the
error itself. A time that is never reached is NaN; a record with no change (Δ = 0) has
NaN times and zero overshoot. Use a record long enough for the response to settle:
``final`` is the last sample, not an extrapolation.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StepMetrics:
    """The step metrics of one response (module docstring): times in s from the step,
    ``overshoot`` in %, ``final`` and ``ss_error`` in the units of y; NaN where a level is
    never reached."""
    T63: float
    T90: float
    Td: float
    Ts: float
    overshoot: float
    final: float
    ss_error: float

    def to_dict(self) -> dict[str, float]:
        """{name: value} in the order of :data:`METRIC_NAMES` (a row of a sweep table)."""
        return dataclasses.asdict(self)


METRIC_NAMES = tuple(f.name for f in dataclasses.fields(StepMetrics))


def _first_crossing(t, d, level):
    """First time where d (increasing-direction, d[0] < level) reaches ``level``."""
    idx = np.nonzero(d >= level)[0]
    if not len(idx):
        return math.nan
    k = int(idx[0])
    if k == 0:
        return float(t[0])
    t0, t1, d0, d1 = t[k - 1], t[k], d[k - 1], d[k]
    if d1 == d0:
        return float(t1)
    return float(t0 + (level - d0) * (t1 - t0) / (d1 - d0))


def step_metrics(t, y, *, t_step: float = 0.0, y_ref: float | None = None,
                 y0: float | None = None, settle: float = 0.02, delay: float = 0.05,
                 t63: float = 0.632, t90: float = 0.90,
                 relative_to: str = "final") -> StepMetrics:
    """Step metrics of the response ``y(t)`` to a step at ``t_step``.

    ``y_ref`` is the commanded final value in the units of ``y`` (for ``ss_error``);
    ``y0`` overrides the value at the step. ``settle`` (0.02), ``delay`` (0.05), ``t63``
    and ``t90`` are the fractions of the change used for Ts, Td, T63 and T90. Returns a
    :class:`StepMetrics` (attributes :data:`METRIC_NAMES`; module docstring for the
    definitions).
    ``relative_to="ref"`` measures the change, the bands and the overshoot against the
    commanded ``y_ref`` instead of the last sample (``Δ = y_ref − y0``; a level never
    reached is NaN): honest for a record that has not settled or settles off target.
    :func:`step_warnings` says when the numbers should not be trusted.

    >>> t = np.linspace(0, 10, 10001); m = step_metrics(t, 1 - np.exp(-t))
    >>> round(m.T63, 3), round(m.T90, 3)    # 0.632 and 0.9 of the reached 1 − e⁻¹⁰
    (1.0, 2.302)
    """
    t = np.asarray(t, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if t.shape != y.shape or len(t) < 2:
        raise ValueError(f"t and y must be 1-D of the same length >= 2 (got {t.shape}, "
                         f"{y.shape})")
    if not np.all(np.diff(t) >= 0):
        raise ValueError("t must be non-decreasing")
    before = np.nonzero(t <= t_step)[0]
    k0 = int(before[-1]) if len(before) else 0
    if y0 is None:
        y0 = float(y[k0])
    final = float(y[-1])
    if relative_to not in ("final", "ref"):
        raise ValueError(f"relative_to must be 'final' or 'ref', not {relative_to!r}")
    if relative_to == "ref" and y_ref is None:
        raise ValueError("relative_to='ref' needs y_ref, the commanded final value")
    target = final if relative_to == "final" else float(y_ref)
    out = dict.fromkeys(METRIC_NAMES, math.nan)
    out["final"] = final
    out["ss_error"] = math.nan if y_ref is None else float(y_ref) - final
    change = target - y0
    tt, yy = t[k0:], y[k0:]
    scale = max(abs(target), abs(y0), 1e-300)
    if not np.isfinite(change) or abs(change) <= 1e-12 * scale:
        out["overshoot"] = 0.0
        return StepMetrics(**out)
    sign = 1.0 if change > 0 else -1.0
    d = sign * (yy - y0)              # rises from ~0 to |change|
    mag = abs(change)
    for key, level in (("T63", t63), ("T90", t90), ("Td", delay)):
        # a level reached between the last sample before the step and the first after
        # it is reached at the step, not before it (no negative times)
        out[key] = max(_first_crossing(tt, d, level * mag) - t_step, 0.0)
    out["overshoot"] = max(0.0, float(np.max(sign * (yy - target)))) / mag * 100.0
    err = np.abs(yy - target)
    band = settle * mag
    outside = np.nonzero(err > band)[0]
    if not len(outside):
        out["Ts"] = max(0.0, float(tt[0]) - t_step)
    else:
        k = int(outside[-1])
        if k + 1 < len(tt):
            e0, e1 = err[k], err[k + 1]
            frac = (e0 - band) / (e0 - e1) if e0 != e1 else 1.0
            out["Ts"] = float(tt[k] + frac * (tt[k + 1] - tt[k])) - t_step
        else:
            out["Ts"] = math.nan if relative_to == "ref" else float(tt[k]) - t_step
    return StepMetrics(**out)


def step_warnings(t, y, *, t_step: float = 0.0, y_ref: float | None = None,
                  settle: float = 0.02, tail: float = 0.1) -> list[str]:
    """Why the :func:`step_metrics` of ``y(t)`` may mislead, one sentence each (empty:
    none found):

    * **not a step response** — after ``t_step`` y spans more than three times its net
      change (a sine, a square wave or a returning pulse: the overshoot of a change near
      zero is meaningless);
    * **not settled** — over the last ``tail`` (10 %) of the record after the step, y
      moves by more than the ``settle`` band of the change (a limit cycle, a drift): the
      bands are relative to a last sample that is not a steady value;
    * **off target** — with ``y_ref``, the last sample misses it by more than the band.
    """
    t = np.asarray(t, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    after = t >= t_step
    tt, yy = t[after], y[after]
    if len(tt) < 2:
        return ["no samples after the step: extend the record past t_step"]
    before = np.nonzero(t <= t_step)[0]
    y0 = float(y[before[-1]]) if len(before) else float(y[0])
    change = float(yy[-1]) - y0
    span = float(np.max(yy) - np.min(yy))
    out = []
    if abs(change) <= 1e-12 * max(abs(y0), abs(float(yy[-1])), 1e-300):
        out.append(f"no change after the step: y is {y0:.4g} at t = {t_step:g} s and at "
                   "the end, so the times are NaN; if y jumps at t_step itself, give a "
                   "t_step just before the jump")
    if span > 3 * abs(change):
        out.append(f"not a step response: after t = {t_step:g} s y spans {span:.4g} but "
                   f"changes by {change:.4g} in all (a periodic or returning input?); "
                   "overshoot and times are relative to that net change")
    last = tt >= tt[-1] - tail * (tt[-1] - tt[0])
    moving = float(np.ptp(yy[last]))
    if abs(change) > 0 and moving > settle * abs(change):
        out.append(f"not settled: y moves by {moving:.4g} over the last "
                   f"{tail * (tt[-1] - tt[0]):.4g} s ({100 * moving / abs(change):.3g} % of "
                   "the change): the last sample is not a steady value; make the record "
                   "longer, or measure against the reference (relative_to='ref')")
    if y_ref is not None:
        band = settle * abs(float(y_ref) - y0)
        if abs(float(y_ref) - yy[-1]) > band:
            out.append(f"off target: the last value {yy[-1]:.4g} misses the reference "
                       f"{float(y_ref):.4g} by more than the {100 * settle:g} % band")
    return out
