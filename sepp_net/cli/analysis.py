"""Subcommands ``sweep``, ``bode``, ``steady``, ``static`` and ``plot`` of ``sepp-net``.

Each prints a short summary, writes its table with ``-o`` (CSV, atomically) and its
figure with ``--plot``. Mistakes in the arguments exit with status 2, solver failures 3
(the handling is in :mod:`sepp_net.cli`).
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from .main import (MAX_JOBS, blame, checked_sets, count, duration, finite, flagged, load_model,
                   non_negative, positive, solver_flags, solver_settings, wrote)
from ..errors import UserError
from ..outputs import Outputs
from ..analysis._common import check_param, output_name

MAX_RUNS = 100_000          # runs of one sweep (the product of the --vary counts)
MAX_FREQUENCIES = 10_000    # bode --points
MAX_CYCLES = 1_000          # static --cycles


def _user_error(msg):
    return UserError(msg)


def _number(text: str, item: str) -> float:
    """A finite number of a --vary or --range item."""
    value = float(text)
    if not math.isfinite(value):
        raise _user_error(f"{item}: {text.strip()} is not a finite number")
    return value


def _value(text: str, item: str):
    text = text.strip().strip("'\"")
    try:
        return _number(text, item)
    except ValueError:
        return text


def parse_vary(items) -> dict:
    """``--vary kp=2,5,8`` / ``--vary kp=1:10:19`` (linspace a:b:n) -> {name: values}.

    At most :data:`MAX_RUNS` combinations in all; numbers must be finite."""
    grid: dict = {}
    runs = 1
    for item in items or []:
        shown = f"--vary {item}"
        if "=" not in item:
            raise _user_error(f"{shown}: expected NAME=V1,V2,... or NAME=A:B:N")
        name, spec = item.split("=", 1)
        name, spec = name.strip(), spec.strip()
        if not name or not spec:
            raise _user_error(f"{shown}: expected NAME=V1,V2,... or NAME=A:B:N")
        if name in grid:
            raise _user_error(f"{shown}: '{name}' is varied twice (give its values once)")
        if ":" in spec and "," not in spec:
            grid[name] = _linspace(spec, shown)
        else:
            grid[name] = [_value(v, shown) for v in spec.split(",") if v.strip()]
        if not grid[name]:
            raise _user_error(f"{shown}: no values")
        runs *= len(grid[name])
        if runs > MAX_RUNS:
            raise _user_error(f"{shown}: the grid has {runs} runs, more than the limit of "
                              f"{MAX_RUNS} (use fewer values)")
    return grid


def _linspace(spec: str, shown: str) -> list[float]:
    """``A:B:N`` -> N values from A to B (``A:B`` -> 5 values)."""
    parts = spec.split(":")
    if len(parts) not in (2, 3):
        raise _user_error(f"{shown}: A:B:N needs two numbers and a count, e.g. kp=1:10:5")
    try:
        a, b = _number(parts[0], shown), _number(parts[1], shown)
        n = int(parts[2]) if len(parts) > 2 else 5
    except ValueError:
        raise _user_error(f"{shown}: A:B:N needs two numbers and a count") from None
    if not 1 <= n <= MAX_RUNS:
        raise _user_error(f"{shown}: the count must be in 1..{MAX_RUNS}")
    return [float(v) for v in np.linspace(a, b, n)]


def parse_range(text: str) -> tuple[float, float]:
    try:
        a, b = text.split(":")
        lo, hi = _number(a, f"--range {text}"), _number(b, f"--range {text}")
    except ValueError:
        raise _user_error(f"--range {text}: expected A:B, e.g. --range 0:10") from None
    if lo == hi:
        raise _user_error(f"--range {text}: the two ends must differ")
    return lo, hi


def _import_guard(fn):
    def run(args):
        try:
            return fn(args)
        except ImportError as exc:
            raise _user_error(str(exc)) from None
        except ValueError as exc:
            raise _user_error(str(exc)) from None
    return run


def _outputs(args, table_flag: str = "-o", table: str = "output") -> Outputs:
    """The transaction of a command: its table (``-o``) and figure (``--plot``)."""
    out = Outputs()
    out.claim(getattr(args, table, None), table_flag)
    out.claim(getattr(args, "plot", None), "--plot", figure=True)
    return out


# -- sweep ----------------------------------------------------------------------------
def cmd_sweep(args):
    from ..analysis.sweep import sweep
    grid = parse_vary(args.vary)
    if not grid:
        raise _user_error("sweep needs at least one --vary NAME=V1,V2,...")
    with _outputs(args) as out:
        model = load_model(args.netlist, out, solver_settings(args))
        params = checked_sets(model, args.set)
        _check_grid(model, grid, params, args.vary)
        if args.metric:
            blame(f"--metric {args.metric}", output_name, model, args.metric)
        progress = False if args.no_progress else None
        table = sweep(model, grid, output=args.metric, jobs=args.jobs, backend=args.backend,
                      params=params, t_end=args.t_end,
                      t_step=args.t_step, y_ref=args.ref, relative_to=args.relative_to,
                      progress=progress,
                      scheduler=args.scheduler)
        info = table.meta
        print(f"{model.netlist.name}: {len(table)} runs in {info['wall_time']:.2f} s "
              f"({info['backend']}, {info['jobs']} job{'s' if info['jobs'] != 1 else ''}), "
              f"{len(table.failures)} failed")
        _print_table(table)
        if args.output:
            table.to_csv(args.output)
        if args.plot:
            table.plot(args.plot)
    wrote(args.output, args.plot)


def _check_grid(model, grid: dict, params: dict, items: list[str]) -> None:
    """Each --vary name is a parameter and each value has its unit (bounds are checked
    per run: a value out of bounds is a failed row of the table)."""
    from ..values import split_overrides
    for item, (name, values) in zip(items, grid.items()):
        blame(f"--vary {item}", check_param, model, name)
        for v in values:
            with flagged(f"--vary {item}"):
                blame(f"--vary {item}", split_overrides, model.netlist, model.param_names,
                      {**params, name: v}, model.dae.param_units)


def _print_table(table, limit: int = 30):
    """The rows, a failed run's error after it, and each doubt of the step metrics
    (``warning``) once in full, marked on the rows it concerns."""
    cols = [c for c in table.columns if c not in ("error", "warning")]
    doubts: dict[str, str] = {}
    print("  " + " ".join(f"{c:>10s}" for c in cols))
    for row in table[:limit]:
        cells = []
        for c in cols:
            v = row.get(c)
            cells.append(f"{v:>10.4g}" if isinstance(v, (int, float)) else f"{str(v):>10s}")
        line = "  " + " ".join(cells)
        if row.get("error"):
            line += f"  error: {row['error'][:100]}"
        if row.get("warning"):
            reasons = [w.split(":", 1) for w in row["warning"].split(" | ")]
            for reason, text in reasons:
                doubts.setdefault(reason, f"{reason}:{text}")
            line += "  warning: " + ", ".join(r for r, _ in reasons)
        print(line)
    if len(table) > limit:
        print(f"  ... {len(table) - limit} more rows")
    for text in doubts.values():
        print(f"  warning: {text}")


# -- bode -----------------------------------------------------------------------------
def cmd_bode(args):
    from ..analysis.frequency import bode_linear, bode_sweep, log_frequencies
    if args.f_min >= args.f_max:
        raise _user_error(f"--f-min {args.f_min:g} must be below --f-max {args.f_max:g}")
    _table_flag(args)
    with _outputs(args, table="output_file") as out:
        model = load_model(args.netlist, out, solver_settings(args))
        f = log_frequencies(args.f_min, args.f_max, args.points)
        params = checked_sets(model, args.set)
        _check_io(model, args)
        args.amplitude = _amplitude(model, args)
        ideal = _ideal(model, args)
        if args.method == "linear":
            if args.amplitude is not None:
                print("note: --amplitude is ignored by the linear method")
            res = bode_linear(model, args.input, args.output, f, params=params, ideal=ideal)
        else:
            res = bode_sweep(model, args.input, args.output, f, params=params,
                             amplitude=args.amplitude, jobs=args.jobs, backend=args.backend,
                             progress=False if args.no_progress else None, ideal=ideal)
        fc = res.cutoff()
        extra = ""
        if res.method == "sweep":
            extra = f", amplitude {res.meta['amplitude']:.4g}" + (
                f" via source '{res.meta['source']}'" if res.meta.get("source")
                else " (injected)")
        print(f"{model.netlist.name}: {res.method} frequency response "
              f"{args.output}/{args.input}{extra}: {len(f)} points "
              f"{args.f_min:g}..{args.f_max:g} Hz")
        print(f"  gain at {f[0]:.3g} Hz: {res.gain_dB[0]:.3f} dB; -3 dB at "
              + (f"{fc:.4g} Hz" if math.isfinite(fc) else "not reached"))
        if res.meta.get("errors"):
            for fk, err in res.meta["errors"].items():
                print(f"  failed at {fk:.4g} Hz: {err[:120]}")
        _save(args, res)
    wrote(args.output_file, args.plot)


def _y_flags(p, table: str) -> None:
    """``--y NAME``: the measured variable; ``-o``/``--output FILE`` the table, as in every
    command. A lone ``--output NAME`` (no ``--y``) is the old spelling of ``--y``."""
    p.add_argument("--y", metavar="NAME", help="output alias or variable (required)")
    p.add_argument("-o", dest="output_file", metavar=table,
                   help="write the table (also --output FILE)")
    p.add_argument("--output", metavar="FILE", help=argparse.SUPPRESS)


def _table_flag(args) -> None:
    """With ``--y`` given, ``--output`` is the table file (as ``-o``); without, it is the
    deprecated variable name, kept for old scripts."""
    if args.output is None or args.y is None:
        return
    if args.output_file is not None and args.output_file != args.output:
        raise _user_error(f"-o {args.output_file} and --output {args.output} are both the "
                          "table file: give one")
    args.output_file, args.output = args.output, None


def _the_y(args) -> str:
    """The variable of --y (or the deprecated --output NAME, with a note, on stdout as the
    other notes)."""
    if args.output is not None:
        print("note: --output NAME is deprecated for the measured variable; use --y NAME "
              "(-o FILE writes the table)")
        return args.output
    if args.y is None:
        raise _user_error("the following arguments are required: --y (the output alias or "
                          "variable to measure, e.g. --y x; formerly --output)")
    return args.y


def _check_io(model, args) -> None:
    """--input is a parameter and --y an output of the model (else exit 2 naming the
    flag); afterwards ``args.output`` is that variable."""
    flag = "--output" if args.output is not None else "--y"
    args.output = _the_y(args)
    blame(f"--input {args.input}", check_param, model, args.input)
    blame(f"{flag} {args.output}", output_name, model, args.output)


def _amplitude(model, args) -> float | None:
    """``--amplitude`` in SI units of ``--input``: a number, or a quantity of the input's
    dimension read as a difference (no gauge or degC offset); > 0, else exit 2."""
    if args.amplitude is None:
        return None
    from ..units import ANY, UnitError, to_si
    text = args.amplitude.strip().strip("'\"")
    unit = model.unit(args.input)
    try:
        value = to_si(float(text) if _is_number(text) else text,
                      ANY if unit in ("1", "") else unit, delta=True)
    except UnitError as exc:
        raise _user_error(f"--amplitude {text}: {exc} (the unit of --input {args.input} "
                          f"is {unit})") from None
    if value <= 0:
        raise _user_error(f"--amplitude {text}: must be positive")
    return value


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _ideal(model, args):
    """The ``--ideal`` expression, checked (exit 2 naming the flag), or None."""
    if args.ideal is None:
        return None
    from ..analysis.static import commanded
    blame(f"--ideal {args.ideal}", commanded, model, args.ideal, args.input, [])
    return args.ideal


def _save(args, result) -> None:
    """``-o`` CSV and ``--plot`` figure of an analysis result (in the open transaction);
    the figure's title is its own (the model's name, what it shows)."""
    if args.output_file:
        result.to_csv(args.output_file)
    if args.plot:
        result.plot(args.plot)


# -- steady ---------------------------------------------------------------------------
def cmd_steady(args):
    with _outputs(args) as out:
        model = load_model(args.netlist, out, solver_settings(args))
        params = checked_sets(model, args.set)
        op, shown, ev = _steady_report(model, params, args.t, args)
        if args.output:
            from ..result import write_atomic
            lines = ["name,value,unit"] + [f"{n},{op.values[n]:.12g},{op.units.get(n, '')}"
                                           for n in shown]
            write_atomic(args.output, "\n".join(lines) + "\n")
        if args.plot:
            if ev is None:
                raise _user_error("--plot draws the eigenvalues, and there are none")
            from ..analysis.plots import plot_poles
            plot_poles(ev, args.plot, title=f"{model.netlist.name}: eigenvalues at the "
                       "steady state")
    wrote(args.output, args.plot)


def _steady_report(model, params, t, args):
    """Solve and print the steady state and its eigenvalues: (op, names shown, ev);
    --rtol/--atol set the pseudo-transient's tolerances."""
    from ..analysis.linear import linearize
    from ..analysis.steady import steady_state
    tol = {k: v for k, v in solver_settings(args).items() if k != "max_step"}
    op = steady_state(model, params=params, t=t, **tol)
    print(f"{model.netlist.name}: steady state at t = {op.t:g} s ({op.method}); largest "
          f"rate {op.rate:.2g} nominal/s, algebraic residual {op.residual:.2g}")
    shown = list(dict.fromkeys(list(model.dae.aliases) + list(op.state_names)))
    print(op.table(shown))
    ev = None
    if model.dae.states:
        try:
            ev = linearize(model, [], [], params=params, op=op).eigenvalues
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
    return op, shown, ev


