"""The ``sepp-net`` command.

Exit status: 0 ok; 2 a mistake in the user's input (one line per error,
``FILE:LINE: where: what (hint)``); 3 a solver failure (time, states, what to try).
No traceback unless ``--debug``.
"""
from __future__ import annotations

import argparse
import contextlib
import difflib
import importlib
import math
import sys
import traceback
import warnings

from ..errors import NetlistError, SolverError, UserError
from ..outputs import Outputs

# modules that add subcommands: each has register(subparsers, common)
_EXTENSIONS = ("sepp_net.cli.analysis", "sepp_net.cli.diagnose", "sepp_net.cli.fmu")


# -- arguments ----------------------------------------------------------------------
MAX_JOBS = 1_024            # --jobs of every command that runs in parallel


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``sepp-net: --flag: what (see ... --help)``, exit 2."""

    def error(self, message):
        message = message.removeprefix("argument ")
        self.exit(2, f"sepp-net: {message} (see '{self.prog} --help')\n")


def finite(text: str) -> float:
    """argparse type: a finite number (NaN and infinity are refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text} is not a finite number")
    return value


def positive(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = finite(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text}: must be positive")
    return value


def duration(text: str) -> float:
    """argparse type: a time > 0, in s or with a unit, as in a netlist ('500 ms')."""
    try:
        float(text)
        return positive(text)                 # a number: in s, and checked as one
    except ValueError:
        pass
    from ..units import UnitError, to_si
    try:
        value = to_si(text, "s")
    except UnitError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text}: must be positive")
    return value


def non_negative(text: str) -> float:
    """argparse type: a finite number >= 0."""
    value = finite(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text}: must be >= 0")
    return value


def count(lo: int, hi: int):
    """argparse type: an integer in [lo, hi] (the upper limit keeps a typo from hanging)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{value} is outside {lo}..{hi}")
        return value
    parse.__name__ = "count"
    return parse


def parse_set(items: list[str] | None) -> dict:
    """``--set NAME=VALUE`` items -> {name: float or quantity string}; numbers finite."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise UserError(f"--set {item}: expected NAME=VALUE, e.g. --set supply.p='6 bar'")
        name, value = item.split("=", 1)
        name, value = name.strip(), value.strip().strip("'\"")
        if not name or not value:
            raise UserError(f"--set {item}: expected NAME=VALUE, e.g. --set supply.p='6 bar'")
        try:
            out[name] = float(value)
        except ValueError:
            out[name] = value
            continue
        if not math.isfinite(out[name]):
            raise UserError(f"--set {item}: {value} is not a finite number")
    return out


def blame(what: str, check, *args, **kw):
    """``check(*args, **kw)``; its NetlistError becomes one UserError line ``what: message``:
    a value given on the command line is not a mistake on a line of the netlist."""
    try:
        return check(*args, **kw)
    except NetlistError as exc:
        prob = exc.problems[0]
        notes = [prob.hint] if prob.hint else []
        if prob.file and prob.line:
            notes.append(f"declared on line {prob.line} of {prob.file}")
        hint = f" ({'; '.join(notes)})" if notes else ""
        raise UserError(f"{what}: {prob.message}{hint}") from None


@contextlib.contextmanager
def flagged(what: str):
    """Plausibility warnings of the values of a flag (``--set supply.p=6``: 6 Pa) printed
    as ``sepp-net: warning: --set supply.p=6: ...``; other warnings pass on."""
    from ..values import PlausibilityWarning
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PlausibilityWarning)
        yield
    for w in caught:
        if issubclass(w.category, PlausibilityWarning):
            print(f"sepp-net: warning: {what}: {w.message}", file=sys.stderr)
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """A plausibility warning as one line, ``sepp-net: warning: FILE:LINE: ...``."""
    from ..values import PlausibilityWarning
    if issubclass(category, PlausibilityWarning):
        print(f"sepp-net: warning: {message}", file=sys.stderr)
    else:
        _SHOW_WARNING(message, category, filename, lineno, file, line)


_SHOW_WARNING = warnings.showwarning


