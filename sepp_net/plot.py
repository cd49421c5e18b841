"""The one style of every sepp-net figure, after the thesis figures (docs/analyses.md).

* every axis says its quantity and unit, ``x [mm]``, ``time [s]``; a pure number is
  ``[-]``; values are shown in the display unit of their SI unit (Pa as bar, m as mm);
* every legend entry names its curve with its unit, ``pA [bar]``;
* each variable is drawn once (an output alias and the variable it names are one curve);
* the title starts with the model's name, ``closed_loop: ...``;
* quantities of one unit share a panel, so a reference and the response it commands
  (``ref`` and ``x_V`` in V) are read on one axis; a netlist says which panels it wants
  with ``plot:`` (docs/netlist_format.md).

Units come from :meth:`Result.unit` and :meth:`Model.unit` only. A ``res`` below is a
:class:`sepp_net.Result`, read through its public face (``time``, ``res[name]``,
``unit``, ``aliases``, ``model``); this module does not import it, since
:meth:`Result.plot` calls :func:`plot_result`.
"""
from __future__ import annotations

import difflib
import io
from pathlib import Path

import numpy as np

from .errors import NetlistError, UserError
from .outputs import check_figure, figure_format, write_atomic
from .units import display_level

SIZE = (8, 6)          # inches: a page-wide figure, readable at 120 dpi
DPI = 120


def figure(size=SIZE):
    """A new matplotlib Figure without a display (Agg backend), constrained layout."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    return Figure(figsize=size, layout="constrained")


def save(fig, path: str | Path) -> None:
    """Save a figure atomically (format from the file suffix, PNG without one); a
    figure matplotlib cannot draw is a UserError naming the file."""
    check_figure(path, "figure")
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format=figure_format(path), dpi=DPI)
    except (ValueError, RuntimeError, OSError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise UserError(f"figure {path}: matplotlib cannot draw it: {first}") from None
    write_atomic(path, buf.getvalue())


def saved(fig, path):
    """``fig``, saved first when ``path`` is given (the end of every plot function)."""
    if path is not None:
        save(fig, path)
    return fig


# -- labels ------------------------------------------------------------------------------
def display(unit: str) -> tuple[float, str]:
    """(factor, label) to show a quantity of SI ``unit``: bar abs for Pa, mm for m ...
    (from :func:`sepp_net.units.display_level`); a pure number is labelled ``-``."""
    factor, label = display_level(unit)
    return factor, label or "-"


def labelled(name: str, unit: str) -> str:
    """``name [display unit]``: ``labelled("pA", "Pa") == "pA [bar abs]"``."""
    return f"{name} [{display(unit)[1]}]"


def titled(model: str | None, what: str = "") -> str:
    """A figure title: the model's name, then what the figure shows."""
    return ": ".join(t for t in (model, what) if t)


def finish(ax, xlabel: str | None = None, ylabel: str | None = None) -> None:
    """The common look of an axes: labels, a light grid, a legend when a curve is named."""
    if xlabel is not None:
        ax.set_xlabel(xlabel)
    if ylabel is not None:
        ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)
    if any(not h.get_label().startswith("_") for h in ax.get_legend_handles_labels()[0]):
        ax.legend(loc="best", fontsize="small")


def plain_log_ticks(ax) -> None:
    """Tick labels 0.02, 0.05, 0.1 ... instead of 10^-1 on a logarithmic x axis (as the
    thesis's Bode figures)."""
    from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter
    ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    fmt = ScalarFormatter()
    fmt.set_scientific(False)
    ax.xaxis.set_major_formatter(fmt)
    ax.xaxis.set_minor_formatter(NullFormatter())