# -- static ---------------------------------------------------------------------------
def cmd_static(args):
    from ..analysis.static import static_characteristic
    lo, hi = parse_range(args.range)
    _table_flag(args)
    with _outputs(args, table="output_file") as out:
        model = load_model(args.netlist, out, solver_settings(args))
        _check_io(model, args)
        params = checked_sets(model, args.set)
        sr = static_characteristic(model, args.input, args.output, lo, hi, period=args.period,
                                   cycles=args.cycles, params=params, ideal=_ideal(model, args))
        h = sr.hysteresis()
        print(f"{model.netlist.name}: static characteristic {args.output} vs {args.input} "
              f"over {lo:g}..{hi:g}, period {args.period:g} s: output "
              f"{np.min(sr.y):.5g}..{np.max(sr.y):.5g}, hysteresis "
              + (f"{h:.4g}" if math.isfinite(h) else "n/a"))
        _save(args, sr)
    wrote(args.output_file, args.plot)


# -- plot -----------------------------------------------------------------------------
def _distinct(data) -> list[str]:
    """The columns of a result CSV, without a later column equal to an earlier one (an
    output alias and the state it names are written twice: one curve)."""
    out = []
    for n in data.names:
        if not any(np.array_equal(data[n], data[m]) for m in out):
            out.append(n)
    return out


