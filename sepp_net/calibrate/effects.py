"""The effects library: named, documented model changes, as transforms of a netlist.

An *effect* is a physical phenomenon that a nominal model may lack (Coulomb friction, a
leaking piston seal, a spool dead band, ...). It applies at a component of a matching
type (``applies_to``) and has parameters with unit, default and bounds. Placing an
effect does two things:

1. **structure** (:meth:`Effect.place`): for most effects nothing - they map to
   parameters the component already has (``Cylinder.f_coulomb``, ``K_leak``, ``V0_A``,
   ``ProportionalValve43.o_P/o_T``, ``PositionSensor.offset``, ``Mass.m``). Three
   effects insert components and rewire (``valve.lag``: a ``signal.FirstOrder`` in the
   command line; ``valve.offset``: a ``signal.Sum`` + ``signal.Constant`` bias on the
   command; ``supply.restriction``: a ``pneumatic.Orifice`` and a small line
   ``pneumatic.Volume`` between the supply and its consumers).
2. **values** (:meth:`Placement.overrides`): the effect parameters become component
   parameter values ``{"cylinder.f_coulomb": 120.0, ...}``. They are ordinary run-time
   parameters of the compiled model, so a fit never recompiles.

Netlists are handled as plain YAML documents (``dict`` from
:func:`sepp_net.netlist.parse_yaml` + :func:`~sepp_net.netlist.plain`);
:func:`dump_netlist` writes them back in the compact one-line-per-component style of
the library netlists.
"""
from __future__ import annotations

import copy
import difflib
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import yaml

from ..errors import UserError
from ..netlist import load, load_document, parse_yaml, plain
from ..units import to_si

NETLIST = "netlist"    # the ``at`` of effects that apply to the netlist as a whole


class EffectError(UserError):
    """A mistake in using an effect (unknown id, wrong component, bad value): exit 2."""

    def __init__(self, message: str, hint: str | None = None):
        super().__init__(message + (f" ({hint})" if hint else ""))


# -- effect parameters -----------------------------------------------------------------
@dataclass(frozen=True)
class EffectParam:
    """A parameter of an effect (SI ``unit``); ``show`` is the unit used in reports."""
    name: str
    unit: str
    default: float
    min: float
    max: float
    doc: str
    show: str = ""          # display unit (e.g. "cm^3"); "" = the SI unit
    scale: float = 0.0      # typical magnitude (fit normalisation); 0 = from the range
    start: float | None = None   # where a fit starts; None = the default
    scan: tuple = ()        # other starting values tried (one run each) before a fit

    @property
    def typical(self) -> float:
        if self.scale > 0:
            return self.scale
        span = max(abs(self.min), abs(self.max))
        return abs(self.default) or (span / 10 if math.isfinite(span) and span > 0 else 1.0)

    def show_factor(self) -> tuple[float, str]:
        """(factor, label): value_in_show_unit = SI value * factor."""
        if not self.show or self.show == self.unit:
            return 1.0, ("" if self.unit == "1" else self.unit)
        if self.show == "%":
            return 100.0, "%"
        return 1.0 / to_si(f"1 {self.show}", self.unit), self.show

    def describe(self) -> dict:
        return {"unit": self.unit, "default": self.default, "min": self.min, "max": self.max,
                "doc": self.doc}


# -- where an effect sits, and how its values become component parameters --------------
@dataclass
class Placement:
    """An effect placed in a netlist: ``at`` is the component (or ``"netlist"``);
    ``names`` the components the effect inserted (role -> name)."""
    effect: "Effect"
    at: str
    names: dict[str, str] = field(default_factory=dict)
    targets: dict[str, list[str]] = field(default_factory=dict)   # e.g. recalibrate: role -> comps

    @property
    def key(self) -> str:
        return f"{self.effect.id}@{self.at}"

    def overrides(self, values: dict[str, float], base: dict[str, float]) -> dict[str, float]:
        """Component parameter values ({'comp.param': SI}) for effect ``values``;
        ``base`` holds the model's current parameter values (for additive effects)."""
        full = {**self.effect.defaults(), **values}
        return self.effect.bind(self, full, base)

    def start(self, base: dict[str, float]) -> dict[str, float]:
        """Starting values of a fit."""
        return self.effect.start(self, base)


