"""matplotlib figures of results: one panel per physical quantity, labelled with units."""
from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import UserError
from .outputs import check_figure, figure_format, write_atomic
from .units import display_unit

if TYPE_CHECKING:                      # annotations only: result imports the analyses
    from .result import Result


def figure():
    """A new matplotlib Figure without a display (Agg backend)."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    return Figure(figsize=(8, 6), layout="constrained")


def save(fig, path: str | Path) -> None:
    """Save a figure atomically (format from the file suffix, PNG without one); a
    figure matplotlib cannot draw is a UserError naming the file."""
    check_figure(path, "figure")
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format=figure_format(path), dpi=120)
    except (ValueError, RuntimeError, OSError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise UserError(f"figure {path}: matplotlib cannot draw it: {first}") from None
    write_atomic(path, buf.getvalue())


def plot_result(res: Result, names: list[str] | None = None, path: str | Path | None = None,
                title: str = ""):
    """Plot ``names`` (default: the recorded variables) against time, grouped by unit."""
    groups: dict[str, list[str]] = {}
    for n in distinct(res, names or res.recorded):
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


def distinct(res: Result, names) -> list[str]:
    """``names`` without a second name of the same variable (an alias and its target are
    one curve, drawn under the first name given)."""
    seen, out = set(), []
    for n in names:
        key = res.aliases.get(n, n)
        if key not in seen:
            seen.add(key)
            out.append(n)
    return out


def default_plot_names(res: Result, max_panels: int = 4) -> list[str]:
    """What the netlist declares: its ``outputs:`` aliases in their declared order, grouped
    by unit (one panel per quantity), keeping the first ``max_panels`` quantities; without
    aliases, the first recorded variables (states, or the ``record`` list) the same way."""
    names = list(res.aliases) or list(res.recorded)
    units: list[str] = []
    chosen = []
    for n in names:
        u = res.unit(n)
        if u not in units:
            if len(units) == max_panels:
                continue
            units.append(u)
        chosen.append(n)
    return chosen