def cmd_plot(args):
    """``sepp-net plot``: columns of a result CSV against time, in the style of
    ``simulate --plot`` (units from --netlist, else the header, else the names)."""
    from ..calibrate.data import read_csv
    from ..plot import plot_result, titled
    from ..result import Result
    path = Path(args.result)
    with Outputs() as out:
        out.claim(args.output, "-o", figure=True)
        out.protect(path, "result CSV")
        data = read_csv(path, from_zero=False)     # NaN, backwards time, twice a column
        names = [n.strip() for n in args.y.split(",")] if args.y else _distinct(data)[:6]
        for n in names:
            if n not in data.columns:
                import difflib
                close = difflib.get_close_matches(n, data.names, n=3)
                raise _user_error(f"{path}: no column '{n}'"
                                  + (f" (did you mean {', '.join(close)}?)" if close else
                                     f" (columns: {', '.join(data.names)})"))
        model = load_model(args.netlist, out) if args.netlist else None
        res = Result(data.time, data.columns, {}, names, names=data.names,
                     units={n: _column_unit(model, data, n) for n in data.names})
        _say_guessed(res, names, data if model is None else None)
        title = args.title or titled(model.netlist.name if model else path.name)
        if args.step_metrics:
            _plot_step(res, names[0], args, title)
        else:
            plot_result(res, names, args.output, title=title,
                        panels=None if args.y else _declared_panels(model, data))
    wrote(args.output)