class Effect:
    """A candidate effect. Subclasses (or instances built by :func:`_simple`) define
    :meth:`bind` and, when they change the structure, :meth:`place`."""

    structural = False

    def __init__(self, id: str, description: str, applies_to: tuple[str, ...],
                 params: list[EffectParam], bind: Callable | None = None,
                 hints: tuple[str, ...] = (), nests: dict | None = None):
        self.id, self.description, self.applies_to = id, description, tuple(applies_to)
        self.params = {p.name: p for p in params}
        self._bind = bind
        self.hints = hints    # finding features that make this effect a likely explanation
        # effects this one contains as a special case: {effect id: f(values) -> start}
        self.nests = dict(nests or {})

    def warm_start(self, other: str, values: dict, current: dict) -> dict | None:
        """A start for this effect from the fitted ``values`` of a nested effect."""
        f = self.nests.get(other)
        if f is None:
            return None
        return {**current, **f(values)}

    def __reduce__(self):        # pickled by id: worker processes use their library
        return (get, (self.id,))

    def defaults(self) -> dict[str, float]:
        return {k: p.default for k, p in self.params.items()}

    def describe(self) -> dict:
        return {"id": self.id, "description": self.description,
                "applies_to": list(self.applies_to),
                "params": {k: p.describe() for k, p in self.params.items()}}

    # where it applies -------------------------------------------------------------------
    def targets(self, doc: dict) -> list[str]:
        """Top-level components of ``doc`` this effect can be placed at."""
        return [name for name, c in (doc.get("components") or {}).items()
                if isinstance(c, dict) and c.get("type") in self.applies_to]

    def resolve_at(self, doc: dict, at: str | None) -> str:
        cands = self.targets(doc)
        if at is None:
            if len(cands) == 1:
                return cands[0]
            if not cands:
                raise EffectError(f"effect '{self.id}' applies to {', '.join(self.applies_to)}"
                                   f", and the netlist has no such component")
            raise EffectError(f"effect '{self.id}' fits several components "
                               f"({', '.join(cands)}): choose one with --at")
        if at not in cands:
            comps = doc.get("components") or {}
            if at in comps:
                raise EffectError(f"effect '{self.id}' applies to {', '.join(self.applies_to)}"
                                   f", not to '{at}' ({comps[at].get('type')})",
                                   hint=f"candidates: {', '.join(cands) or 'none'}")
            close = difflib.get_close_matches(at, list(comps), n=1)
            raise EffectError(f"no component '{at}' in the netlist",
                               hint=f"did you mean '{close[0]}'?" if close else
                               f"candidates: {', '.join(cands) or 'none'}")
        return at

    # the change -------------------------------------------------------------------------
    def place(self, doc: dict, at: str) -> tuple[dict, Placement]:
        """The netlist with the effect's structure (a copy when it changes), and where."""
        return doc, Placement(self, at)

    def bind(self, pl: Placement, values: dict[str, float], base: dict[str, float]):
        return self._bind(pl.at, values, base)

    def start(self, pl: Placement, base: dict[str, float]) -> dict[str, float]:
        return {k: p.default if p.start is None else p.start for k, p in self.params.items()}

    def scan_starts(self, start: dict[str, float]) -> list[dict[str, float]]:
        """Other starting points: each ``scan`` value of a parameter, the rest at ``start``."""
        return [{**start, k: v} for k, p in self.params.items() for v in p.scan]


# -- the effects ------------------------------------------------------------------------
CYL, VALVE, SOURCE = "pneumatic.Cylinder", "pneumatic.ProportionalValve43", \
    "pneumatic.PressureSource"
SENSOR, MASS = "mechanical.PositionSensor", "mechanical.Mass"


def _coulomb(at, v, base):
    return {f"{at}.f_coulomb": v["f_c"], f"{at}.f_static": v["f_c"]}


def _stribeck(at, v, base):
    return {f"{at}.f_coulomb": v["f_c"], f"{at}.f_static": v["f_s"],
            f"{at}.v_stribeck": v["v_s"]}


def _leak_piston(at, v, base):
    return {f"{at}.K_leak": v["K"]}


