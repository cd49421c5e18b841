"""Localise model-vs-measurement disagreement: where, in which regime, in what pattern.

Input: the normalised residuals ``r_s(t) = (measured - simulated) / sigma_s`` of the
nominal model (note the sign: positive = the measurement is above the model).

* **Regimes** come from the measured position (the first compared signal in metres;
  else the simulated one): *moving* when the smoothed speed exceeds
  max(2 mm/s, 2 % of the peak speed), else *at rest*; *extending* / *retracting* by the
  sign of the speed; *near an end stop* within 2 % of the travel of a component
  that declares one (:func:`travel`) from its ends.
* **Segments**: the data are cut into regime segments (holds and motions, at least
  0.15 s). A segment of a signal is a finding when the RMS of its residual smoothed
  over 0.1 s exceeds 3 noise standard deviations. Each finding has its regime, mean
  difference (SI), share of the signal's squared residual, and patterns: an offset at
  rest (judged on the last 60 % of the hold: steady-state position error, pressure
  offset, command offset), a drift at rest, a delay (cross-correlation lag while
  moving), slower or faster slopes (regression of the measured on the simulated rate
  while moving), an oscillation (residual about its 0.3 s moving average).
* **Features** aggregate the windows into strengths (in noise standard deviations)
  used to order the candidate effects (:func:`order_candidates`): effects list the
  features they explain in ``Effect.hints``.
"""
from __future__ import annotations

import numpy as np


def _movavg(y, n):
    if n <= 1:
        return np.asarray(y, float)
    k = np.ones(int(n)) / int(n)
    pad = int(n) // 2
    yp = np.pad(y, (pad, int(n) - 1 - pad), mode="edge")
    return np.convolve(yp, k, mode="valid")


def _runs(mask):
    """(start, stop) index pairs of True runs (stop exclusive)."""
    m = np.concatenate([[False], np.asarray(mask, bool), [False]])
    d = np.diff(m.astype(int))
    return list(zip(np.where(d == 1)[0], np.where(d == -1)[0]))


def _fmt(value, unit):
    if unit == "m":
        return f"{value * 1e3:.3g} mm"
    if unit == "Pa":
        return f"{value * 1e-5:.3g} bar"
    if unit == "m/s":
        return f"{value * 1e3:.3g} mm/s"
    return f"{value:.3g}" if unit in ("1", "") else f"{value:.3g} {unit}"


def travel(model) -> float | None:
    """The length of travel of the first component of ``model``'s netlist that declares
    one, or None.

    A component class declares its geometry with the class attribute ``travel``: the
    name of the parameter that is the length of its travel, its position running from 0
    (one end stop) to that length (the other).
    """
    values = model.parameters
    for name, spec in model.netlist.components.items():
        param = getattr(spec.cls, "travel", None)
        if isinstance(param, str) and f"{name}.{param}" in values:
            return float(values[f"{name}.{param}"])
    return None


def regimes(exp, res, travel: float | None = None):
    """Boolean masks over the data grid: moving, rest, extending, retracting, near_stop
    (within 2 % of ``travel`` from 0 or from ``travel``)."""
    t = exp.data.time
    pos = None
    for s in exp.signals:
        if exp.units.get(s, res.unit(s)) == "m":
            pos = s
            break
    if pos is None:
        for a in res.aliases:
            if res.unit(a) == "m":
                pos = a
                break
    n = len(t)
    if pos is None:
        z = np.zeros(n, bool)
        return {"moving": z, "rest": ~z, "extending": z, "retracting": z, "near_stop": z,
                "position": None}
    x = exp.data.columns[pos] if pos in exp.data.columns else np.asarray(res[pos])
    dt = float(np.median(np.diff(t)))
    xs = _movavg(x, max(1, round(0.05 / dt)))
    v = np.gradient(xs, t)
    vmax = float(np.percentile(np.abs(v), 99)) if n > 10 else 0.0
    vth = max(2e-3, 0.02 * vmax)
    moving = np.abs(v) > vth
    # fill short rests / moves (< 0.1 s) to avoid chatter
    m = max(1, round(0.1 / dt))
    moving = _movavg(moving.astype(float), m) > 0.5
    near = np.zeros(n, bool)
    if travel:
        near = (x < 0.02 * travel) | (x > 0.98 * travel)
    return {"moving": moving, "rest": ~moving, "extending": moving & (v > 0),
            "retracting": moving & (v < 0), "near_stop": near, "position": pos,
            "speed": v}