def _declared_panels(model, data) -> list[list[str]] | None:
    """The netlist's ``plot:`` panels when the CSV has every column they name (the figure
    ``simulate --plot`` draws), else None."""
    panels = model.netlist.plot if model is not None else []
    if panels and all(n in data.columns for p in panels for n in p):
        return [list(p) for p in panels]
    return None


def _say_guessed(res, names, data) -> None:
    """Say which plotted units were guessed from column names (a bare CSV header with no
    --netlist): a spool's ``valve.x`` is read as m like a rod's ``x``."""
    guessed = [n for n in names if data is not None and not data.units.get(n)]
    if guessed:
        print("units guessed from the column names: "
              + ", ".join(f"{n} [{res.unit(n)}]" for n in guessed)
              + " (exact ones: --netlist NETLIST, or a CSV written by simulate --units)")


def _column_unit(model, data, name: str) -> str:
    """The SI unit of a CSV column: the netlist's (``--netlist``), else the SI unit of
    the one its header gives (``x [mm]`` is read as m), else one guessed from its name."""
    from ..analysis.plots import guess_unit
    if model is not None and model.unit(name) != "1":
        return model.unit(name)
    written = data.units.get(name)
    if written:
        return _si_unit(written)
    return guess_unit(name, data[name]) if model is None else "1"


