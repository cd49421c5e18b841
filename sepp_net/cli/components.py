"""``sepp-net components [TYPE]``: the component types, or one type's declarations."""
from __future__ import annotations

from ..errors import UserError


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
    _describe(cls.describe())


def _describe(d: dict) -> None:
    """Print one type's ports, parameters, states and outputs, with their units."""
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


def register(sub) -> None:
    p = sub.add_parser("components", help="list component types, or describe one")
    p.add_argument("type", nargs="?")
    p.add_argument("--import", dest="imports", action="append", metavar="FILE.py",
                   help="first run a Python file of custom components (as a netlist's "
                   "imports:); repeatable")
    p.set_defaults(func=cmd_components)