def _leak_ext(at, v, base):
    return {f"{at}.K_leak_ext": v["K"]}


def _dead_band(at, v, base):
    return {f"{at}.o_P": v["overlap"], f"{at}.o_T": v["overlap"]}


def _dead_volume(at, v, base):
    return {f"{at}.V0_A": base[f"{at}.V0_A"] + v["dV_A"],
            f"{at}.V0_B": base[f"{at}.V0_B"] + v["dV_B"]}


def _sensor_offset(at, v, base):
    return {f"{at}.offset": base[f"{at}.offset"] + v["offset"]}


def _load_mass(at, v, base):
    return {f"{at}.m": base[f"{at}.m"] + v["dm"]}


def _unique(doc, wanted):
    comps = doc.setdefault("components", {})
    name, k = wanted, 2
    while name in comps:
        name, k = f"{wanted}_{k}", k + 1
    return name


def _connection_with(doc, ref) -> int | None:
    for i, conn in enumerate(doc.get("connections") or []):
        if ref in conn:
            return i
    return None


class _CommandInsert(Effect):
    """Base of effects that put a block into the signal line driving ``valve.u``."""
    structural = True
    block_role = "block"

    def _rewire(self, doc, at, block_in, block_out):
        """The driver of ``at.u`` now drives ``block_in``; ``block_out`` drives ``at.u``."""
        conns = doc.setdefault("connections", [])
        i = _connection_with(doc, f"{at}.u")
        if i is None:
            raise EffectError(f"effect '{self.id}': '{at}.u' is not connected, nothing "
                               "to insert the block into")
        conns[i] = [block_in if r == f"{at}.u" else r for r in conns[i]]
        conns.append([block_out, f"{at}.u"])


class _ValveLag(_CommandInsert):
    def place(self, doc, at):
        doc = copy.deepcopy(doc)
        lag = _unique(doc, f"{at}_lag")
        doc["components"][lag] = {"type": "signal.FirstOrder", "k": 1,
                                  "tau": self.params["tau"].default}
        self._rewire(doc, at, f"{lag}.u", f"{lag}.y")
        return doc, Placement(self, at, {"lag": lag})

    def bind(self, pl, v, base):
        return {f"{pl.names['lag']}.tau": v["tau"]}


class _ValveOffset(_CommandInsert):
    def place(self, doc, at):
        doc = copy.deepcopy(doc)
        s = _unique(doc, f"{at}_offset_sum")
        b = _unique(doc, f"{at}_offset")
        doc["components"][s] = {"type": "signal.Sum", "k1": 1, "k2": 1}
        doc["components"][b] = {"type": "signal.Constant", "k": 0.0}
        self._rewire(doc, at, f"{s}.u1", f"{s}.y")
        doc["connections"].append([f"{b}.y", f"{s}.u2"])
        return doc, Placement(self, at, {"sum": s, "bias": b})

    def bind(self, pl, v, base):
        return {f"{pl.names['bias']}.k": v["offset"]}


class _SupplyRestriction(Effect):
    structural = True
    LINE_VOLUME = "20 cm^3"   # about 1 m of 8/6 mm hose between restriction and valve
    CD = 0.72

    def place(self, doc, at):
        doc = copy.deepcopy(doc)
        orf = _unique(doc, f"{at}_restriction")
        vol = _unique(doc, f"{at}_line")
        src = doc["components"][at]
        p0 = src.get("p", 700000.0)
        T0 = src.get("T", 293.15)
        doc["components"][orf] = {"type": "pneumatic.Orifice",
                                  "area": self.params["area"].default, "cd": self.CD}
        doc["components"][vol] = {"type": "pneumatic.Volume", "V": self.LINE_VOLUME,
                                  "p0": p0, "T0": T0}
        conns = doc.setdefault("connections", [])
        i = _connection_with(doc, f"{at}.port")
        if i is None:
            raise EffectError(f"effect '{self.id}': '{at}.port' is not connected")
        conns[i] = [f"{vol}.a" if r == f"{at}.port" else r for r in conns[i]]
        conns.append([f"{at}.port", f"{orf}.a"])
        conns.append([f"{orf}.b", f"{vol}.b"])
        return doc, Placement(self, at, {"orifice": orf, "line": vol})

    def bind(self, pl, v, base):
        return {f"{pl.names['orifice']}.area": v["area"]}