def checked_sets(model, items: list[str] | None) -> dict:
    """The ``--set`` overrides, each tried on the model: a mistake names the --set item,
    not a netlist line (the netlist itself is checked first, without overrides)."""
    sets = parse_set(items)
    model.parameter_values()
    for name, value in sets.items():
        shown = f"--set {name}={value:g}" if isinstance(value, float) else f"--set {name}={value}"
        with flagged(shown):
            values = blame(shown, model.parameter_values, params={name: value})
        bad = [k for k, v in values.items() if not math.isfinite(v)]
        if bad:
            raise UserError(f"{shown}: gives {bad[0]} = {values[bad[0]]} (a finite value is "
                            "needed)")
    return sets


def load_model(path, out: Outputs | None = None, settings: dict | None = None):
    """Load and compile a netlist; ``out`` learns its files (netlist, subsystems,
    imports) as inputs, so that no output can overwrite one of them. ``settings``
    (``--rtol``, ``--atol``, ``--max-step``: :func:`solver_settings`) replace the
    netlist's ``simulation:`` values for every run of the command."""
    from .. import compile, load
    if out is not None:
        out.protect(path, "netlist")
    net = load(path)
    if out is not None:
        out.protect(net.source_files[1:], "file the netlist reads")
    net.simulation.update(settings or {})
    return compile(net)


def plot_names(res, text: str | None) -> list[str]:
    """The ``--y A,B`` names, each checked against ``res`` (a result or a compiled model:
    anything with ``names``; unknown: exit 2 with the nearest names)."""
    if not text:
        return []
    names = [n.strip() for n in text.split(",") if n.strip()]
    for n in names:
        if n not in res.names:
            close = difflib.get_close_matches(n, res.names, n=3)
            raise UserError(f"--y {n}: not a variable of the model"
                            + (f" (did you mean {' or '.join(close)}?)" if close else ""))
    return names


def wrote(*paths) -> None:
    for p in paths:
        if p:
            print(f"wrote {p}")


# -- commands ---------------------------------------------------------------------------
def cmd_simulate(args):
    failed = None
    with Outputs() as out:
        out.claim(args.output, "-o")
        out.claim(args.plot, "--plot", figure=True)
        model = load_model(args.netlist, out, solver_settings(args))
        params = checked_sets(model, args.set)
        if args.plot and not args.y:
            from ..plot import check_panels
            check_panels(model)              # a wrong plot: entry stops before the run
        y = plot_names(model, args.y) if args.plot else []    # and so does a wrong --y
        try:
            res = model.simulate(t_end=args.t_end, output_step=args.output_step,
                                 params=params, jit=args.jit)
        except SolverError as exc:       # keep what was computed up to it, then exit 3
            if exc.partial is None:
                raise
            failed, res = exc, exc.partial
        if failed is None:
            _say_run(model, res, args)
        if args.output:
            res.to_csv(args.output, units=args.units)
        if args.plot and len(res.time) > 1:
            res.plot(args.plot, names=y or None)
    until = f" (up to t = {res.time[-1]:.6g} s, where the run failed)" if failed else ""
    wrote(*(f"{p}{until}" for p in (args.output, args.plot) if p))
    if failed is not None:
        raise failed


def _say_run(model, res, args) -> None:
    m = res.meta
    print(f"{model.netlist.name}: simulated {m['t_end']:g} s in {m['wall_time']:.3f} s "
          f"wall, {m['steps']} steps, {len(res.time)} points"
          + (f", {len(res.events)} events (in the CSV footer)" if res.events else ""))
    if args.summary:
        from ..reports import report, reports_for
        names = reports_for(model)        # the libraries' reports: the air report ...
        print("\n".join(str(report(res, n)) for n in names) if names
              else "--summary: no report applies to this model")


def solver_settings(args) -> dict:
    """``--rtol``, ``--atol``, ``--max-step`` of a command that integrates (None: the
    netlist's ``simulation:`` value)."""
    return {k: getattr(args, k, None) for k in ("rtol", "atol", "max_step")
            if getattr(args, k, None) is not None}


