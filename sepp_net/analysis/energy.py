"""Air consumption, energy and a mass-closure check of a run.

Components are classified from the netlist and the run, without knowing the library:

* **sources**: components whose type name contains ``Source`` and that have a pneumatic
  port. Through variables are positive *into* a component, so the flow a source delivers
  is ``−port.m_flow``. Reported: mass drawn (kg and normal litres, ρN = 1.185 kg/m³, ANR
  ISO 8778), mass returned (reverse flow), peak flow, enthalpy delivered
  ``∫ −port.H_flow dt`` and the isothermal compression work of the air drawn,
  ``∫ ṁ R T ln(p / p_amb) dt`` (the least work a compressor needs to supply it; p_amb
  from an ``Atmosphere`` component, else 101325 Pa).
* **storages**: other components with pneumatic ports and states (volumes, cylinder
  chambers); their stored gas mass is the sum of their variables in kg (``tank.m``).
* **sinks**: components without states whose pneumatic flows do not cancel (the
  atmosphere, diffusers): mass exhausted ``∫ Σ port.m_flow dt``.
* components whose port flows cancel (restrictions, valves) are internal.

Closure check: (drawn − returned) − exhausted must equal the change of the stored mass;
the mismatch measures how well the integration conserves mass (states p, T are not
mass). Work: the mechanical energy delivered through the translational and rotational
ports of components that also have pneumatic ports (cylinders, motors),
``−∫ Σ f v dt`` (``−∫ Σ τ ω dt``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..simulate import Model

RHO_N = 1.185          # kg/m³: normal density of air (ANR, ISO 8778: 20 °C, 1 atm, 65 % RH)
R_AIR = 287.05         # J/(kg K)
P_AMB = 101325.0       # Pa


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
    """What :func:`air_consumption` finds; ``str()`` is the printed summary."""
    t0: float
    t1: float
    sources: list[SourceUse] = field(default_factory=list)
    sinks: dict[str, float] = field(default_factory=dict)          # name -> kg exhausted
    storages: dict[str, float] = field(default_factory=dict)   # name -> Δm [kg]; NaN: no mass var
    storage_inflow_kg: float = 0.0
    work_J: dict[str, float] = field(default_factory=dict)
    series: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    def plot(self, path=None, title: str = ""):
        """Cumulative mass drawn per source, exhausted per sink, and stored, in grams."""
        from .plots import figure, _save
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
                    label=f"{words.get(kind, kind)} {name}")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("mass of air [g]")
        ax2 = ax.secondary_yaxis("right", functions=(lambda g: g / RHO_N,
                                                     lambda nl: nl * RHO_N))
        ax2.set_ylabel("normal litres [NL]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
        ax.set_title(title or "air consumption")
        return _save(fig, path)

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
            lines.append("  no pneumatic sources (no component type named '...Source' with "
                         "a pneumatic port)")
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
            lines.append("  closure: n/a (a storage declares no mass variable in kg)")
        for name, w in self.work_J.items():
            lines.append(f"  work delivered by {name}: {w:.6g} J")
        return "\n".join(lines)


def _pneumatic_ports(spec):
    return [k for k, d in spec.cls.of_kind("port").items() if d.domain.name == "pneumatic"]


def air_consumption(model: Model, res) -> AirReport:
    """Air drawn, exhausted and stored, and mechanical work, of the run ``res``
    (module docstring)."""
    t = np.asarray(res.time, dtype=float)
    rep = AirReport(float(t[0]) if len(t) else 0.0, float(t[-1]) if len(t) else 0.0)
    rep.series["time"] = t
    comps = model.netlist.components
    instances = model.dae.instances
    units = model.dae.var_units
    p_amb = P_AMB
    for name, spec in comps.items():
        if "Atmosphere" in spec.type and _pneumatic_ports(spec):
            key = f"{name}.{_pneumatic_ports(spec)[0]}.p"
            if key in res:
                p_amb = float(np.mean(res[key]))
                break
    flow_scale = 1e-30
    inflows = {}
    for name, spec in comps.items():
        ports = _pneumatic_ports(spec)
        if not ports:
            continue
        q = sum(np.asarray(res[f"{name}.{p}.m_flow"], dtype=float) for p in ports)
        inflows[name] = q
        flow_scale = max(flow_scale, float(np.max(np.abs(q))) if len(q) else 0.0)
    for name, spec in comps.items():
        ports = _pneumatic_ports(spec)
        if not ports:
            continue
        if "Source" in spec.type:
            m = -inflows[name]
            H = -sum(np.asarray(res[f"{name}.{p}.H_flow"], dtype=float) for p in ports)
            pos = np.maximum(m, 0.0)
            iso = 0.0
            for p in ports:
                mp = np.maximum(-np.asarray(res[f"{name}.{p}.m_flow"], dtype=float), 0.0)
                pp = np.asarray(res[f"{name}.{p}.p"], dtype=float)
                Tp = np.asarray(res[f"{name}.{p}.T"], dtype=float)
                iso += _trapz(mp * R_AIR * Tp * np.log(np.maximum(pp, 1.0) / p_amb), t)
            rep.series[f"drawn:{name}"] = _cumtrapz(m, t)
            rep.sources.append(SourceUse(name, spec.type, _trapz(pos, t),
                                         _trapz(np.maximum(-m, 0.0), t),
                                         float(np.max(pos)) if len(pos) else 0.0,
                                         _trapz(H, t), iso))
            continue
        inst = instances.get(name)
        has_states = bool(type(inst).of_kind("state")) if inst is not None else False
        q = inflows[name]
        cancels = not len(q) or np.max(np.abs(q)) <= 1e-9 * flow_scale
        mass_vars = [f"{name}.{k}" for k, d in spec.cls.of_kind("var").items()
                     if units.get(f"{name}.{k}") == "kg"]
        if mass_vars:
            M = sum(np.asarray(res[v], dtype=float) for v in mass_vars)
            rep.storages[name] = float(M[-1] - M[0])
            rep.series[f"stored:{name}"] = M - M[0]
            rep.storage_inflow_kg += _trapz(q, t)
        elif cancels:
            continue                       # restriction, valve: internal
        elif has_states:
            rep.storages[name] = float("nan")
            rep.storage_inflow_kg += _trapz(q, t)
        else:
            rep.sinks[name] = _trapz(q, t)
            rep.series[f"exhausted:{name}"] = _cumtrapz(q, t)
    for name, spec in comps.items():
        if not _pneumatic_ports(spec):
            continue
        power = 0.0
        found = False
        for k, d in spec.cls.of_kind("port").items():
            if d.domain.name == "translational":
                power = power - (np.asarray(res[f"{name}.{k}.f"])
                                 * np.asarray(res[f"{name}.{k}.v"]))
                found = True
            elif d.domain.name == "rotational":
                power = power - (np.asarray(res[f"{name}.{k}.tau"])
                                 * np.asarray(res[f"{name}.{k}.w"]))
                found = True
        if found:
            rep.work_J[name] = _trapz(power, t)
    return rep


def air_consumption_report(model: Model, res) -> str:
    """The printed summary of :func:`air_consumption` (``sepp-net simulate --summary``)."""
    return str(air_consumption(model, res))
