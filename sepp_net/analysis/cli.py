"""Subcommands ``sweep``, ``bode``, ``steady``, ``static`` and ``plot`` of ``sepp-net``.

Each prints a short summary, writes its table with ``-o`` (CSV, atomically) and its
figure with ``--plot``. Mistakes in the arguments exit with status 2, solver failures 3
(the handling is in :mod:`sepp_net.cli`).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import UserError


def _user_error(msg):
    return UserError(msg)


def _value(text: str):
    text = text.strip().strip("'\"")
    try:
        return float(text)
    except ValueError:
        return text


def parse_vary(items) -> dict:
    """``--vary kp=2,5,8`` / ``--vary kp=1:10:19`` (linspace a:b:n) -> {name: values}."""
    grid: dict = {}
    for item in items or []:
        if "=" not in item:
            raise _user_error(f"--vary {item}: expected NAME=V1,V2,... or NAME=A:B:N")
        name, spec = item.split("=", 1)
        name, spec = name.strip(), spec.strip()
        if not spec:
            raise _user_error(f"--vary {item}: no values")
        if ":" in spec and "," not in spec:
            parts = spec.split(":")
            try:
                a, b, n = float(parts[0]), float(parts[1]), int(parts[2]) if len(parts) > 2 else 5
            except (ValueError, IndexError):
                raise _user_error(f"--vary {item}: A:B:N needs two numbers and a count") from None
            if n < 1:
                raise _user_error(f"--vary {item}: the count must be >= 1")
            grid[name] = [float(v) for v in np.linspace(a, b, n)]
        else:
            grid[name] = [_value(v) for v in spec.split(",") if v.strip()]
        if name in grid and not grid[name]:
            raise _user_error(f"--vary {item}: no values")
    return grid


def parse_range(text: str) -> tuple[float, float]:
    try:
        a, b = text.split(":")
        return float(a), float(b)
    except ValueError:
        raise _user_error(f"--range {text}: expected A:B, e.g. --range 0:10") from None


def _load(path):
    from ..cli import load_model
    return load_model(path)


def _sets(args):
    from ..cli import parse_set
    return parse_set(getattr(args, "set", None))


def _wrote(path):
    print(f"wrote {path}")


def _import_guard(fn):
    def run(args):
        try:
            return fn(args)
        except ImportError as exc:
            raise _user_error(str(exc)) from None
        except ValueError as exc:
            raise _user_error(str(exc)) from None
    return run


# -- sweep ----------------------------------------------------------------------------
def cmd_sweep(args):
    from ._common import unit_of
    from .plots import plot_sweep
    from .sweep import sweep
    grid = parse_vary(args.vary)
    if not grid:
        raise _user_error("sweep needs at least one --vary NAME=V1,V2,...")
    model = _load(args.netlist)
    progress = False if args.no_progress else None
    table = sweep(model, grid, output=args.metric, jobs=args.jobs, backend=args.backend,
                  params=_sets(args), t_end=args.t_end, t_step=args.t_step, y_ref=args.ref,
                  progress=progress, scheduler=args.scheduler)
    info = table.meta
    print(f"{model.netlist.name}: {len(table)} runs in {info['wall_time']:.2f} s "
          f"({info['backend']}, {info['jobs']} job{'s' if info['jobs'] != 1 else ''}), "
          f"{len(table.failures)} failed")
    _print_table(table)
    if args.output:
        table.to_csv(args.output)
        _wrote(args.output)
    if args.plot:
        from ._common import default_output
        plot_sweep(table, list(grid), args.plot, title=f"{model.netlist.name}: step "
                   f"metrics of {args.metric or default_output(model)}",
                   units={k: unit_of(model, k) for k in grid})
        _wrote(args.plot)


def _print_table(table, limit: int = 30):
    cols = [c for c in table.columns if c != "error"]
    print("  " + " ".join(f"{c:>10s}" for c in cols))
    for row in table[:limit]:
        cells = []
        for c in cols:
            v = row.get(c)
            cells.append(f"{v:>10.4g}" if isinstance(v, (int, float)) else f"{str(v):>10s}")
        line = "  " + " ".join(cells)
        if row.get("error"):
            line += f"  error: {row['error'][:100]}"
        print(line)
    if len(table) > limit:
        print(f"  ... {len(table) - limit} more rows")


# -- bode -----------------------------------------------------------------------------
def cmd_bode(args):
    from .frequency import bode_linear, bode_sweep, log_frequencies
    model = _load(args.netlist)
    f = log_frequencies(args.f_min, args.f_max, args.points)
    params = _sets(args)
    if args.method == "linear":
        if args.amplitude is not None:
            print("note: --amplitude is ignored by the linear method")
        res = bode_linear(model, args.input, args.output, f, params)
    else:
        res = bode_sweep(model, args.input, args.output, f, params, amplitude=args.amplitude,
                         jobs=args.jobs, backend=args.backend,
                         progress=False if args.no_progress else None)
    fc = res.cutoff()
    extra = ""
    if res.method == "sweep":
        extra = f", amplitude {res.meta['amplitude']:.4g}" + (
            f" via source '{res.meta['source']}'" if res.meta.get("source") else " (injected)")
    print(f"{model.netlist.name}: {res.method} frequency response {args.output}/{args.input}"
          f"{extra}: {len(f)} points {args.f_min:g}..{args.f_max:g} Hz")
    print(f"  gain at {f[0]:.3g} Hz: {res.gain_dB[0]:.3f} dB; -3 dB at "
          + (f"{fc:.4g} Hz" if math.isfinite(fc) else "not reached"))
    if res.meta.get("errors"):
        for fk, err in res.meta["errors"].items():
            print(f"  failed at {fk:.4g} Hz: {err[:120]}")
    _save(args, res, f"{model.netlist.name}: {args.output} / {args.input}")


def _save(args, result, title: str) -> None:
    """``-o`` CSV and ``--plot`` figure of an analysis result (both written atomically)."""
    if args.output_file:
        result.to_csv(args.output_file)
        _wrote(args.output_file)
    if args.plot:
        result.plot(args.plot, title=title)
        _wrote(args.plot)


# -- steady ---------------------------------------------------------------------------
def cmd_steady(args):
    from .linearize import linearize
    from .steady import steady_state
    model = _load(args.netlist)
    params = _sets(args)
    op = steady_state(model, params, t=args.t)
    print(f"{model.netlist.name}: steady state at t = {op.t:g} s ({op.method}); largest "
          f"rate {op.rate:.2g} nominal/s, algebraic residual {op.residual:.2g}")
    names = list(model.dae.aliases) + [s for s in op.state_names]
    seen, shown = set(), []
    for n in names:
        if n not in seen:
            seen.add(n)
            shown.append(n)
    print(op.table(shown))
    ev = None
    if model.dae.states:
        try:
            ev = linearize(model, [], [], params, op=op).eigenvalues
        except Exception as exc:  # the operating point is the result; eigenvalues extra
            print(f"  (no eigenvalues: {exc})")
    if ev is not None:
        print("eigenvalues [1/s]:")
        for lam in ev:
            txt = f"{lam.real:.5g}" + (f" {'+' if lam.imag >= 0 else '-'} {abs(lam.imag):.5g}j"
                                       if abs(lam.imag) > 0 else "")
            if abs(lam.imag) > 0:
                wn = abs(lam)
                txt += f"   ({wn / (2 * math.pi):.4g} Hz, zeta {-lam.real / wn:.3g})"
            elif lam.real < 0:
                txt += f"   (tau {-1 / lam.real:.4g} s)"
            print(f"  {txt}")
    if args.output:
        from ..result import write_atomic
        lines = ["name,value,unit"] + [f"{n},{op.values[n]:.12g},{op.units.get(n, '')}"
                                       for n in shown]
        write_atomic(args.output, "\n".join(lines) + "\n")
        _wrote(args.output)
    if args.plot:
        if ev is None:
            raise _user_error("--plot draws the eigenvalues, and there are none")
        from .plots import plot_poles
        plot_poles(ev, args.plot, title=f"{model.netlist.name}: eigenvalues at the steady "
                   "state")
        _wrote(args.plot)


# -- static ---------------------------------------------------------------------------
def cmd_static(args):
    from .static import static_characteristic
    model = _load(args.netlist)
    lo, hi = parse_range(args.range)
    sr = static_characteristic(model, args.input, args.output, lo, hi, period=args.period,
                               cycles=args.cycles, params=_sets(args))
    h = sr.hysteresis()
    print(f"{model.netlist.name}: static characteristic {args.output} vs {args.input} "
          f"over {lo:g}..{hi:g}, period {args.period:g} s: output "
          f"{np.min(sr.y):.5g}..{np.max(sr.y):.5g}, hysteresis "
          + (f"{h:.4g}" if math.isfinite(h) else "n/a"))
    _save(args, sr, f"{model.netlist.name}: {args.output} vs {args.input}")


# -- plot -----------------------------------------------------------------------------
def cmd_plot(args):
    from ..plot import figure, save
    from ..result import Result
    from .plots import display, guess_unit
    path = Path(args.result)
    if not path.is_file():
        raise _user_error(f"{path}: no such file")
    try:
        res = Result.from_csv(path)
    except (ValueError, IndexError) as exc:
        raise _user_error(f"{path}: not a result CSV with a 'time' column ({exc})") from None
    names = [n.strip() for n in args.y.split(",")] if args.y else res.recorded[:6]
    for n in names:
        if n not in res:
            import difflib
            close = difflib.get_close_matches(n, res.names, n=3)
            raise _user_error(f"{path}: no column '{n}'"
                              + (f" (did you mean {', '.join(close)}?)" if close else
                                 f" (columns: {', '.join(res.names)})"))
    units = {}
    if args.netlist:
        from ._common import unit_of
        model = _load(args.netlist)
        units = {n: unit_of(model, n) for n in names}
    groups: dict[str, list[str]] = {}
    for n in names:
        u = units.get(n) or guess_unit(n, res[n])
        groups.setdefault(u, []).append(n)
    if args.step_metrics:
        from .metrics import step_metrics
        from .plots import plot_step
        name = names[0]
        m = step_metrics(res.time, res[name], t_step=args.t_step)
        print(f"{name}: " + ", ".join(f"{k} {v:.4g}" for k, v in m.items()
                                      if k != "ss_error"))
        plot_step(res.time, res[name], m, args.t_step, args.output, title=args.title or "",
                  name=name, unit=units.get(name) or guess_unit(name, res[name]))
        _wrote(args.output)
        return
    fig = figure()
    axes = fig.subplots(len(groups), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (unit, members) in zip(axes, groups.items()):
        factor, label = display(unit)
        for n in members:
            ax.plot(res.time, np.asarray(res[n]) * factor, label=n)
        ax.set_ylabel(f"{', '.join(members)} [{label}]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(args.title or path.name)
    save(fig, args.output)
    _wrote(args.output)


# -- registration ----------------------------------------------------------------------
def register(sub) -> None:
    """Add the analysis subcommands to the ``sepp-net`` parser."""
    def common(p, plot=True):
        p.add_argument("netlist")
        p.add_argument("--set", action="append", metavar="NAME=VALUE",
                       help="change a parameter for every run (units allowed)")
        if plot:
            p.add_argument("--plot", metavar="FIG.png", help="figure file (PNG, PDF, SVG)")

    def backends(p):
        p.add_argument("--jobs", type=int, default=1, help="parallel runs (default 1)")
        p.add_argument("--backend", choices=("serial", "processes", "dask"),
                       help="default: serial for 1 job, processes otherwise")
        p.add_argument("--no-progress", action="store_true", help="no progress bar")

    p = sub.add_parser("sweep", help="run a parameter grid; step metrics per run",
                       description="Run every combination of the --vary values on one "
                       "compiled model; one CSV row per run: the varied parameters, then "
                       "T63, T90, Td, Ts, overshoot, final, ss_error of --metric.")
    common(p)
    p.add_argument("--vary", action="append", metavar="NAME=V1,V2,...",
                   help="values of a parameter (or NAME=A:B:N, N values from A to B)")
    p.add_argument("--metric", metavar="OUTPUT", help="output to measure (default: the "
                   "first output alias)")
    p.add_argument("--ref", metavar="Y_REF", help="reference for ss_error: a number, "
                   "'$expr' of netlist parameters (e.g. '$u_ref/25') or a variable name")
    p.add_argument("--t-step", metavar="T", help="time of the step: a number, '$expr' or "
                   "parameter name (default: $t_step, or the step source's t_step, or 0)")
    p.add_argument("--t-end", type=float, help="simulated time per run [s]")
    p.add_argument("--scheduler", metavar="ADDRESS", help="dask scheduler (default: a "
                   "LocalCluster of --jobs workers)")
    p.add_argument("-o", "--output", metavar="TABLE.csv", help="write the table")
    backends(p)
    p.set_defaults(func=_import_guard(cmd_sweep))

    p = sub.add_parser("bode", help="frequency response from a parameter to an output",
                       description="Bode diagram by linearisation (small signal) or by sine "
                       "simulations with first-harmonic extraction (large signal). CSV "
                       "columns f_Hz,gain_dB,phase_deg.")
    common(p)
    p.add_argument("--input", required=True, metavar="PARAM",
                   help="input parameter (e.g. ref.offset, u_ref)")
    p.add_argument("--output", required=True, metavar="NAME", help="output alias or variable")
    p.add_argument("--method", choices=("linear", "sweep"), default="linear")
    p.add_argument("--f-min", type=float, default=0.01, help="[Hz] (default 0.01)")
    p.add_argument("--f-max", type=float, default=10.0, help="[Hz] (default 10)")
    p.add_argument("--points", type=int, default=30, help="log-spaced frequencies (30)")
    p.add_argument("--amplitude", type=float, help="sine amplitude in input units (sweep)")
    p.add_argument("-o", dest="output_file", metavar="BODE.csv", help="write the table")
    backends(p)
    p.set_defaults(func=_import_guard(cmd_bode))

    p = sub.add_parser("steady", help="steady state (operating point) and eigenvalues")
    common(p)
    p.add_argument("--t", type=float, help="time at which sources are evaluated (default: "
                   "the netlist's t_end)")
    p.add_argument("-o", "--output", metavar="STEADY.csv", help="name,value,unit table")
    p.set_defaults(func=_import_guard(cmd_steady))
    p.description = ("Solve 0 = ode, 0 = alg for a consistent equilibrium (Newton, then a "
                     "pseudo-transient); print the outputs and states and the eigenvalues of "
                     "the linearisation; --plot draws the eigenvalues.")

    p = sub.add_parser("static", help="static characteristic: slow triangle of an input")
    common(p)
    p.add_argument("--input", required=True, metavar="PARAM", help="input parameter")
    p.add_argument("--output", required=True, metavar="NAME", help="output alias or variable")
    p.add_argument("--range", required=True, metavar="A:B", help="input range (SI units)")
    p.add_argument("--period", type=float, default=20.0, help="triangle period [s] (20)")
    p.add_argument("--cycles", type=int, default=1, help="periods to run (1)")
    p.add_argument("-o", dest="output_file", metavar="STATIC.csv", help="write the table")
    p.set_defaults(func=_import_guard(cmd_static))

    p = sub.add_parser("plot", help="plot a result CSV against time")
    p.add_argument("result", metavar="RESULT.csv")
    p.add_argument("--y", metavar="A,B,...", help="columns to plot (default: the first six)")
    p.add_argument("-o", "--output", required=True, metavar="FIG.png")
    p.add_argument("--netlist", help="take the units from this netlist (else guessed from "
                   "the names)")
    p.add_argument("--title")
    p.add_argument("--step-metrics", action="store_true", help="mark T63, T90, Td, Ts of "
                   "the first --y column (a step at --t-step)")
    p.add_argument("--t-step", type=float, default=0.0, help="time of the step [s] (0)")
    p.set_defaults(func=_import_guard(cmd_plot))
