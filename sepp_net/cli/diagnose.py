"""``sepp-net effects`` and ``sepp-net diagnose`` (registered by the core CLI).

* ``sepp-net effects [--json] [--netlist NET.yaml]``: the effects of the installed
  libraries (and of the Python files NET.yaml imports).
* ``sepp-net effects add NETLIST EFFECT [--at COMPONENT] [--set NAME=VALUE ...] -o OUT``:
  a new, valid, runnable netlist with the effect inserted.
* ``sepp-net diagnose NETLIST --data MEASURED.csv [--signals x,pA,pB] [--drive ref]
  [--json R.json] [--plot R.png] [--figures PREFIX] [--report R.md]
  [--write-netlist FIXED.yaml [--force]] [--jobs N] [--backend B [--scheduler ADDR]]
  [--max-effects K] [--effects IDS]
  [--units x=mm,pA=barg] [--map Pos_mm=x] [--quiet]``: a progress bar on stderr (tqdm)
  unless ``--quiet``; ``--write-netlist`` refuses a result that is not "explained" or
  has a flagged effect (exit 2, the other outputs written) unless ``--force``.

Exit status 2 for mistakes (netlist, data, options), 3 when the nominal model cannot
be simulated.
"""
from __future__ import annotations

import sys
import textwrap
from pathlib import Path

from ..analysis.parallel import BACKENDS
from .main import MAX_JOBS, count, parse_set
from ..outputs import Outputs, write_atomic

MAX_EFFECTS = 20            # diagnose --max-effects (the library has a dozen effects)


def _split(text):
    return [s.strip() for s in text.split(",") if s.strip()] if text else None


def _pairs(text, flag) -> dict[str, str]:
    """``a=b,c=d`` -> {a: b, c: d}; a UserError naming ``flag`` otherwise."""
    from ..errors import UserError
    out = {}
    for item in _split(text) or []:
        key, eq, value = item.partition("=")
        if not eq or not key.strip() or not value.strip():
            raise UserError(f"{flag} {item}: expected NAME=VALUE, e.g. {flag} "
                            + ("x=mm,pA=barg" if flag == "--units" else "Pos_mm=x"))
        out[key.strip()] = value.strip()
    return out


class _ProgressBar:
    """A tqdm bar per stage of the diagnosis (``progress=`` of :func:`.diagnose`)."""

    def __init__(self):
        self.bar, self.stage = None, None

    def __call__(self, stage: str, done: int, total: int) -> None:
        from tqdm import tqdm
        if stage != self.stage:
            self.close()
            self.bar = tqdm(total=total, desc=stage, unit="fit", file=sys.stderr,
                            leave=True, dynamic_ncols=True)
            self.stage = stage
        self.bar.n = done
        self.bar.refresh()

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def cmd_effects(args):
    from ..calibrate import effects as fx
    if getattr(args, "effects_command", None) == "add":
        return cmd_effects_add(args)
    if args.from_netlist:
        from ..netlist import load
        load(args.from_netlist)              # its imports: may declare effects
    if args.json:
        from ..calibrate.report import to_json
        sys.stdout.write(to_json([e.describe() for e in fx.EFFECTS.values()]))
        return
    for e in fx.EFFECTS.values():
        print(f"{e.id}  (at {', '.join(e.applies_to)}"
              + (" / the whole netlist" if e.whole_netlist else "") + ")")
        for line in textwrap.wrap(e.description, 84):
            print(f"    {line}")
        for name, p in e.params.items():
            f, label = p.show_factor()
            unit = f" {label or p.unit}" if p.unit != "*" else ""
            print(f"    {name:10s} default {p.default * f:g}{unit}, "
                  f"range [{p.min * f:g}, {p.max * f:g}]{unit}"
                  + (" (SI, the unit of the reading)" if p.unit == "*" else "")
                  + f": {p.doc}")
        print()
    print("Insert one: sepp-net effects add NETLIST EFFECT [--at COMPONENT] "
          "[--set NAME=VALUE] -o OUT.yaml")