# -- results against time ----------------------------------------------------------------
def plot_result(res, names: list[str] | None = None, path: str | Path | None = None,
                title: str = "", panels: list[list[str]] | None = None):
    """Variables against time, one panel per list of ``panels`` (default: ``names``, else
    :func:`default_panels`, grouped by unit). A panel's curves share its axis; a second
    unit in one panel gets its own axis on the right."""
    if panels is None:
        panels = by_unit(res, names) if names else default_panels(res)
    fig = figure()
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, members in zip(axes, panels):
        draw_panel(ax, res, members)
    failure = getattr(res, "failure", None)
    if failure:                      # a partial result: where the run stopped
        for ax in axes:
            ax.axvline(failure["time"], color="red", linestyle=":", linewidth=1.2)
        axes[0].annotate(f"run failed at t = {failure['time']:.4g} s",
                         (failure["time"], 1.0), xycoords=("data", "axes fraction"),
                         color="red", fontsize="small", ha="right", va="bottom")
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title)
    return saved(fig, path)


def draw_panel(ax, res, members: list[str]) -> None:
    """The curves ``members`` against time on ``ax``, grouped by unit: the first unit on
    ``ax``, a second on a twin axis on the right (a UserError for a third)."""
    groups: dict[str, list[str]] = {}
    for n in members:
        groups.setdefault(res.unit(n), []).append(n)
    if len(groups) > 2:
        raise UserError(f"plot panel {', '.join(members)}: {len(groups)} units ("
                        f"{', '.join(display(u)[1] for u in groups)}); a panel shows one "
                        "or two: put the others in a panel of their own")
    handles = []
    for k, (unit, names) in enumerate(groups.items()):
        axis = ax if k == 0 else ax.twinx()
        factor, _ = display(unit)
        style = "-" if k == 0 else "--"
        for n in names:
            color = f"C{len(handles)}"
            handles += axis.plot(res.time, np.asarray(res[n]) * factor, style, color=color,
                                 label=labelled(n, unit))
        axis.set_ylabel(labelled(", ".join(names), unit))
    ax.grid(True, alpha=0.3)
    ax.legend(handles=handles, loc="best", fontsize="small")


def by_unit(res, names) -> list[list[str]]:
    """``names`` (each variable once) in panels of one unit each, in order of appearance."""
    groups: dict[str, list[str]] = {}
    for n in distinct(res, names):
        groups.setdefault(res.unit(n), []).append(n)
    return list(groups.values())


def default_panels(res) -> list[list[str]]:
    """What ``simulate --plot`` draws: the netlist's ``plot:`` panels when it has them,
    else :func:`default_plot_names` grouped by unit."""
    if res.model is not None and res.model.netlist.plot:
        check_panels(res.model)
        return [list(p) for p in res.model.netlist.plot]
    return by_unit(res, default_plot_names(res))


def check_panels(model) -> None:
    """A NetlistError at its line for a ``plot:`` entry that is not a variable of the
    compiled ``model`` (the loader checked its component; this checks the variable)."""
    net = model.netlist
    known = model.names
    for name in (n for panel in net.plot for n in panel):
        if name not in known:
            close = difflib.get_close_matches(name, known, n=1)
            raise NetlistError(f"plot: '{name}' is not a variable of the model",
                               file=net.file, line=net.plot_lines.get(name),
                               hint=f"did you mean '{close[0]}'?" if close else
                               "see the variables with sepp-net simulate -o and --y")


def distinct(res, names) -> list[str]:
    """``names`` without a second name of the same variable (an alias and its target are
    one curve, drawn under the first name given)."""
    seen, out = set(), []
    for n in names:
        key = res.aliases.get(n, n)
        if key not in seen:
            seen.add(key)
            out.append(n)
    return out


def default_plot_names(res, max_panels: int = 4) -> list[str]:
    """What the netlist declares: its ``outputs:`` aliases in their declared order, grouped
    by unit (one panel per quantity), keeping the first ``max_panels`` quantities; without
    aliases, the first recorded variables (states, or the ``record`` list) the same way."""
    names = distinct(res, list(res.aliases) or list(res.recorded))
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
