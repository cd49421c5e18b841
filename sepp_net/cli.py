"""The ``sepp-net`` command.

Exit status: 0 ok; 2 a mistake in the user's input (one line per error,
``FILE:LINE: where: what (hint)``); 3 a solver failure (time, states, what to try).
No traceback unless ``--debug``.
"""
from __future__ import annotations

import argparse
import importlib
import sys
import traceback

from .errors import NetlistError, SolverError, UserError

# modules that add subcommands: each has register(subparsers, common)
_EXTENSIONS = ("sepp_net.analysis.cli", "sepp_net.calibrate.cli")


def parse_set(items: list[str] | None) -> dict:
    """``--set NAME=VALUE`` items -> {name: float or quantity string}."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise UserError(f"--set {item}: expected NAME=VALUE, e.g. --set supply.p='6 bar'")
        name, value = item.split("=", 1)
        value = value.strip().strip("'\"")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            out[name.strip()] = value
    return out


def load_model(path):
    from . import compile, load
    return compile(load(path))


def cmd_simulate(args):
    from .plot import default_plot_names, plot_result
    if args.t_end is not None and not 0 < args.t_end < float("inf"):
        raise UserError(f"--t-end {args.t_end:g}: the simulated time must be positive and "
                        "finite")
    model = load_model(args.netlist)
    res = model.simulate(t_end=args.t_end, params=parse_set(args.set), jit=args.jit)
    m = res.meta
    print(f"{model.netlist.name}: simulated {m['t_end']:g} s in {m['wall_time']:.3f} s wall, "
          f"{m['steps']} steps, {len(res.time)} points")
    if args.summary:
        from .analysis.energy import air_consumption_report
        print(air_consumption_report(model, res))
    if args.output:
        res.to_csv(args.output)
        print(f"wrote {args.output}")
    if args.plot:
        plot_result(res, default_plot_names(res), args.plot, title=model.netlist.name)
        print(f"wrote {args.plot}")


def cmd_check(args):
    model = load_model(args.netlist)
    model.param_vector()          # every parameter value resolves and is within its bounds
    c = model.dae.counts
    print(f"{args.netlist}: ok: " + ", ".join(f"{v} {k}" for k, v in c.items())
          + f", {len(model.param_names)} parameters")
    for imp in model.netlist.imports:    # imports run code: say which (docs/reliability.md)
        outside = " (outside the netlist's folder)" if imp.outside else ""
        print(f"{imp.loc.file}:{imp.loc.line}: runs code from {imp.path}{outside}")


def cmd_components(args):
    from .component import REGISTRY, load_library, lookup
    load_library()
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
        print(f"  {k:14s} {p['domain']}{extra}  {p['doc']}")
    print("parameters:")
    for k, p in d["params"].items():
        bounds = ""
        if p["min"] is not None or p["max"] is not None:
            bounds = f" [{'' if p['min'] is None else p['min']}..{'' if p['max'] is None else p['max']}]"
        default = "required" if p["default"] is None else repr(p["default"])
        print(f"  {k:14s} [{p['unit']}] default {default}{bounds}  {p['doc']}")
    if d["states"]:
        print("states:")
        for k, s in d["states"].items():
            print(f"  {k:14s} [{s['unit']}] start {s['start']!r}  {s['doc']}")
    if d["outputs"]:
        print("outputs:")
        for k, o in d["outputs"].items():
            print(f"  {k:14s} [{o['unit']}]  {o['doc']}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sepp-net", description=__doc__.splitlines()[0])
    parser.add_argument("--debug", action="store_true", help="show Python tracebacks")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="simulate a netlist")
    p.add_argument("netlist")
    p.add_argument("-o", "--output", help="CSV file of the recorded variables")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="change a parameter (netlist-level or component.param; units allowed)")
    p.add_argument("--t-end", type=float, help="simulated time [s]")
    p.add_argument("--plot", help="figure file (PNG, PDF, SVG)")
    p.add_argument("--summary", action="store_true", help="air consumption and energy")
    p.add_argument("--jit", action="store_true", help="compile the model to C (needs gcc)")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("check", help="validate a netlist and print its size")
    p.add_argument("netlist")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("components", help="list component types, or describe one")
    p.add_argument("type", nargs="?")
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
    args = parser.parse_args(argv)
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
        print(f"sepp-net: {exc.strerror or exc}: {exc.filename or ''}", file=sys.stderr)
        code = 2
    except KeyboardInterrupt:
        print("sepp-net: interrupted", file=sys.stderr)
        return 130
    if args.debug:
        traceback.print_exc()
    return code


if __name__ == "__main__":
    sys.exit(main())