def cmd_effects_add(args):
    with Outputs() as tx:               # the netlist is written only if it compiles
        message = _effects_add(args, tx)
    print(message)


def _effects_add(args, tx: Outputs) -> str:
    from .. import compile as compile_model
    from ..calibrate import effects as fx
    src = Path(args.netlist)
    tx.claim(args.output, "-o")
    tx.protect(src, "input netlist")
    from ..netlist import load
    net = load(src)                        # first: its imports may declare the effect
    effect = fx.get(args.effect)
    values = fx.parse_values(effect, parse_set(args.set))
    net, pl, over = fx.apply_effect(net, effect, at=args.at, values=values)
    out = Path(args.output)
    tx.protect(net.source_files[1:], "file the netlist reads")
    model = compile_model(net)             # a runnable netlist, or nothing written
    from ..calibrate.measure import readings
    from ..calibrate.report import fmt_param
    read = readings(net).get(pl.at)        # the unit of a reading (as the diagnosis)
    unit = read.unit if read and read.sensor else (
        model.unit(pl.at) if pl.at in net.outputs else None)
    full = {**effect.defaults(), **values}
    shown = ", ".join(fmt_param(effect.id, k, v, unit=unit) for k, v in full.items())
    header = (f"generated by: sepp-net effects add {src} {effect.id} --at {pl.at}\n"
              f"effect {effect.id} at {pl.at}: {shown}\n"
              f"sets: " + ", ".join(f"{k} = {v:.6g}" for k, v in over.items()))
    net.write(out, header=header)
    return f"wrote {out}: {effect.id} at {pl.at} ({shown})"


class RefusedNetlist(Exception):
    """--write-netlist refused (the other outputs are written)."""

    def __init__(self, path, why, written):
        super().__init__(why)
        self.path, self.why, self.written = path, why, written


def cmd_diagnose(args):
    from ..errors import UserError
    refused = None
    with Outputs() as tx:               # every output renamed together at the end
        try:
            written = _diagnose(args, tx)
        except RefusedNetlist as exc:
            refused, written = exc, exc.written
    for path in written:
        print(f"wrote {path}")
    if refused is not None:
        raise UserError(f"not writing {refused.path}: {refused.why} (the repaired netlist "
                        "would claim an explanation the data do not support; --force "
                        "writes it anyway)")


def _claim_outputs(args, tx: Outputs) -> None:
    """Every output of diagnose, before the run; the netlist and data are inputs."""
    from .. import load
    parts = [f"{args.figures}_{k}.png" for k in ("signals", "residuals", "ranking")] \
        if args.figures else []
    for flag, path, fig in (("--json", args.json, False), ("--plot", args.plot, True),
                            *(("--figures", p, True) for p in parts),
                            ("--report", args.report, False),
                            ("--write-netlist", args.write_netlist, False)):
        tx.claim(path, flag, figure=fig)
    tx.protect(args.netlist, "netlist")
    tx.protect(args.data, "measured data")
    tx.protect(load(args.netlist).source_files[1:], "file the netlist reads")


def _diagnose(args, tx: Outputs) -> list[str]:
    from ..calibrate.diagnose import diagnose
    _claim_outputs(args, tx)
    written = []
    bar = _ProgressBar() if not args.quiet else None

    def log(msg):
        if bar is not None:
            bar.close()
            print(msg, file=sys.stderr, flush=True)
    try:
        diag = diagnose(args.netlist, args.data, units=_pairs(args.units, "--units"),
                        rename=_pairs(args.map, "--map"), signals=_split(args.signals),
                        drive=_split(args.drive), jobs=args.jobs,
                        max_effects=args.max_effects, log=log, effects=_split(args.effects),
                        progress=bar, backend=args.backend, scheduler=args.scheduler)
    finally:
        if bar is not None:
            bar.close()
    print(diag.summary())
    if args.json:
        diag.to_json(args.json)
        written.append(args.json)
    if args.plot:
        diag.plot(args.plot)
        written.append(args.plot)
    if args.figures:
        written += diag.plot_parts(args.figures)
    if args.report:
        fig = None
        if args.plot:
            import os
            fig = os.path.relpath(Path(args.plot).resolve(), Path(args.report).resolve().parent)
        diag.to_markdown(args.report, figure=fig)
        written.append(args.report)
    if args.write_netlist:
        if diag.refusal and not args.force:
            raise RefusedNetlist(args.write_netlist, diag.refusal, written)
        diag.repaired_netlist(args.write_netlist)
        written.append(args.write_netlist)
    return written


