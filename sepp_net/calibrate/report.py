"""Diagnosis reports: JSON (the shape of issue 5), markdown, text summary and figures."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..result import write_atomic
from ..units import display_unit
from . import effects as fx


def _clean(obj):
    """JSON-safe: NaN/inf -> None, numpy scalars -> Python, tuple keys -> strings."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    return obj


def to_json(report: dict) -> str:
    return json.dumps(_clean(report), indent=1) + "\n"


def write_json(report: dict, path) -> None:
    write_atomic(path, to_json(report))


def _unit_of(report, signal):
    return report.get("units", {}).get(signal, "1")


def fmt_signal(value, unit) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    f, label = display_unit(unit)
    return f"{value * f:.3g} {label}".strip()


def fmt_param(effect_id, name, value, stderr=None) -> str:
    try:
        p = fx.get(effect_id).params[name]
        f, label = p.show_factor()
    except Exception:  # noqa: BLE001 - unknown effect in a foreign report
        f, label = 1.0, ""
    if value is None:
        return f"{name} = -"
    text = f"{name} = {value * f:.4g}"
    if stderr is not None and isinstance(stderr, float) and math.isfinite(stderr):
        text += f" ± {stderr * f:.2g}"
    return text + (f" {label}" if label else "")


def fmt_params(entry) -> str:
    return ", ".join(fmt_param(entry["effect"], k, v, (entry.get("stderr") or {}).get(k))
                     for k, v in (entry.get("params") or {}).items())


def summary(report: dict) -> str:
    """The text the CLI prints."""
    sig = report["signals"]
    lines = [f"diagnosis of {report.get('netlist', '')} against {report.get('data', '')}: "
             f"{report.get('samples')} samples ({report.get('fit_samples')} used by the fits), "
             f"signals {', '.join(sig)}"]
    lines.append("noise (estimated from the data): " + ", ".join(
        f"{s} {fmt_signal(report['sigma'][s], _unit_of(report, s))}" for s in sig))
    b = report["baseline"]
    lines.append(f"nominal model: cost {b['cost']:.4g}  (RMSE " + ", ".join(
        f"{s} {fmt_signal(b['rmse'][s], _unit_of(report, s))}" for s in sig) + ")")
    if report["findings"]:
        lines.append("where it disagrees:")
        for f in report["findings"][:8]:
            lines.append(f"  {f['signal']:4s} {f['t_start']:6.2f}-{f['t_end']:6.2f} s  "
                         f"{f['regime']}: {f['pattern']}")
    lines.append("candidates, best first (cost ~1 = within the noise; dBIC < -10: "
                 "significant):")
    for i, c in enumerate(report["candidates"], 1):
        cost = "failed" if c["cost"] is None else f"cost {c['cost']:9.4g}"
        dbic = "" if c["delta_score"] is None else f"dBIC {c['delta_score']:9.1f}"
        lines.append(f"  {i:2d}. {c['effect'] + ' @ ' + c['at']:32s} {cost}  {dbic}  "
                     f"{fmt_params(c)}" + ("" if c["cost"] is not None else f" ({c['status']})"))
    if report["added"]:
        for a in report["added"]:
            lines.append(f"added: {a['effect']} @ {a['at']}: {fmt_params(a)}")
    else:
        lines.append("added: nothing (no candidate explains the data significantly better)")
    fnl = report["final"]
    lines.append(f"repaired model: cost {fnl['cost']:.4g}  (RMSE " + ", ".join(
        f"{s} {fmt_signal(fnl['rmse'][s], _unit_of(report, s))}" for s in sig) + ")")
    lines.append(verdict_text(report))
    lines += [f"  {line}" for line in remarks(report)]
    tm = report.get("timing", {})
    lines.append(f"time {tm.get('total', 0):.1f} s on {report.get('jobs')} "
                 f"process{'es' if report.get('jobs', 1) > 1 else ''}")
    return "\n".join(lines)


def verdict_text(report: dict) -> str:
    """The verdict with its cost and gap ratio (a report of an older version: the gap
    ratio, said to be alone)."""
    a = report.get("assessment")
    if a:
        return a["message"]
    return f"gap ratio {report['gap_ratio']:.3g} (no verdict in this report)"


