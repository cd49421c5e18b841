"""Figures of the analyses (thesis style: labelled axes with units, grid, legends)."""
from __future__ import annotations

import re

import numpy as np

from ..plot import figure, save  # noqa: F401 (figure re-exported)
from ..units import display_unit, to_si


def display(unit: str) -> tuple[float, str]:
    """(factor, axis label) to show a quantity of SI ``unit`` (bar, mm, g/s ...; a pure
    number is labelled '-'), from :func:`sepp_net.units.display_unit`."""
    factor, label = display_unit(unit)
    return factor, label or "-"


def _save(fig, path):
    if path is not None:
        save(fig, path)
    return fig


def plot_bode(results, path=None, title: str = ""):
    """Gain [dB] and phase [deg] against frequency [Hz] (log) of one or more
    :class:`~sepp_net.analysis.BodeResult`; the −3 dB point of each is marked."""
    fig = figure()
    ax_g, ax_p = fig.subplots(2, 1, sharex=True)
    for r in results:
        label = f"{r.method}" + (f", amplitude {r.meta['amplitude']:.3g}"
                                 if r.meta.get("amplitude") is not None else "")
        fc = r.cutoff()
        if np.isfinite(fc):
            label += f" (-3 dB: {fc:.3g} Hz)"
        marker = "o" if r.method == "sweep" else None
        line, = ax_g.semilogx(r.f_Hz, r.gain_dB, marker=marker, ms=3, label=label)
        ax_p.semilogx(r.f_Hz, r.phase_deg, marker=marker, ms=3, color=line.get_color())
        if np.isfinite(fc):
            ax_g.axvline(fc, color=line.get_color(), ls=":", lw=1)
    r0 = results[0]
    uo, ui = r0.units[1], r0.units[0]
    ratio = uo if ui in ("1", "") else f"{uo}/{ui}"
    gain = f"|{r0.output}/{r0.input}|"
    ax_g.set_ylabel(f"{gain} [dB re 1 {ratio}]" if ratio not in ("1", "") else f"{gain} [dB]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    for ax in (ax_g, ax_p):
        ax.grid(True, which="both", alpha=0.3)
    ax_g.legend(loc="best", fontsize="small")
    model = r0.meta.get("model")
    ax_g.set_title(title or (f"{model}: " if model else "") + f"{r0.output} / {r0.input}")
    return _save(fig, path)


def plot_static(sr, path=None, title: str = ""):
    """Output against input; rising branches solid, falling dashed."""
    fu, lu = display(sr.units[0])
    fy, ly = display(sr.units[1])
    fig = figure()
    ax = fig.subplots()
    (ur, yr), (uf, yf) = sr.branches()
    ax.plot(ur * fu, yr * fy, "-", label="rising")
    ax.plot(uf * fu, yf * fy, "--", label="falling")
    ax.set_xlabel(f"{sr.input} [{lu}]")
    ax.set_ylabel(f"{sr.output} [{ly}]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    h = sr.hysteresis()
    ax.set_title(title or f"static characteristic, period {sr.meta.get('period', 0):g} s"
                 + (f", hysteresis {h * fy:.3g} {ly}" if np.isfinite(h) else ""))
    return _save(fig, path)


def _value_label(name: str, value, units: dict) -> str:
    """``u_ref = 10 V`` for a legend: a number with its display unit, a string as given."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        f, label = display(units.get(name, "1"))
        return f"{name} = {value * f:g}" + ("" if label in ("-", "1", "") else f" {label}")
    return f"{name} = {value}"


def plot_sweep(table, varied: list[str], path=None, title: str = "", units=None):
    """Each metric (T63, T90, Ts, overshoot ... whatever numeric columns there are)
    against the first varied parameter, one line per value of the others."""
    units = units or {}
    x_name = varied[0]
    others = varied[1:]
    metric_cols = [c for c in table.columns if c not in varied and c != "error"
                   and np.isfinite(table.column(c)).any()]
    metric_cols = [c for c in metric_cols if c not in ("final", "ss_error")] or metric_cols
    n = max(1, len(metric_cols))
    ncols = 2 if n > 1 else 1
    nrows = (n + ncols - 1) // ncols
    fig = figure()
    axes = np.atleast_1d(fig.subplots(nrows, ncols, sharex=True, squeeze=False)).ravel()
    groups: dict[tuple, list[dict]] = {}
    for row in table:
        groups.setdefault(tuple(row.get(o) for o in others), []).append(row)
    fx, lx = display(units.get(x_name, "1"))
    for ax, col in zip(axes, metric_cols):
        for key, rows in groups.items():
            xs = np.array([_num(r.get(x_name)) for r in rows]) * fx
            ys = np.array([_num(r.get(col)) for r in rows])
            order = np.argsort(xs)
            label = ", ".join(_value_label(o, v, units) for o, v in zip(others, key)) or None
            ax.plot(xs[order], ys[order], "o-", ms=3, label=label)
        unit = "%" if col == "overshoot" else ("s" if col in ("T63", "T90", "Td", "Ts") else "")
        ax.set_ylabel(f"{col} [{unit}]" if unit else col)
        ax.grid(True, alpha=0.3)
    for ax in axes[len(metric_cols):]:
        ax.set_visible(False)
    for ax in axes[max(0, len(metric_cols) - ncols):len(metric_cols)]:
        ax.set_xlabel(f"{x_name} [{lx}]" if lx != "-" else x_name)
        ax.tick_params(labelbottom=True)   # the lowest panel of a column, above a hidden one
    if others and len(groups) > 1:
        axes[0].legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
    return _save(fig, path)


def plot_step(t, y, metrics: dict, t_step: float = 0.0, path=None, title: str = "",
              name: str = "y", unit: str = "1"):
    """A step response with its T63, T90, Td and Ts marked (metrics from step_metrics)."""
    f, label = display(unit)
    t, y = np.asarray(t), np.asarray(y) * f
    fig = figure()
    ax = fig.subplots()
    ax.plot(t, y, label=name)
    final = metrics["final"] * f
    before = np.nonzero(t <= t_step)[0]
    y0 = y[before[-1]] if len(before) else y[0]
    change = final - y0
    marks = [("Td", 0.05), ("T63", 0.632), ("T90", 0.90)]
    for key, frac in marks:
        tk = metrics.get(key)
        if tk is not None and np.isfinite(tk):
            ax.plot([t_step + tk], [y0 + frac * change], "o", ms=5)
            ax.annotate(f"{key} = {tk:.3g} s", (t_step + tk, y0 + frac * change),
                        textcoords="offset points", xytext=(6, -10), fontsize="small")
    ts = metrics.get("Ts")
    if ts is not None and np.isfinite(ts):
        ax.axvline(t_step + ts, ls=":", lw=1, color="gray")
        ax.axhspan(final - 0.02 * abs(change), final + 0.02 * abs(change), color="gray",
                   alpha=0.15, label="2 % band")
        ax.annotate(f"Ts = {ts:.3g} s", (t_step + ts, y0 + 0.3 * change),
                    textcoords="offset points", xytext=(4, 0), fontsize="small")
    if metrics.get("overshoot", 0) > 0.05:
        ax.set_title(title or f"overshoot {metrics['overshoot']:.3g} %")
    elif title:
        ax.set_title(title)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{name} [{label}]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return _save(fig, path)


def plot_poles(eigenvalues, path=None, title: str = ""):
    """Eigenvalues in the complex plane [1/s]."""
    ev = np.asarray(eigenvalues)
    fig = figure()
    ax = fig.subplots()
    ax.plot(ev.real, ev.imag, "x", ms=8)
    ax.axvline(0, color="k", lw=0.8)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    re_abs = np.abs(ev.real[ev.real != 0])
    if len(re_abs) > 1 and re_abs.max() / re_abs.min() > 1e3:
        lin = 1e-3 * float(re_abs.max())
        ax.set_xscale("symlog", linthresh=lin)
        right = max(float(np.max(ev.real)) * 1.5, lin)
        ax.set_xlim(left=-float(re_abs.max()) * 2, right=right)
    ax.grid(True, alpha=0.3)
    ax.set_title(title or "eigenvalues of the linearisation")
    return _save(fig, path)


def _num(v):
    """A number, or the SI value of a quantity string ('30 l/min'), else NaN."""
    try:
        return float(v)
    except (TypeError, ValueError):
        pass
    try:
        return to_si(v, "*")
    except (TypeError, ValueError):
        return np.nan


# -- units of CSV columns ----------------------------------------------------------------
_RULES = [
    (r"(^|\.)(p|p[A-Z0-9_].*|pressure)$", "Pa"),
    (r"(^|\.)T$", "K"),
    (r"(^|\.)(x|pos|position|s)$", "m"),
    (r"(^|\.)(v|vel|velocity)$", "m/s"),
    (r"(^|\.)m_flow$", "kg/s"),
    (r"(^|\.)(f|F|force)$", "N"),
    (r"(^|\.)(u|ref|y|e|error|cmd|u_ref)$", "V"),
    (r"(^|\.)(phi|angle|theta)$", "rad"),
    (r"(^|\.)m$", "kg"),
]


def guess_unit(name: str, values=None) -> str:
    """A unit for a CSV column from its name (``pA`` -> Pa, ``x`` -> m ...): CSV files
    carry no units. Pressures are only guessed when the values look like Pa (> 1000)."""
    for pattern, unit in _RULES:
        if re.search(pattern, name):
            if unit == "Pa" and values is not None and np.nanmax(np.abs(values)) < 1e3:
                continue
            return unit
    return "1"