def solver_flags(p) -> None:
    """Add ``--rtol``, ``--atol``, ``--max-step`` to a command that integrates."""
    p.add_argument("--rtol", type=positive, help="relative tolerance (default: the "
                   "netlist's simulation: rtol, else 1e-6)")
    p.add_argument("--atol", type=positive, help="absolute tolerance, scaled by each "
                   "state's nominal value (default: simulation: atol, else 1e-6)")
    p.add_argument("--max-step", type=non_negative, help="largest integrator step [s] "
                   "(0: no limit; default: simulation: max_step)")


def cmd_check(args):
    from ..values import PlausibilityWarning
    with warnings.catch_warnings():      # check lists them below, as notes
        warnings.simplefilter("ignore", PlausibilityWarning)
        model = load_model(args.netlist, settings=solver_settings(args))
    model.param_vector()          # every parameter value resolves and is within its bounds
    model.initialise()            # consistent values at t = 0 and IDAS's first steps
    c = model.dae.counts
    print(f"{args.netlist}: ok: " + ", ".join(f"{v} {k}" for k, v in c.items())
          + f", {len(model.param_names)} parameters")
    joined = joined_sets(model.netlist)
    print(f"  {c['connection sets']} connection sets: {joined} joined by connections:, "
          f"{c['connection sets'] - joined} other (a port left open, or joined inside a "
          "composite, is a set of its own)")
    for note in model.dae.node_notes:    # port volumes added, storages merged (nodes.py)
        print(note)
    for imp in model.netlist.imports:    # imports run code: say which (docs/reliability.md)
        outside = " (outside the netlist's folder)" if imp.outside else ""
        print(f"{imp.loc.file}:{imp.loc.line}: runs code from {imp.path}{outside}")
    from ..values import plausibility_notes
    for note in plausibility_notes(model.netlist, model.dae.param_units):   # p: 7 is 7 Pa
        print(f"{note} [note]")


def joined_sets(net) -> int:
    """How many connection sets the netlist's ``connections:`` make (entries sharing a
    port are one set)."""
    from ..graphs import connected_sets     # not networkx: ~0.1 s of a check's start-up
    ends = [conn.ends for conn in net.connections]
    return len(connected_sets([e for es in ends for e in es],
                              [pair for es in ends for pair in zip(es, es[1:])]))


def cmd_components(args):
    from ..component import REGISTRY, load_library, lookup
    from ..netlist import import_parts
    load_library()
    for path in args.imports or []:
        import_parts(path)
    if not args.type:
        for name in sorted(REGISTRY):
            doc = (REGISTRY[name].__doc__ or "").strip().splitlines()
            print(f"{name:34s} {doc[0] if doc else ''}")
        return
    try:
        cls = lookup(args.type)
    except KeyError as exc:
        close = exc.args[1] if len(exc.args) > 1 else []
        raise UserError(f"unknown component type '{args.type}'"
                        + (f" (did you mean {' or '.join(close)}?)" if close else "")) from None
    d = cls.describe()
    print(f"{d['type']}\n  {d['doc']}\n")
    print("ports:")
    for k, p in d["ports"].items():
        extra = "" if p.get("required", True) else " (optional)"
        unit = f" [{p.get('rule', p['unit'])}]" if "unit" in p else ""
        print(f"  {k:14s} {p['domain']}{unit}{extra}  {p['doc']}")
    print("parameters:")
    for k, p in d["params"].items():
        bounds = ""
        if p["min"] is not None or p["max"] is not None:
            bounds = f" [{'' if p['min'] is None else p['min']}..{'' if p['max'] is None else p['max']}]"
        default = "required" if p["default"] is None else repr(p["default"])
        if p.get("plausible"):
            bounds += " plausible " + "..".join("" if v is None else f"{v:g}"
                                                for v in p["plausible"])
        print(f"  {k:14s} [{p.get('rule', p['unit'])}] default {default}{bounds}  {p['doc']}")
    if d["states"]:
        print("states:")
        for k, s in d["states"].items():
            print(f"  {k:14s} [{s.get('rule', s['unit'])}] start {s['start']!r}  {s['doc']}")
    if d["outputs"]:
        print("outputs:")
        for k, o in d["outputs"].items():
            print(f"  {k:14s} [{o.get('rule', o['unit'])}]  {o['doc']}")
    for note in _unit_notes(d):
        print(note)