class _Recalibrate(Effect):
    """Nominal parameters, not a missing effect: supply pressure, valve Cd*A, moving mass."""

    def targets(self, doc):
        return [NETLIST] if self._members(doc)[SOURCE] or self._members(doc)[VALVE] else []

    def resolve_at(self, doc, at):
        if at not in (None, NETLIST):
            raise EffectError(f"effect '{self.id}' applies to the netlist as a whole "
                               f"(--at {NETLIST} or no --at)")
        if not self.targets(doc):
            raise EffectError(f"effect '{self.id}' needs a {SOURCE} or a {VALVE}")
        return NETLIST

    @staticmethod
    def _members(doc):
        comps = doc.get("components") or {}
        return {t: [n for n, c in comps.items() if isinstance(c, dict) and c.get("type") == t]
                for t in (SOURCE, VALVE, MASS)}

    EDGES = ("area_PA", "area_PB", "area_AT", "area_BT")

    def place(self, doc, at):
        targets = self._members(doc)
        comps = doc.get("components") or {}
        # edge areas given explicitly are scaled too; the others follow 'area'
        targets["edges"] = [f"{c}.{a}" for c in targets[VALVE] for a in self.EDGES
                            if a in comps[c]]
        return doc, Placement(self, NETLIST, targets=targets)

    def bind(self, pl, v, base):
        out = {}
        for c in pl.targets[SOURCE]:
            out[f"{c}.p"] = v["p_supply"]
        for c in pl.targets[VALVE]:
            out[f"{c}.area"] = base[f"{c}.area"] * v["cda_scale"]
        for full in pl.targets.get("edges", []):
            out[full] = base[full] * v["cda_scale"]
        for c in pl.targets[MASS]:
            out[f"{c}.m"] = base[f"{c}.m"] * v["m_scale"]
        return out

    def start(self, pl, base):
        srcs = pl.targets[SOURCE]
        p = base[f"{srcs[0]}.p"] if srcs else self.params["p_supply"].default
        return {"p_supply": p, "cda_scale": 1.0, "m_scale": 1.0}


EFFECTS: dict[str, Effect] = {}


def _add(effect: Effect):
    EFFECTS[effect.id] = effect
    return effect


_add(Effect(
    "friction.coulomb",
    "Coulomb (dry) friction of the piston and rod seals: F = f_c tanh(v/v_eps), opposing "
    "motion; sets Cylinder f_coulomb = f_static = f_c. Shows as a steady-state position "
    "error (the piston sticks before the target) and a pressure difference at rest.",
    (CYL,), [EffectParam("f_c", "N", 100.0, 0.0, 1500.0, "Coulomb friction force",
                         scale=100.0, scan=(400.0,))],
    _coulomb, hints=("steady_error", "delay", "pressure_offset_rest")))
_add(Effect(
    "friction.stribeck",
    "Stribeck friction, thesis eq. (4.8): breakaway f_s falling to f_c over v_s; sets "
    "Cylinder f_coulomb, f_static, v_stribeck. Stick-slip and a larger error on "
    "small steps than Coulomb friction alone.",
    (CYL,), [EffectParam("f_c", "N", 100.0, 0.0, 1500.0, "Coulomb (sliding) friction",
                         scale=100.0),
             EffectParam("f_s", "N", 150.0, 0.0, 2500.0, "static (breakaway) friction",
                         scale=100.0, start=100.0),
             EffectParam("v_s", "m/s", 0.01, 1e-3, 0.2, "Stribeck velocity", show="mm/s",
                         scale=0.01)],
    _stribeck, hints=("steady_error", "delay", "pressure_offset_rest"),
    nests={"friction.coulomb": lambda v: {"f_c": v["f_c"], "f_s": v["f_c"]}}))