def register(sub):
    p = sub.add_parser("effects", help="the library of candidate effects; 'effects add' "
                       "inserts one into a netlist",
                       description="List the candidate effects (sepp-net effects [--json]) or "
                                   "insert one into a netlist (sepp-net effects add ...).")
    p.add_argument("--json", action="store_true", help="the list as JSON")
    p.add_argument("--netlist", dest="from_netlist", metavar="NETLIST",
                   help="also the effects declared by this netlist's imports:")
    esub = p.add_subparsers(dest="effects_command")
    a = esub.add_parser("add", help="write a netlist with an effect inserted")
    a.add_argument("netlist")
    a.add_argument("effect", help="effect id, e.g. friction.coulomb (see 'sepp-net effects')")
    a.add_argument("--at", help="the component (may be omitted when exactly one fits)")
    a.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="an effect parameter, units allowed: --set f_c='150 N'")
    a.add_argument("-o", "--output", required=True, help="the new netlist (YAML)")
    a.set_defaults(func=cmd_effects_add)
    p.set_defaults(func=cmd_effects)

    d = sub.add_parser("diagnose", help="compare a netlist with measured data, find and fit "
                       "the missing effect (docs/diagnosis.md)")
    d.add_argument("netlist")
    d.add_argument("--data", required=True, help="measured CSV: a 'time' column [s] and "
                   "columns named like the netlist's outputs (SI units unless the header "
                   "says 'x [mm]' or --units does)")
    d.add_argument("--signals", help="compared columns, e.g. x,pA,pB (default: every "
                   "measured response)")
    d.add_argument("--drive", help="outputs replaced by the measured column, e.g. ref")
    d.add_argument("--json", help="write the report as JSON")
    d.add_argument("--plot", help="write a figure (PNG, PDF, SVG)")
    d.add_argument("--figures", metavar="PREFIX", help="write three separate figures "
                   "PREFIX_signals.png, PREFIX_residuals.png, PREFIX_ranking.png")
    d.add_argument("--report", help="write a markdown report")
    d.add_argument("--write-netlist", help="write the repaired netlist (YAML); only for an "
                   "'explained' verdict without flagged effects, unless --force")
    d.add_argument("--force", action="store_true", help="write the repaired netlist "
                   "whatever the verdict")
    d.add_argument("--units", metavar="COL=UNIT,...", help="units of data columns, e.g. "
                   "x=mm,pA=barg (barg, bar(g), psig: gauge); also 'x [mm]' in the header")
    d.add_argument("--map", metavar="FILE_COL=NAME,...", help="rename data columns to the "
                   "netlist's names, e.g. Pos_mm=x,P1=pA")
    d.add_argument("--jobs", type=count(1, MAX_JOBS),
                   help="worker processes (default: the number of CPUs)")
    d.add_argument("--backend", choices=BACKENDS, help="where the candidate fits run "
                   "(as for sweep): serial, processes (default for --jobs > 1: forked "
                   "workers) or dask (a local cluster of --jobs workers, or --scheduler)")
    d.add_argument("--scheduler", metavar="ADDRESS", help="dask scheduler (default: a "
                   "local cluster of --jobs workers)")
    d.add_argument("--max-effects", type=count(0, MAX_EFFECTS), default=2,
                   help="effects added at most (default 2)")
    d.add_argument("--effects", help="only these effect ids (default: the whole library)")
    d.add_argument("--quiet", action="store_true", help="no progress bar or messages")
    d.set_defaults(func=cmd_diagnose)