def _unit_notes(d: dict) -> list[str]:
    """What the bracketed units of a signal type's listing mean, for those it shows."""
    shown = [(e.get("domain"), e.get("rule", e.get("unit"))) for part in
             ("ports", "params", "states", "outputs") for e in d[part].values()]
    notes = []
    if any(u == "*" for _, u in shown):
        notes.append("  [*]  any unit: inferred from what is connected, or from the "
                     "value's unit in the netlist")
    if any(e.get("rule") for part in ("ports", "params", "states", "outputs")
           for e in d[part].values()):
        notes.append("  [k·u], [y], ...  the unit of that product of this type's names "
                     "(k: 25 V/m times u in m is V)")
    if any(dom and dom.startswith("signal") and u == "1" for dom, u in shown):
        notes.append("  [1] on a signal port  no unit declared: it agrees with a signal of any "
                     "unit")
    return (["signal units (docs/netlist_format.md, Signal units):"] + notes) if notes else []


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="sepp-net", description=__doc__.splitlines()[0])
    parser.add_argument("--debug", action="store_true", help="show Python tracebacks")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="simulate a netlist")
    p.add_argument("netlist")
    p.add_argument("-o", "--output", help="CSV file of the recorded variables")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="change a parameter (netlist-level or component.param; units allowed)")
    p.add_argument("--t-end", type=duration, help="simulated time [s] (or '500 ms')")
    p.add_argument("--units", action="store_true", help="CSV header 'name [unit]' "
                   "(time [s],x [m],...) instead of the bare names")
    p.add_argument("--output-step", type=duration, help="output grid step [s] (default: "
                   "the netlist's simulation: output_step)")
    p.add_argument("--plot", help="figure file (PNG, PDF, SVG)")
    p.add_argument("--y", metavar="A,B,...", help="what --plot draws, one panel per "
                   "unit (default: the netlist's plot: panels, else its outputs by unit)")
    p.add_argument("--summary", action="store_true",
                   help="the reports that apply (air consumption and energy)")
    p.add_argument("--jit", action="store_true", help="compile the model to C (needs gcc)")
    solver_flags(p)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("check", help="validate a netlist, print its size and the node rule's "
                       "decisions, and start it at t = 0")
    p.add_argument("netlist")
    solver_flags(p)
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("components", help="list component types, or describe one")
    p.add_argument("type", nargs="?")
    p.add_argument("--import", dest="imports", action="append", metavar="FILE.py",
                   help="first run a Python file of custom components (as a netlist's "
                   "imports:); repeatable")
    p.set_defaults(func=cmd_components)

    for modname in _EXTENSIONS:
        try:
            module = importlib.import_module(modname)
        except ModuleNotFoundError as exc:
            if exc.name != modname:
                raise
            continue
        module.register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    warnings.showwarning = _show_warning
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:          # --help (0) or a one-line argument error (2)
        return exc.code
    try:
        args.func(args)
        return 0
    except NetlistError as exc:
        for prob in exc.problems:
            print(str(prob), file=sys.stderr)
        code = 2
    except UserError as exc:
        print(f"sepp-net: {exc}", file=sys.stderr)
        code = 2
    except SolverError as exc:
        print(f"sepp-net: solver failure: {exc}", file=sys.stderr)
        code = 3
    except BrokenPipeError:                # output piped into e.g. head: stop quietly
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"sepp-net: {where}{exc.strerror or exc}", file=sys.stderr)
        code = 2
    except KeyboardInterrupt:
        print("sepp-net: interrupted", file=sys.stderr)
        return 130
    if args.debug:
        traceback.print_exc()
    return code


if __name__ == "__main__":
    sys.exit(main())
