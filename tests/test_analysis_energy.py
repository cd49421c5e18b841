"""The pneumatic library's air report (``report(res, "air")``): mass drawn per source (kg,
normal litres), exhaust, stored mass, closure; ``simulate --summary``; a report is found
through the registry, never by a core import of the library."""
import math

import numpy as np
import pytest

import sepp_net
from sepp_net.analysis import report, reports_for
from sepp_net.components.pneumatic.air import RHO_N
from sepp_net.cli import main

from test_analysis_parts import R_AIR, T_AIR, TANK_YAML, tank, write_yaml


def test_charging_a_tank_draws_the_mass_it_stores():
    V, G, ps, p0 = 1e-3, 1e-8, 6e5, 1e5
    model = sepp_net.compile(tank(V=V, G=G, p_src=ps, p0=p0))
    res = model.simulate(t_end=1.0)
    rep = report(res, "air")
    tau = V / (R_AIR * T_AIR * G)
    p_end = ps + (p0 - ps) * math.exp(-1.0 / tau)
    stored = V / (R_AIR * T_AIR) * (p_end - p0)
    (src,) = rep.sources
    assert src.name == "supply" and src.returned_kg == 0.0
    assert src.drawn_kg == pytest.approx(stored, rel=1e-6)
    assert src.normal_litres == pytest.approx(stored / RHO_N * 1e3, rel=1e-6)
    assert src.peak_kg_s == pytest.approx(G * (ps - p0), rel=1e-9)
    assert src.isothermal_work_J == pytest.approx(
        src.drawn_kg * R_AIR * T_AIR * math.log(ps / 101325.0), rel=1e-3)
    assert rep.storages == {"tank": pytest.approx(stored, rel=1e-6)}
    assert abs(rep.closure_rel) < 1e-6
    assert not rep.sinks
    nl = sepp_net.units.ureg.Quantity(src.drawn_kg, "kg").to("NL").magnitude
    assert src.normal_litres == pytest.approx(nl, rel=1e-12)     # the library's unit NL


def test_a_vent_is_a_sink_and_the_balance_closes():
    model = sepp_net.compile(tank(vent=2e-9))
    res = model.simulate(t_end=1.0)
    rep = report(res, "air")
    vent = 2e-9 * np.trapezoid(res["tank.p"] - 1e5, res.time)
    assert rep.sinks["vent"] == pytest.approx(vent, rel=1e-6)
    assert rep.boundary_net_kg == pytest.approx(rep.stored_change_kg, rel=1e-6)
    text = str(report(res, "air"))
    assert "supply (atest.PressureSource): drawn" in text and "NL" in text
    assert "vent: exhausted" in text and "closure" in text


def test_simulate_summary_prints_the_report(tmp_path, capsys):
    net = write_yaml(tmp_path, TANK_YAML)
    assert main(["simulate", str(net), "--summary"]) == 0
    out = capsys.readouterr().out
    assert "air consumption over t = 0 .. 1 s" in out
    assert "supply (atest.PressureSource)" in out and "mismatch" in out


def test_the_air_report_applies_where_air_is_and_needs_a_run(tmp_path, capsys):
    """reports_for lists "air" for a model with a pneumatic port and not for a
    mass-spring-damper, whose --summary says that no report applies; a Result read from a
    CSV (no model) is refused with a ValueError, an unknown report name with a KeyError
    naming the close one."""
    from test_analysis_parts import MSD_YAML
    model = sepp_net.compile(tank())
    assert "air" in reports_for(model)
    msd = write_yaml(tmp_path, MSD_YAML)
    assert reports_for(sepp_net.compile(sepp_net.load(msd))) == []
    assert main(["simulate", str(msd), "--summary"]) == 0
    assert "--summary: no report applies to this model" in capsys.readouterr().out
    res = model.simulate(t_end=0.1)
    res.to_csv(tmp_path / "r.csv")
    with pytest.raises(ValueError, match="needs the result of a model run"):
        report(sepp_net.Result.from_csv(tmp_path / "r.csv"), "air")
    with pytest.raises(KeyError, match="did you mean 'air'"):
        report(res, "airr")