_add(Effect(
    "leakage.piston",
    "Leaking piston seal: laminar flow K (pA - pB) from chamber A to B (Cylinder K_leak). "
    "Chamber pressures drift towards each other at rest; the loop keeps the valve "
    "slightly open to hold position.",
    (CYL,), [EffectParam("K", "kg/(s*Pa)", 2e-10, 0.0, 1e-8,
                         "leakage conductance A <-> B (1e-10 ~ 1.5 l/min ANR at 3 bar)",
                         show="kg/(s*Pa)", scale=1e-10, scan=(1e-9,))],
    _leak_piston, hints=("pressure_drift_rest", "pressure_offset_rest")))
_add(Effect(
    "leakage.external",
    "Leaking rod seal: laminar flow K (pB - p_atm) from chamber B to atmosphere "
    "(Cylinder K_leak_ext). Chamber B pressure sags at rest.",
    (CYL,), [EffectParam("K", "kg/(s*Pa)", 2e-10, 0.0, 1e-8,
                         "leakage conductance B -> atmosphere", show="kg/(s*Pa)",
                         scale=1e-10, scan=(1e-9,))],
    _leak_ext, hints=("pressure_drift_rest", "pressure_offset_rest")))
_add(Effect(
    "valve.dead_band",
    "Spool overlap (positive cover) = a dead zone of the command: every metering edge "
    "opens only past |s| > overlap (valve o_P = o_T = overlap, normalised stroke). Shows as "
    "a steady-state position error and a delay when the command reverses.",
    (VALVE,), [EffectParam("overlap", "1", 0.03, 0.0, 0.4,
                           "edge overlap as a fraction of the spool stroke", show="%",
                           scale=0.03, scan=(0.1,))],
    _dead_band, hints=("steady_error", "delay", "slow_slope", "position_shift")))
_add(_ValveOffset(
    "valve.offset",
    "Spool null shift: the valve centres at a command of -offset instead of 0, modelled "
    "as a bias on the valve command (a signal.Sum with a signal.Constant inserted "
    "before valve.u; the valve has no spool-offset parameter). The loop holds a "
    "constant position error and a non-zero command at rest.",
    (VALVE,), [EffectParam("offset", "V", 0.1, -3.0, 3.0, "command bias (added to valve.u)",
                           scale=0.1, start=0.0)],
    hints=("steady_error", "command_offset_rest")))
_add(_ValveLag(
    "valve.lag",
    "A slower spool: an extra first-order lag tau on the valve command (a "
    "signal.FirstOrder inserted before valve.u). Shows as a delay of the motion after "
    "command changes and more overshoot.",
    (VALVE,), [EffectParam("tau", "s", 0.02, 1e-4, 0.5, "time constant of the extra lag",
                           show="ms", scale=0.02, scan=(0.005, 0.08))],
    hints=("delay", "oscillation")))
_add(Effect(
    "dead_volume",
    "Extra dead volume at the cylinder ports (hoses, fittings): V0_A += dV_A, "
    "V0_B += dV_B. Softer pneumatic spring: slower pressure build-up, lower natural "
    "frequency, different small-step response.",
    (CYL,), [EffectParam("dV_A", "m^3", 50e-6, 0.0, 2e-3, "extra volume at port A",
                         show="cm^3", scale=50e-6, start=25e-6, scan=(200e-6,)),
             EffectParam("dV_B", "m^3", 0.0, 0.0, 2e-3, "extra volume at port B",
                         show="cm^3", scale=50e-6, start=25e-6, scan=(200e-6,))],
    _dead_volume, hints=("delay", "oscillation", "pressure_lag")))
_add(_SupplyRestriction(
    "supply.restriction",
    "A restriction in the supply line (long hose, filter, undersized FRL): a "
    "pneumatic.Orifice (cd 0.72) and a 20 cm^3 line volume inserted between the "
    "source and its consumers. The supply pressure at the valve sags during fast "
    "motion: slower slopes of large steps.",
    (SOURCE,), [EffectParam("area", "m^2", 5e-6, 0.2e-6, 200e-6,
                            "geometric area of the restriction", show="mm^2", scale=5e-6,
                            scan=(2e-6, 20e-6))],
    hints=("slow_slope", "pressure_offset_moving")))