def _regime_name(reg, a, b):
    frac = {k: float(np.mean(reg[k][a:b])) for k in ("moving", "rest", "extending",
                                                       "retracting", "near_stop")}
    if frac["near_stop"] > 0.5:
        name = "near an end stop"
        name += ", at rest" if frac["rest"] > 0.5 else ", moving"
    elif frac["rest"] > 0.6:
        name = "at rest"
    elif frac["extending"] > 0.6:
        name = "moving, extending"
    elif frac["retracting"] > 0.6:
        name = "moving, retracting"
    elif frac["moving"] > 0.6:
        name = "moving"
    else:
        name = "moving and at rest"
    return name, frac


def _delay(t, meas, sim, max_lag=0.3):
    """Lag (s) that best aligns sim to meas (> 0: the measurement lags the model)."""
    dt = float(np.median(np.diff(t)))
    n = len(t)
    kmax = int(min(max_lag / dt, n // 3))
    if kmax < 1:
        return 0.0, 0.0
    m = meas - meas.mean()
    best, best_k, base = None, 0, float(np.sum((meas - sim) ** 2))
    for k in range(-kmax, kmax + 1):
        if k >= 0:
            e = meas[k:] - sim[:n - k]
        else:
            e = meas[:n + k] - sim[-k:]
        c = float(np.mean(e ** 2))
        if best is None or c < best:
            best, best_k = c, k
    gain = 1 - best / (base / n) if base > 0 else 0.0
    del m
    return best_k * dt, gain


def _segments(reg, t, min_len=0.15):
    """Regime segments: runs of moving / at rest (shorter runs merged into neighbours)."""
    moving = reg["moving"]
    runs = []
    for a, b in _runs(moving):
        runs.append((a, b, True))
    for a, b in _runs(~moving):
        runs.append((a, b, False))
    runs.sort()
    out = []
    for a, b, mv in runs:
        if out and (t[b - 1] - t[a] < min_len or out[-1][2] == mv):
            out[-1] = (out[-1][0], b, out[-1][2])
        else:
            out.append((a, b, mv))
    return [(a, b) for a, b, _ in out]


class _Signal:
    """One compared signal on the data grid: measured, simulated, residual (SI and in
    noise standard deviations), and what kind of quantity it is (by its unit)."""

    def __init__(self, exp, res, nominal_sim, name):
        self.name, self.unit = name, exp.units.get(name, res.unit(name))
        self.kind = {"m": "position", "Pa": "pressure", "m/s": "velocity"}.get(self.unit,
                                                                              "command")
        self.t = exp.data.time
        self.dt = float(np.median(np.diff(self.t)))
        self.w = max(1, round(0.1 / self.dt))              # 0.1 s smoothing
        self.meas, self.sim = exp.data.columns[name], np.asarray(nominal_sim[name])
        self.e = self.meas - self.sim
        self.sigma = exp.sigma[name]
        self.r = self.e / self.sigma
        self.total = float(np.sum(self.r ** 2)) or 1.0
        self.rs = _movavg(self.r, self.w)
        self.hp = self.e - _movavg(self.e, max(1, round(0.3 / self.dt)))


class _Patterns:
    """The patterns of one window (text) and the feature strengths they add."""

    def __init__(self, features: dict, weight: float):
        self.texts, self.features, self.weight = [], features, weight

    def add(self, text: str, feature: str | None = None, strength: float = 0.0):
        self.texts.append(text)
        if feature is not None:
            self.features[feature] = (self.features.get(feature, 0.0)
                                      + float(strength * self.weight))


def _rest_patterns(sg: _Signal, a: int, b: int, out: _Patterns) -> None:
    """Offset and drift at rest, judged on the settled part: the last 60 % of the hold."""
    t, e, sig = sg.t, sg.e, sg.sigma
    a2 = a + int(0.4 * (b - a))
    tail = slice(a2, b)
    m2 = float(np.mean(e[tail]))
    if abs(m2) > 3 * sig:
        label = {"position": "steady-state position error",
                 "pressure": "pressure offset at rest",
                 "velocity": "velocity offset at rest"}.get(sg.kind, "command offset at rest")
        out.add(f"{label}: measured {'above' if m2 > 0 else 'below'} the model by "
                f"{_fmt(abs(m2), sg.unit)}",
                {"position": "steady_error", "pressure": "pressure_offset_rest",
                 "velocity": "offset_rest"}.get(sg.kind, "command_offset_rest"),
                abs(m2) / sig)
    if b - a2 > 10:
        slope = np.polyfit(t[tail] - t[a2], e[tail], 1)[0]
        change = slope * (t[b - 1] - t[a2])
        if abs(change) > max(3 * sig, 0.3 * abs(m2)):
            out.add(f"drift at rest: the difference changes by {_fmt(change, sg.unit)} over "
                    f"{t[b - 1] - t[a2]:.2g} s",
                    "pressure_drift_rest" if sg.kind == "pressure" else "drift_rest",
                    abs(change) / sig)


def _motion_patterns(sg: _Signal, a: int, b: int, mean: float, out: _Patterns) -> None:
    """Delay or lead, slower or faster slopes (positions), mean offset while moving."""
    seg = slice(a, b)
    t, meas, sim = sg.t[seg], sg.meas[seg], sg.sim[seg]
    if b - a > 20:
        lag, gain = _delay(t, meas, sim)
        if abs(lag) >= 2 * sg.dt and gain > 0.3:
            out.add(f"{'delay' if lag > 0 else 'lead'}: the measurement "
                    f"{'lags' if lag > 0 else 'leads'} the model by {abs(lag) * 1e3:.0f} ms",
                    "delay" if sg.kind == "position" else "pressure_lag",
                    gain * float(np.sqrt(np.mean(sg.r[seg] ** 2))))
        if sg.kind == "position":
            dm = _movavg(np.gradient(meas, t), sg.w)
            ds = _movavg(np.gradient(sim, t), sg.w)
            den = float(ds @ ds)
            ratio = float(dm @ ds) / den if den > 0 else 1.0
            if abs(ratio - 1) > 0.05:
                text = (f"{'slower' if ratio < 1 else 'faster'} slopes: measured rate "
                        f"{ratio:.2f} x the model's")
                if ratio < 1:
                    out.add(text, "slow_slope", abs(1 - ratio) * 20)
                else:
                    out.add(text)
    if abs(mean) > 3 * sg.sigma:
        out.add(f"measured {'above' if mean > 0 else 'below'} the model by "
                f"{_fmt(abs(mean), sg.unit)} on average",
                {"pressure": "pressure_offset_moving",
                 "position": "position_shift"}.get(sg.kind, "offset_moving"),
                abs(mean) / sg.sigma)


def _finding(sg: _Signal, reg: dict, a: int, b: int, features: dict) -> dict | None:
    """The finding of window [a, b) of a signal (None: within 3 sigma), its features
    added to ``features``."""
    seg = slice(a, b)
    if b - a < 3 or float(np.sqrt(np.mean(sg.rs[seg] ** 2))) < 3.0:
        return None
    regime, frac = _regime_name(reg, a, b)
    mean = float(np.mean(sg.e[seg]))
    share = float(np.sum(sg.r[seg] ** 2)) / sg.total
    out = _Patterns(features, share ** 0.5)
    if frac["rest"] > 0.6:
        _rest_patterns(sg, a, b, out)
    else:
        _motion_patterns(sg, a, b, mean, out)
    osc = float(np.sqrt(np.mean(sg.hp[seg] ** 2)))
    if osc > 3 * sg.sigma:
        out.add(f"oscillation: {_fmt(osc, sg.unit)} rms about the mean difference",
                "oscillation", osc / sg.sigma)
    if not out.texts:
        out.add(f"measured {'above' if mean > 0 else 'below'} the model by "
                f"{_fmt(abs(mean), sg.unit)} on average")
    return {"signal": sg.name, "t_start": float(sg.t[a]), "t_end": float(sg.t[b - 1]),
            "regime": regime, "pattern": "; ".join(out.texts), "mean_difference": mean,
            "unit": sg.unit, "rms_sigma": float(np.sqrt(np.mean(sg.r[seg] ** 2))),
            "share": share}


def localise(exp, res, nominal_sim, travel: float | None = None):
    """Findings (list of dicts, largest first, at most 12) and feature strengths (dict);
    ``travel``: the length of travel of the positioned component (end stops), see
    :func:`travel`."""
    reg = regimes(exp, res, travel)
    segments = _segments(reg, exp.data.time)
    findings, features = [], {}
    for s in exp.signals:
        sg = _Signal(exp, res, nominal_sim, s)
        for a, b in segments:
            f = _finding(sg, reg, a, b, features)
            if f is not None:
                findings.append(f)
    findings.sort(key=lambda f: -f["share"] * f["rms_sigma"])
    return findings[:12], features


def order_candidates(cands, features):
    """Sort (doc, placement) candidates: effects whose ``hints`` match the strongest
    findings first (a stable sort: ties keep the library order)."""
    def prio(c):
        _, pl = c
        return -sum(features.get(h, 0.0) for h in pl.effect.hints)
    return sorted(cands, key=prio)
