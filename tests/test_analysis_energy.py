"""Air consumption: mass drawn per source (kg, normal litres), exhaust, stored mass,
closure; ``simulate --summary``."""
import math

import numpy as np
import pytest

import sepp_net
from sepp_net.analysis import air_consumption, air_consumption_report
from sepp_net.analysis.energy import RHO_N
from sepp_net.cli import main

from test_analysis_parts import R_AIR, T_AIR, TANK_YAML, tank, write_yaml


def test_charging_a_tank_draws_the_mass_it_stores():
    V, G, ps, p0 = 1e-3, 1e-8, 6e5, 1e5
    model = sepp_net.compile(tank(V=V, G=G, p_src=ps, p0=p0))
    res = model.simulate(t_end=1.0)
    rep = air_consumption(model, res)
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
    # the same report straight from the result
    assert res.air_consumption().sources[0].drawn_kg == pytest.approx(src.drawn_kg, rel=1e-12)


def test_a_vent_is_a_sink_and_the_balance_closes():
    model = sepp_net.compile(tank(vent=2e-9))
    res = model.simulate(t_end=1.0)
    rep = air_consumption(model, res)
    vent = 2e-9 * np.trapezoid(res["tank.p"] - 1e5, res.time)
    assert rep.sinks["vent"] == pytest.approx(vent, rel=1e-6)
    assert rep.boundary_net_kg == pytest.approx(rep.stored_change_kg, rel=1e-6)
    text = air_consumption_report(model, res)
    assert "supply (atest.PressureSource): drawn" in text and "NL" in text
    assert "vent: exhausted" in text and "closure" in text


def test_simulate_summary_prints_the_report(tmp_path, capsys):
    net = write_yaml(tmp_path, TANK_YAML)
    assert main(["simulate", str(net), "--summary"]) == 0
    out = capsys.readouterr().out
    assert "air consumption over t = 0 .. 1 s" in out
    assert "supply (atest.PressureSource)" in out and "mismatch" in out
