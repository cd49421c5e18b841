"""matplotlib figures of results: one panel per physical quantity, labelled with units."""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .result import Result, write_atomic
from .units import display_unit


def figure():
    """A new matplotlib Figure without a display (Agg backend)."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    return Figure(figsize=(8, 6), layout="constrained")


def save(fig, path: str | Path) -> None:
    """Save a figure atomically (format from the file suffix)."""
    buf = io.BytesIO()
    fmt = Path(path).suffix.lstrip(".") or "png"
    fig.savefig(buf, format=fmt, dpi=120)
    write_atomic(path, buf.getvalue())


def plot_result(res: Result, names: list[str] | None = None, path: str | Path | None = None,
                title: str = ""):
    """Plot ``names`` (default: the recorded variables) against time, grouped by unit."""
    names = list(names or res.recorded)
    groups: dict[str, list[str]] = {}
    for n in names:
        groups.setdefault(res.unit(n), []).append(n)
    fig = figure()
    axes = fig.subplots(len(groups), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (unit, members) in zip(axes, groups.items()):
        factor, label = display_unit(unit)
        for n in members:
            ax.plot(res.time, np.asarray(res[n]) * factor, label=n)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time [s]")
    if title:
        axes[0].set_title(title)
    if path is not None:
        save(fig, path)
    return fig


def default_plot_names(res: Result) -> list[str]:
    """Position and chamber pressures if the netlist names them, else what is recorded."""
    preferred = [n for n in ("x", "pA", "pB", "ref") if n in res]
    return preferred if len(preferred) >= 2 else res.recorded[:6]