_add(Effect(
    "sensor.offset",
    "Offset of the feedback position transducer: it reads x - offset, so the loop "
    "positions the piston `offset` away from the target (PositionSensor offset += "
    "offset). A constant position shift at rest and in motion, with the command at rest "
    "still near 0.",
    (SENSOR,), [EffectParam("offset", "m", 1e-3, -0.05, 0.05, "transducer offset",
                            show="mm", scale=1e-3, start=0.0)],
    _sensor_offset, hints=("steady_error", "position_shift")))
_add(Effect(
    "load.mass",
    "Extra moving mass (a fixture or payload on the rod): Mass m += dm. More overshoot, "
    "lower natural frequency, slower accelerations.",
    (MASS,), [EffectParam("dm", "kg", 10.0, 0.0, 500.0, "extra moving mass", scale=10.0,
                         scan=(2.0, 5.0, 20.0, 35.0, 60.0, 100.0))],
    _load_mass, hints=("oscillation", "slow_slope")))
_add(_Recalibrate(
    "nominal.recalibrate",
    "Not a missing effect but wrong nominal values: supply pressure (every "
    "PressureSource p), valve conductance (every ProportionalValve43 area x cda_scale: "
    "a Cd*A error) and moving mass (every Mass m x m_scale), fitted together. Names a "
    "plain parameter error as such.",
    (SOURCE, VALVE, MASS),
    [EffectParam("p_supply", "Pa", 7e5, 1.5e5, 1.6e6, "supply pressure (absolute)",
                 show="bar", scale=1e5),
     EffectParam("cda_scale", "1", 1.0, 0.3, 3.0, "factor on the valve's Cd*A", scale=0.1),
     EffectParam("m_scale", "1", 1.0, 0.2, 5.0, "factor on the moving mass", scale=0.1,
                 scan=(2.0,))],
    hints=("slow_slope", "pressure_offset_rest", "pressure_offset_moving")))


def get(effect_id: str) -> Effect:
    try:
        return EFFECTS[effect_id]
    except KeyError:
        close = difflib.get_close_matches(effect_id, list(EFFECTS), n=2)
        raise EffectError(f"unknown effect '{effect_id}'",
                           hint=(f"did you mean {' or '.join(close)}?" if close else
                                 "run 'sepp-net effects' for the list")) from None


# -- netlist documents ------------------------------------------------------------------
def read_doc(path: str | Path) -> dict:
    """The YAML netlist at ``path`` as a plain dict (validated by :func:`sepp_net.load`)."""
    path = Path(path)
    load(path)                                   # every mistake reported with its line
    return plain(parse_yaml(path.read_text(), str(path)))


def absolutize(doc: dict, base_dir: str | Path, out_dir: str | Path | None = None) -> dict:
    """Paths in ``imports`` and subsystem ``file`` made valid from ``out_dir`` (absolute
    if ``out_dir`` is None): a netlist written elsewhere still finds its files."""
    doc = copy.deepcopy(doc)
    base_dir = Path(base_dir).resolve()

    def fix(p):
        full = (base_dir / str(p)).resolve()
        if out_dir is None:
            return str(full)
        return os.path.relpath(full, Path(out_dir).resolve())

    imps = doc.get("imports")
    if isinstance(imps, list):
        doc["imports"] = [fix(p) for p in imps]
    elif isinstance(imps, str):
        doc["imports"] = fix(imps)
    for c in (doc.get("components") or {}).values():
        if isinstance(c, dict) and c.get("type") == "subsystem" and "file" in c:
            c["file"] = fix(c["file"])
    return doc


def _scalar(v) -> str:
    return yaml.safe_dump(v, default_flow_style=True, width=10**6, sort_keys=False,
                          allow_unicode=True).strip().removesuffix("...").strip()