def remarks(report: dict) -> list[str]:
    """The flagged effects, the effects' notes and the data warnings, one line each."""
    a = report.get("assessment", {})
    return ([f"flagged: {f['text']}" for f in a.get("flags", [])]
            + [f"note: {n}" for n in a.get("notes", [])]
            + [f"warning: {w}" for w in report.get("warnings", [])])


def to_markdown(report: dict, figure: str | None = None) -> str:
    sig = report["signals"]
    out = [f"# Diagnosis: {Path(report.get('netlist', '')).name} vs "
           f"{Path(report.get('data', '')).name}", ""]
    out.append(f"{report.get('samples')} samples, signals {', '.join(sig)}.")
    out += ["", f"**{verdict_text(report)}**", ""]
    out += [f"* {line}" for line in remarks(report)]
    out.append("")
    if report["added"]:
        out.append("Added: " + "; ".join(f"**{a['effect']}** at `{a['at']}` ({fmt_params(a)})"
                                         for a in report["added"]))
    else:
        out.append("Added: nothing significant.")
    out += ["", "## Before and after", "",
            "| signal | noise sigma | RMSE nominal | RMSE repaired | mean r² nominal | "
            "mean r² repaired |", "|---|---|---|---|---|---|"]
    for s in sig:
        u = _unit_of(report, s)
        out.append(f"| {s} | {fmt_signal(report['sigma'][s], u)} | "
                   f"{fmt_signal(report['baseline']['rmse'][s], u)} | "
                   f"{fmt_signal(report['final']['rmse'][s], u)} | "
                   f"{report['baseline']['ms'][s]:.4g} | {report['final']['ms'][s]:.4g} |")
    out.append(f"| **cost** | | | | **{report['baseline']['cost']:.4g}** | "
               f"**{report['final']['cost']:.4g}** |")
    out += ["", "## Findings", "", "| signal | window [s] | regime | pattern |",
            "|---|---|---|---|"]
    for f in report["findings"]:
        out.append(f"| {f['signal']} | {f['t_start']:.2f}–{f['t_end']:.2f} | {f['regime']} | "
                   f"{f['pattern']} |")
    out += ["", "## Candidates (round 1, best first)", "",
            "| # | effect | at | fitted parameters (± 1 s.e.) | cost | ΔBIC | fit |",
            "|---|---|---|---|---|---|---|"]
    for i, c in enumerate(report["candidates"], 1):
        cost = "failed" if c["cost"] is None else f"{c['cost']:.4g}"
        d = "" if c["delta_score"] is None else f"{c['delta_score']:.1f}"
        out.append(f"| {i} | {c['effect']} | {c['at']} | {fmt_params(c)} | {cost} | {d} | "
                   f"{c.get('fit', '')}, {c.get('runs')} runs |")
    for k, rnd in enumerate(report.get("rounds", [])[1:], 2):
        out += ["", f"## Round {k} (after adding the previous effects)", "",
                "| # | effect | at | fitted parameters | cost | ΔBIC |",
                "|---|---|---|---|---|---|"]
        for i, c in enumerate(rnd, 1):
            cost = "failed" if c["cost"] is None else f"{c['cost']:.4g}"
            d = "" if c["delta_score"] is None else f"{c['delta_score']:.1f}"
            out.append(f"| {i} | {c['effect']} | {c['at']} | {fmt_params(c)} | {cost} | {d} |")
    if figure:
        out += ["", f"![diagnosis]({figure})"]
    tm = report.get("timing", {})
    out += ["", f"Time: {tm.get('total', 0):.1f} s on {report.get('jobs')} processes.", ""]
    return "\n".join(out)


# -- figures ------------------------------------------------------------------------------
def _fig(w=11, h=8):
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    return Figure(figsize=(w, h), layout="constrained")


def _save(fig, path):
    from ..plot import save
    save(fig, path)