def _si_unit(written: str) -> str:
    """The SI unit a column written in ``written`` is read into (read_csv converts the
    values): the unit itself when SI (``1/s``), Pa for a gauge pressure (``bar(g)``,
    ``psig``), else the SI unit of its dimension (mm -> m)."""
    from ..calibrate.data import si_conversion
    from ..units import named_unit_of, unit, unmarked
    if si_conversion(written) == (1.0, 0.0):
        return unmarked(written)                                     # Pa abs: Pa
    return named_unit_of(unit(unmarked(written)).dimensionality)   # barg, degC: Pa, K


def _plot_step(res, name: str, args, title: str) -> None:
    """``plot --step-metrics``: the step response of ``name`` with T63, T90, Td, Ts."""
    from ..analysis.metrics import step_metrics, step_warnings
    from ..analysis.plots import plot_step
    m = step_metrics(res.time, res[name], t_step=args.t_step)
    units = {"overshoot": " %", "final": "" if res.unit(name) == "1" else f" {res.unit(name)}"}
    print(f"{name}: " + ", ".join(f"{k} {v:.4g}{units.get(k, ' s')}"
                                  for k, v in m.to_dict().items() if k != "ss_error"))
    for text in step_warnings(res.time, res[name], t_step=args.t_step):
        print(f"  warning: {name}: {text}")
    plot_step(res.time, res[name], m, t_step=args.t_step, path=args.output,
              title=args.title or f"{title}: step response of {name}", name=name,
              unit=res.unit(name))


# -- registration ----------------------------------------------------------------------
def _ideal_flag(p) -> None:
    p.add_argument("--ideal", metavar="'$EXPR'", help="the output the input commands, an "
                   "expression of netlist parameters using the input (e.g. '$u_ref / 25' "
                   "for a 25 V/m transducer): static draws it as the ideal line, bode "
                   "normalises the gain to it")