def _flow(v) -> str:
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_scalar(k)}: {_flow(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(_flow(x) for x in v) + "]"
    return _scalar(v)


def dump_netlist(doc: dict, header: str = "") -> str:
    """YAML text of a netlist document: block style at the top level, one line per
    component, connection and output, like the library netlists."""
    lines = [f"# {h}" if h else "#" for h in header.splitlines()] if header else []
    for key, value in doc.items():
        if key == "description" and isinstance(value, str):
            text = value.strip()
            lines.append("description: >")
            lines.extend("  " + ln for ln in _wrap(text))
        elif key in ("components", "parameters", "outputs", "ports") and isinstance(value, dict):
            lines.append(f"{key}:")
            width = max((len(str(k)) for k in value), default=0) + 1
            for k, v in value.items():
                lines.append(f"  {(_scalar(k) + ':').ljust(width)} {_flow(v)}")
        elif key in ("connections", "record", "imports") and isinstance(value, list):
            lines.append(f"{key}:")
            lines.extend(f"  - {_flow(v)}" for v in value)
        else:
            lines.append(f"{key}: {_flow(value)}")
    return "\n".join(lines) + "\n"


def _wrap(text, width=88):
    import textwrap
    return textwrap.wrap(" ".join(text.split()), width=width) or [""]


def _format_value(value: float, unit: str):
    if unit in ("1", "*", ""):
        return float(f"{value:.8g}")
    return f"{value:.8g} {unit}"


def write_values(doc: dict, overrides: dict[str, float], units: dict[str, str]) -> dict:
    """Write ``{'comp.param': SI}`` into the document's components (a copy)."""
    doc = copy.deepcopy(doc)
    comps = doc["components"]
    for full, value in overrides.items():
        cname, pname = full.rsplit(".", 1)
        if cname not in comps:
            raise EffectError(f"cannot set '{full}': '{cname}' is not a top-level component")
        comps[cname][pname] = _format_value(value, units.get(full, "1"))
    return doc


def netlist_from_doc(doc: dict, base_dir: str | Path, name: str = "candidate"):
    """Load a (generated) netlist document through the regular loader."""
    return load_document(absolutize(doc, base_dir), base_dir, name)


def param_units(net) -> dict[str, str]:
    """{'comp.param': unit} of every numeric component parameter of a Netlist."""
    out = {}
    for cname, spec in net.components.items():
        for pname, decl in spec.cls.of_kind("param").items():
            if not decl.structural:
                out[f"{cname}.{pname}"] = decl.unit
    return out


def base_values(net) -> dict[str, float]:
    """SI values of every numeric component parameter, without compiling."""
    from ..values import component_values, resolve_netlist_params
    return component_values(net, list(param_units(net)), resolve_netlist_params(net, {}), {})


def check_values(effect: Effect, values: dict[str, float]) -> None:
    problems = []
    for k, v in values.items():
        if k not in effect.params:
            close = difflib.get_close_matches(k, list(effect.params), n=1)
            raise EffectError(f"effect '{effect.id}' has no parameter '{k}'",
                               hint=f"did you mean '{close[0]}'?" if close else
                               f"its parameters are {', '.join(effect.params)}")
        p = effect.params[k]
        if not (p.min <= v <= p.max):
            problems.append(f"{k} = {v:g} {p.unit} is outside [{p.min:g}, {p.max:g}]")
    if problems:
        raise EffectError(f"effect '{effect.id}': " + "; ".join(problems))


def parse_values(effect: Effect, items: dict[str, object]) -> dict[str, float]:
    """``--set`` values (numbers or quantity strings) -> SI floats, checked."""
    out = {}
    for k, raw in items.items():
        if k not in effect.params:
            check_values(effect, {k: 0.0})
        unit = effect.params[k].unit
        try:
            out[k] = to_si(raw, unit) if isinstance(raw, str) else float(raw)
        except ValueError as exc:
            raise EffectError(f"effect '{effect.id}': --set {k}: {exc}") from None
    check_values(effect, out)
    return out


def apply_effect(doc: dict, base_dir: str | Path, effect: Effect, at: str | None,
                 values: dict[str, float]) -> tuple[dict, Placement, dict[str, float]]:
    """Insert ``effect`` into a netlist document with ``values`` (defaults for the rest).

    Returns the new document (values written into its components), the placement and
    the component overrides.
    """
    at = effect.resolve_at(doc, at)
    net = netlist_from_doc(doc, base_dir, "base")
    base = base_values(net)
    new_doc, pl = effect.place(doc, at)
    new_net = netlist_from_doc(new_doc, base_dir, "effect") if effect.structural else net
    over = pl.overrides(values, {**base, **base_values(new_net)} if effect.structural else base)
    new_doc = write_values(new_doc, over, param_units(new_net))
    return new_doc, pl, over
