"""Figures of the analyses (thesis style: labelled axes with units, grid, legends)."""
from __future__ import annotations

import re

import numpy as np

from ..plot import _DISPLAY, figure, save


def display(unit: str) -> tuple[float, str]:
    """(factor, label) to show a quantity of SI ``unit`` (bar, mm, g/s ...)."""
    return _DISPLAY.get(unit, (1.0, unit if unit not in ("", "1") else "-"))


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
        marker = "o" if r.method == "sweep" else None
        line, = ax_g.semilogx(r.f_Hz, r.gain_dB, marker=marker, ms=3, label=label)
        ax_p.semilogx(r.f_Hz, r.phase_deg, marker=marker, ms=3, color=line.get_color())
        fc = r.cutoff()
        if np.isfinite(fc):
            ax_g.axvline(fc, color=line.get_color(), ls=":", lw=1)
            ax_g.annotate(f"-3 dB: {fc:.3g} Hz", (fc, r.gain_dB[0] - 3),
                          textcoords="offset points", xytext=(4, 4), fontsize="small",
                          color=line.get_color())
    r0 = results[0]
    ax_g.set_ylabel(f"gain [dB re 1 {r0.units[1]}/{r0.units[0]}]".replace("1/1", "1"))
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    for ax in (ax_g, ax_p):
        ax.grid(True, which="both", alpha=0.3)
    ax_g.legend(loc="best", fontsize="small")
    ax_g.set_title(title or f"{r0.output} / {r0.input}")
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
            label = ", ".join(f"{o} = {v}" for o, v in zip(others, key)) or None
            ax.plot(xs[order], ys[order], "o-", ms=3, label=label)
        unit = "%" if col == "overshoot" else ("s" if col in ("T63", "T90", "Td", "Ts") else "")
        ax.set_ylabel(f"{col} [{unit}]" if unit else col)
        ax.grid(True, alpha=0.3)
    for ax in axes[len(metric_cols):]:
        ax.set_visible(False)
    for ax in axes[max(0, len(metric_cols) - ncols):len(metric_cols)]:
        ax.set_xlabel(f"{x_name} [{lx}]" if lx != "-" else x_name)
    if others and len(groups) > 1:
        axes[0].legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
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
        ax.set_xscale("symlog", linthresh=float(re_abs.min()))
    ax.grid(True, alpha=0.3)
    ax.set_title(title or "eigenvalues of the linearisation")
    return _save(fig, path)


def _num(v):
    try:
        return float(v)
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