def register(sub) -> None:
    """Add the analysis subcommands to the ``sepp-net`` parser."""
    def common(p, plot=True):
        p.add_argument("netlist")
        p.add_argument("--set", action="append", metavar="NAME=VALUE",
                       help="change a parameter for every run (units allowed)")
        if plot:
            p.add_argument("--plot", metavar="FIG.png", help="figure file (PNG, PDF, SVG)")
        solver_flags(p)

    def backends(p):
        p.add_argument("--jobs", type=count(1, MAX_JOBS), default=1,
                       help="parallel runs (default 1)")
        p.add_argument("--backend", choices=("serial", "processes", "dask"),
                       help="default: serial for 1 job, processes otherwise")
        p.add_argument("--no-progress", action="store_true", help="no progress bar")

    p = sub.add_parser("sweep", help="run a parameter grid; step metrics per run",
                       description="Run every combination of the --vary values on one "
                       "compiled model; one CSV row per run: the varied parameters, then "
                       "T63, T90, Td, Ts, overshoot, final, ss_error of --metric.")
    common(p)
    p.add_argument("--vary", action="append", metavar="NAME=V1,V2,...",
                   help="values of a parameter (or NAME=A:B:N, N values from A to B; "
                   f"at most {MAX_RUNS} runs in all)")
    p.add_argument("--metric", metavar="OUTPUT", help="output to measure (default: the "
                   "first output alias)")
    p.add_argument("--ref", metavar="Y_REF", help="reference for ss_error: a number, "
                   "'$expr' of netlist parameters (e.g. '$u_ref/25') or a variable name")
    p.add_argument("--t-step", metavar="T", help="time of the step: a number, '$expr' or "
                   "parameter name (default: $t_step, or the step source's t_step, or 0)")
    p.add_argument("--relative-to", choices=("final", "ref"), default="final",
                   help="bands and overshoot against the reached final value (default, as "
                   "MATLAB's stepinfo) or the reference --ref (the commanded value)")
    p.add_argument("--t-end", type=duration, help="simulated time per run [s] (or '500 ms')")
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
    _y_flags(p, "BODE.csv")
    p.add_argument("--method", choices=("linear", "sweep"), default="linear")
    p.add_argument("--f-min", type=positive, default=0.01, help="[Hz] (default 0.01)")
    p.add_argument("--f-max", type=positive, default=10.0, help="[Hz] (default 10)")
    p.add_argument("--points", type=count(1, MAX_FREQUENCIES), default=30,
                   help=f"log-spaced frequencies (30; at most {MAX_FREQUENCIES})")
    p.add_argument("--amplitude", help="sine amplitude in input units or with a unit, "
                   "'0.1 bar' (a difference: 0.1 barg is 0.1 bar too) (sweep)")
    _ideal_flag(p)
    backends(p)
    p.set_defaults(func=_import_guard(cmd_bode))

    p = sub.add_parser("steady", help="steady state (operating point) and eigenvalues")
    common(p)
    p.add_argument("--t", type=non_negative, help="time at which sources are evaluated (default: "
                   "the netlist's t_end)")
    p.add_argument("-o", "--output", metavar="STEADY.csv", help="name,value,unit table")
    p.set_defaults(func=_import_guard(cmd_steady))
    p.description = ("Solve 0 = ode, 0 = alg for a consistent equilibrium (Newton, then a "
                     "pseudo-transient); print the outputs and states and the eigenvalues of "
                     "the linearisation; --plot draws the eigenvalues.")

    p = sub.add_parser("static", help="static characteristic: slow triangle of an input")
    common(p)
    p.add_argument("--input", required=True, metavar="PARAM", help="input parameter")
    _y_flags(p, "STATIC.csv")
    p.add_argument("--range", required=True, metavar="A:B", help="input range (SI units)")
    p.add_argument("--period", type=duration, default=20.0, help="triangle period [s] (20)")
    p.add_argument("--cycles", type=count(1, MAX_CYCLES), default=1,
                   help=f"periods to run (1; at most {MAX_CYCLES})")
    _ideal_flag(p)
    p.set_defaults(func=_import_guard(cmd_static))

    p = sub.add_parser("plot", help="plot a result CSV against time")
    p.add_argument("result", metavar="RESULT.csv")
    p.add_argument("--y", metavar="A,B,...", help="columns to plot, one panel per unit "
                   "(default: the --netlist's plot: panels, else the first six columns)")
    p.add_argument("-o", "--output", required=True, metavar="FIG.png")
    p.add_argument("--netlist", help="take the units from this netlist (else guessed from "
                   "the names)")
    p.add_argument("--title")
    p.add_argument("--step-metrics", action="store_true", help="mark T63, T90, Td, Ts of "
                   "the first --y column (a step at --t-step)")
    p.add_argument("--t-step", type=finite, default=0.0, help="time of the step [s] (0)")
    p.set_defaults(func=_import_guard(cmd_plot))
