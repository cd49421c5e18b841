"""The air report: air consumption, energy and a mass-closure check of a run, from what
components declare. Registered as the report ``"air"``: ``report(res, "air")``
(:mod:`sepp_net.reports`) and ``sepp-net simulate --summary``.

Each component says what it contributes (:mod:`.accounts`): a :class:`~.accounts.Supply`
(mass drawn through a port), an :class:`~.accounts.Exhaust` (mass leaving the network), a
:class:`~.accounts.Stored` gas mass, :class:`~.accounts.Work` through a flange, a
:class:`~.accounts.Heat` flow. This module sums the declarations over the netlist; it
knows no component type and no gas constant. It also defines the normal litre, ``NL``
(a mass of air), for values written in it (``30 NL``).

* **sources** (Supply): mass drawn (kg and normal litres, ρN = 1.185 kg/m³, ANR
  ISO 8778), mass returned (reverse flow), peak flow, enthalpy delivered ``∫ −Ḣ dt`` and
  the isothermal compression work of the air drawn, ``∫ ṁ R T ln(p / p_amb) dt`` (the
  least work a compressor needs to supply it; R from the declaration, p_amb from an
  ``Exhaust(ambient=True)`` port, else the declaration's ``p_ambient``).
* **sinks** (Exhaust): mass exhausted ``∫ ṁ dt``.
* **storages** (Stored): the change of the stored gas mass. A component that declares
  nothing but whose ports' mass flows do not cancel is listed as a storage of unknown
  mass (NaN): the closure is then n/a.
* **work** (Work): ``−∫ f v dt`` through the declared flanges; **heat** (Heat): ``∫ Q̇ dt``.

Closure check: (drawn − returned) − exhausted must equal the change of the stored mass;
the mismatch measures how well the integration conserves mass (states p, T are not mass).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import numpy as np

from sepp_net.reports import register_report
from sepp_net.units import define_unit

from .accounts import Exhaust, Heat, Stored, Supply, Work, accounts

RHO_N = 1.185          # kg/m³: normal density of air (ANR, ISO 8778: 20 °C, 1 atm, 65 % RH)
MASS_FLOW = "m_flow"   # the through variable of a port that carries mass [kg/s]

define_unit("normal_litre = 1.185e-3 kg = NL")    # ISO 8778 normal litre of air (RHO_N)


def _cumtrapz(y, t):
    y, t = np.asarray(y, dtype=float), np.asarray(t, dtype=float)
    out = np.zeros(len(t))
    if len(t) > 1:
        out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out


def _trapz(y, t):
    y, t = np.asarray(y, dtype=float), np.asarray(t, dtype=float)
    if len(t) < 2:
        return 0.0
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


@dataclass
class SourceUse:
    name: str
    type: str
    drawn_kg: float
    returned_kg: float
    peak_kg_s: float
    enthalpy_J: float
    isothermal_work_J: float

    @property
    def net_kg(self) -> float:
        return self.drawn_kg - self.returned_kg

    @property
    def normal_litres(self) -> float:
        """Drawn mass as normal litres (ANR)."""
        return self.drawn_kg / RHO_N * 1e3


@dataclass
class AirReport:
    """What :func:`air_consumption` finds; ``str()`` is the printed summary
    (``simulate --summary``)."""
    t0: float
    t1: float
    sources: list[SourceUse] = field(default_factory=list)
    sinks: dict[str, float] = field(default_factory=dict)          # name -> kg exhausted
    storages: dict[str, float] = field(default_factory=dict)   # name -> Δm [kg]; NaN: no mass var
    storage_inflow_kg: float = 0.0
    work_J: dict[str, float] = field(default_factory=dict)
    heat_J: dict[str, float] = field(default_factory=dict)     # name -> ∫ Q̇ dt into it
    series: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    model: str = ""                     # the model's name (figure titles)

    def plot(self, path=None, *, title: str = ""):
        """Cumulative mass drawn per source, exhausted per sink, and stored, in grams."""
        from sepp_net.plot import figure, finish, saved, titled
        fig = figure()
        ax = fig.subplots()
        t = self.series.get("time", np.zeros(0))
        for key, y in self.series.items():
            if key == "time":
                continue
            kind, _, name = key.partition(":")
            words = {"drawn": "drawn from", "exhausted": "exhausted through",
                     "stored": "stored in"}
            ax.plot(t, np.asarray(y) * 1e3, ls="-" if kind == "drawn" else "--",
                    label=f"{words.get(kind, kind)} {name} [g]")
        ax2 = ax.secondary_yaxis("right", functions=(lambda g: g / RHO_N,
                                                     lambda nl: nl * RHO_N))
        ax2.set_ylabel("normal litres [NL]")
        finish(ax, "time [s]", "mass of air [g]")
        ax.set_title(title or titled(self.model, "air consumption"))
        return saved(fig, path)

    @property
    def stored_change_kg(self) -> float:
        return float(sum(v for v in self.storages.values() if np.isfinite(v)))

    @property
    def boundary_net_kg(self) -> float:
        """Mass that entered the network: sources' net minus sinks' exhaust."""
        return sum(s.net_kg for s in self.sources) - sum(self.sinks.values())

    @property
    def closure_kg(self) -> float:
        """Boundary net minus the change of stored mass (0 for perfect conservation);
        NaN when a storage has no mass variable."""
        if any(not np.isfinite(v) for v in self.storages.values()):
            return float("nan")
        return self.boundary_net_kg - self.stored_change_kg

    @property
    def closure_rel(self) -> float:
        scale = max(sum(s.drawn_kg for s in self.sources), sum(self.sinks.values()),
                    abs(self.stored_change_kg), 1e-30)
        return self.closure_kg / scale

    def __str__(self):
        g = lambda kg: f"{kg * 1e3:.6g} g"   # noqa: E731
        lines = [f"air consumption over t = {self.t0:g} .. {self.t1:g} s:"]
        if not self.sources:
            lines.append("  no pneumatic sources (no component declares a Supply)")
        for s in self.sources:
            lines.append(f"  {s.name} ({s.type}): drawn {g(s.drawn_kg)} = "
                         f"{s.normal_litres:.6g} NL, returned {g(s.returned_kg)}, "
                         f"peak {s.peak_kg_s * 1e3:.4g} g/s")
            lines.append(f"      enthalpy delivered {s.enthalpy_J:.6g} J, isothermal "
                         f"compression work {s.isothermal_work_J:.6g} J")
        for name, kg in self.sinks.items():
            lines.append(f"  {name}: exhausted {g(kg)} = {kg / RHO_N * 1e3:.6g} NL")
        if self.storages:
            parts = ", ".join(f"{n} {'n/a' if not np.isfinite(v) else f'{v * 1e3:+.6g} g'}"
                              for n, v in self.storages.items())
            lines.append(f"  change of stored gas: {parts}")
        c = self.closure_kg
        if np.isfinite(c):
            lines.append(f"  closure: sources - sinks = {g(self.boundary_net_kg)}, stored "
                         f"{g(self.stored_change_kg)}, mismatch {g(c)} "
                         f"({100 * self.closure_rel:.3g} %)")
        else:
            lines.append("  closure: n/a (a component exchanges mass but declares no "
                         "Stored mass)")
        for name, w in self.work_J.items():
            lines.append(f"  work delivered by {name}: {w:.6g} J")
        return "\n".join(lines)


def _series(res, name):
    return np.asarray(res[name], dtype=float)


def _mass_ports(cls) -> list[str]:
    """The ports of a component class whose domain carries a mass flow."""
    return [k for k, d in cls.of_kind("port").items()
            if any(v.name == MASS_FLOW for v in d.domain.through)]


def _ambient_pressure(comps, res, default):
    for name, spec in comps.items():
        for acc in accounts(spec.cls):
            if isinstance(acc, Exhaust) and acc.ambient and f"{name}.{acc.p}" in res:
                return float(np.mean(_series(res, f"{name}.{acc.p}")))
    return default


def _source_use(name, spec, supplies, res, t, p_amb) -> SourceUse:
    """Sum the Supply declarations of one component."""
    m = sum(-_series(res, f"{name}.{s.m_flow}") for s in supplies)
    H = sum(-_series(res, f"{name}.{s.H_flow}") for s in supplies)
    iso = 0.0
    for s in supplies:
        mp = np.maximum(-_series(res, f"{name}.{s.m_flow}"), 0.0)
        pp, Tp = _series(res, f"{name}.{s.p}"), _series(res, f"{name}.{s.T}")
        iso += _trapz(mp * s.gas_constant * Tp * np.log(np.maximum(pp, 1.0) / p_amb), t)
    pos = np.maximum(m, 0.0)
    return SourceUse(name, spec.type, _trapz(pos, t), _trapz(np.maximum(-m, 0.0), t),
                     float(np.max(pos)) if len(pos) else 0.0, _trapz(H, t), iso)


def _undeclared_inflow(name, spec, res, scale):
    """Net mass inflow of a component that declares no account, or None when its port
    flows cancel (a restriction, a valve) or it has no mass ports."""
    ports = _mass_ports(spec.cls)
    if not ports:
        return None
    q = sum(_series(res, f"{name}.{p}.{MASS_FLOW}") for p in ports)
    return None if not len(q) or np.max(np.abs(q)) <= 1e-9 * scale else q


def air_consumption(res) -> AirReport:
    """Air drawn, exhausted and stored, mechanical work and heat of the run ``res`` (a
    :class:`sepp_net.Result` of a model run), summed from the accounting declarations of
    its model's components (module docstring)."""
    model = res.model
    if model is None:
        raise ValueError("the air report needs the result of a model run "
                         "(a Result read from a CSV has no components)")
    t = np.asarray(res.time, dtype=float)
    rep = AirReport(float(t[0]) if len(t) else 0.0, float(t[-1]) if len(t) else 0.0,
                    model=model.netlist.name)
    rep.series["time"] = t
    comps = model.netlist.components
    supplies = [s for spec in comps.values() for s in accounts(spec.cls)
                if isinstance(s, Supply)]
    p_amb = _ambient_pressure(comps, res, supplies[0].p_ambient if supplies else 0.0)
    scale = max([1e-30] + [float(np.max(np.abs(_series(res, f"{n}.{p}.{MASS_FLOW}"))))
                           for n, spec in comps.items() for p in _mass_ports(spec.cls)
                           if len(t)])
    for name, spec in comps.items():
        accs = accounts(spec.cls)
        by = {kind: [a for a in accs if isinstance(a, kind)]
              for kind in (Supply, Exhaust, Stored, Work, Heat)}
        if by[Supply]:
            use = _source_use(name, spec, by[Supply], res, t, p_amb)
            rep.sources.append(use)
            m = sum(-_series(res, f"{name}.{s.m_flow}") for s in by[Supply])
            rep.series[f"drawn:{name}"] = _cumtrapz(m, t)
        q = sum((_series(res, f"{name}.{e.m_flow}") for e in by[Exhaust]), np.zeros(len(t)))
        if by[Exhaust] and len(t) and np.max(np.abs(q)) > 1e-9 * scale:   # idle: not listed
            rep.sinks[name] = _trapz(q, t)
            rep.series[f"exhausted:{name}"] = _cumtrapz(q, t)
        inflow = sum((_series(res, f"{name}.{p}.{MASS_FLOW}") for p in _mass_ports(spec.cls)),
                     np.zeros(len(t)))
        if by[Stored]:
            M = sum(_series(res, f"{name}.{v}") for st in by[Stored] for v in st.masses)
            rep.storages[name] = float(M[-1] - M[0])
            rep.series[f"stored:{name}"] = M - M[0]
            rep.storage_inflow_kg += _trapz(inflow, t)
        elif not accs and _undeclared_inflow(name, spec, res, scale) is not None:
            rep.storages[name] = float("nan")
            rep.storage_inflow_kg += _trapz(inflow, t)
        if by[Work]:
            rep.work_J[name] = sum(_trapz(-_series(res, f"{name}.{w.force}")
                                          * _series(res, f"{name}.{w.velocity}"), t)
                                   for w in by[Work])
        if by[Heat]:
            rep.heat_J[name] = sum(_trapz(_series(res, f"{name}.{h.q_flow}"), t)
                                   for h in by[Heat])
    return rep


def has_air(model) -> bool:
    """Whether the air report says something of ``model``: one of its components declares
    an account or has a port that carries mass."""
    return any(accounts(spec.cls) or _mass_ports(spec.cls)
               for spec in model.netlist.components.values())


register_report("air", air_consumption, applies=has_air,
                doc="air drawn per source (kg, NL), work, mass closure")