def plot_signals(ax_list, report, series, data, residual_axes=None):
    t = series["time"]
    for s, ax in zip(report["signals"], ax_list):
        u = _unit_of(report, s)
        f, label = display_unit(u)
        ax.plot(t, data.columns[s] * f, color="0.6", lw=0.8, label="measured")
        ax.plot(t, series["nominal"][s] * f, color="tab:red", lw=1.0, label="nominal")
        if report["added"]:
            ax.plot(t, series["final"][s] * f, color="tab:blue", lw=1.0, ls="--",
                    label="repaired")
        ax.set_ylabel(f"{s} [{label}]" if label not in ("1", "") else s)
        ax.grid(True, alpha=0.3)
    ax_list[0].legend(loc="best", fontsize="small")
    if residual_axes is not None:
        for s, ax in zip(report["signals"], residual_axes):
            sig = report["sigma"][s]
            ax.plot(t, (data.columns[s] - series["nominal"][s]) / sig, color="tab:red", lw=0.7,
                    label="nominal")
            if report["added"]:
                ax.plot(t, (data.columns[s] - series["final"][s]) / sig, color="tab:blue",
                        lw=0.7, label="repaired")
            ax.axhspan(-3, 3, color="0.85", zorder=0)
            ax.set_ylabel(f"{s} residual [σ]")
            ax.grid(True, alpha=0.3)
        residual_axes[0].legend(loc="best", fontsize="small")


def plot_ranking(ax, report, n=12):
    cands = [c for c in report["candidates"] if c["cost"] is not None][:n]
    base = report["baseline"]["cost"]
    names = [f"{c['effect']} @ {c['at']}" for c in cands][::-1]
    vals = [max(c["cost"] / base, 1e-6) for c in cands][::-1]
    added = {(a["effect"], a["at"]) for a in report["added"]}
    colors = ["tab:green" if (c["effect"], c["at"]) in added else "tab:gray"
              for c in cands][::-1]
    ax.barh(names, vals, color=colors)
    ax.set_xscale("log")
    ax.axvline(1.0, color="k", lw=0.8)
    ax.set_xlabel("cost after fitting / nominal cost (log)")
    ax.set_title("candidates (green: added)")
    ax.tick_params(axis="y", labelsize="small")
    ax.grid(True, axis="x", alpha=0.3)


def plot_report(report, series, data, path) -> None:
    """One figure: measured vs nominal vs repaired, residuals before/after, ranking."""
    nsig = len(report["signals"])
    fig = _fig(14, max(6, 2.2 * nsig))
    gs = fig.add_gridspec(nsig, 3, width_ratios=[2.2, 2.2, 1.6])
    ax_s = [fig.add_subplot(gs[i, 0]) for i in range(nsig)]
    ax_r = [fig.add_subplot(gs[i, 1], sharex=ax_s[0]) for i in range(nsig)]
    plot_signals(ax_s, report, series, data, ax_r)
    ax_s[-1].set_xlabel("time [s]")
    ax_r[-1].set_xlabel("time [s]")
    plot_ranking(fig.add_subplot(gs[:, 2]), report)
    title = "diagnosis"
    if report["added"]:
        title += ": added " + ", ".join(a["effect"] for a in report["added"])
    a = report.get("assessment")
    title += (f"; {a['verdict']}, cost {a['cost']:.3g}, gap ratio {report['gap_ratio']:.3g}"
              if a else f"; gap ratio {report['gap_ratio']:.3g}")
    fig.suptitle(title)
    _save(fig, path)


def plot_parts(report, series, data, prefix) -> list[str]:
    """Three separate figures (for docs): signals, residuals, ranking."""
    nsig = len(report["signals"])
    paths = []
    fig = _fig(10, 2.0 * nsig + 1)
    axes = fig.subplots(nsig, 1, sharex=True, squeeze=False)[:, 0]
    plot_signals(list(axes), report, series, data)
    axes[-1].set_xlabel("time [s]")
    _save(fig, f"{prefix}_signals.png")
    paths.append(f"{prefix}_signals.png")
    fig = _fig(10, 2.0 * nsig + 1)
    axes = fig.subplots(nsig, 1, sharex=True, squeeze=False)[:, 0]
    dummy = [_NullAx() for _ in range(nsig)]
    plot_signals(dummy, report, series, data, list(axes))
    axes[-1].set_xlabel("time [s]")
    _save(fig, f"{prefix}_residuals.png")
    paths.append(f"{prefix}_residuals.png")
    fig = _fig(8, 5)
    plot_ranking(fig.add_subplot(1, 1, 1), report)
    _save(fig, f"{prefix}_ranking.png")
    paths.append(f"{prefix}_ranking.png")
    return paths


class _NullAx:
    def __getattr__(self, name):
        return lambda *a, **k: None