class _UndeclaredTank(sepp_net.Component, type_name="atest.UndeclaredTank"):
    """The isothermal tank of test_analysis_parts without its Stored declaration."""
    a = sepp_net.Port("pneumatic", storage=True)
    p = sepp_net.State("Pa", start=1e5, nominal=1e5)

    def equations(self):
        self.der(self.p, R_AIR * T_AIR * self.a.m_flow / 1e-3)
        self.eq(self.a.p, self.p)
        self.eq(self.a.T, T_AIR)


def test_a_component_that_declares_nothing_leaves_the_closure_open():
    """A tank that stores mass but declares no Stored: listed with an unknown (NaN) change,
    the closure is n/a (not silently 'closed')."""
    net = tank()
    net.components.pop("tank")
    net.connections.clear()
    net.add("tank", "atest.UndeclaredTank")
    net.connect("supply.port", "r.a")
    net.connect("r.b", "tank.a")
    net.outputs.clear()
    model = sepp_net.compile(net)
    rep = report(model.simulate(t_end=0.5), "air")
    assert math.isnan(rep.storages["tank"]) and math.isnan(rep.closure_kg)
    assert "closure: n/a" in str(rep)


def test_declared_work_and_heat_of_the_library():
    """closed_loop.yaml: the cylinder declares Work("rod.f", "rod.v"), so work_J is
    -∫ rod.f rod.v dt; a Volume declares Heat("Q_flow"), heat_J = ∫ Q̇ dt."""
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    model = sepp_net.compile(sepp_net.load(root / "netlists" / "closed_loop.yaml"))
    res = model.simulate(t_end=1.0)
    rep = report(res, "air")
    work = np.trapezoid(-res["cylinder.rod.f"] * res["cylinder.rod.v"], res.time)
    assert rep.work_J["cylinder"] == pytest.approx(work, rel=1e-12)
    net = tank()
    net.components.pop("tank")
    net.connections.clear()
    net.add("tank", "pneumatic.Volume", V=1e-3)
    net.connect("supply.port", "r.a")
    net.connect("r.b", "tank.a")
    net.outputs.clear()
    model = sepp_net.compile(net)
    res = model.simulate(t_end=0.5)
    rep = report(res, "air")
    assert rep.heat_J["tank"] == pytest.approx(np.trapezoid(res["tank.Q_flow"], res.time),
                                               rel=1e-12)
    assert rep.heat_J["tank"] < 0          # charging heats the gas; the wall cools it


def test_the_air_report_knows_no_component_type_or_gas_constant():
    """The report sums declarations: no type names, no R in its source."""
    import inspect
    from sepp_net.components.pneumatic import air
    src = inspect.getsource(air)
    for word in ("Source\"", "Atmosphere", "287", "R_AIR", "Cylinder", "simulate import"):
        assert word not in src


def test_rod_seal_leak_is_an_exhaust_and_the_balance_closes():
    """closed_loop.yaml with a rod-seal leak K_leak_ext = 1e-9 kg/(s Pa): the cylinder
    declares Exhaust(m_flow="m_leak"), so sinks["cylinder"] = ∫ K (pB - p_atm) dt and the
    mass closure stays within 1e-3 (without the declaration it would be off by the leak)."""
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    model = sepp_net.compile(sepp_net.load(root / "netlists" / "closed_loop.yaml"))
    res = model.simulate(t_end=2.0, params={"cylinder.K_leak_ext": 1e-9})
    rep = report(res, "air")
    leak = np.trapezoid(1e-9 * (res["cylinder.pB"] - 101325.0), res.time)
    assert rep.sinks["cylinder"] == pytest.approx(leak, rel=1e-9)
    assert leak > 1e-3 * rep.sources[0].drawn_kg
    assert abs(rep.closure_rel) < 1e-3
