"""Regression tests for the physics fixes of the library audit (issue 11 item 8).

Each test states the closed form or hand computation it checks; docs/physics.md gives the
laws (§Cylinder, §Mechanical laws, §Restrictions, §Sources).
"""
import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

import sepp_net
from sepp_net.components.mechanical import laws
from sepp_net.components.pneumatic import flow
from sepp_net.components.pneumatic.volume import V_MIN_FRACTION, chamber_volume
from sepp_net.errors import NetlistError

K, CV = 1.4, 717.5
ATM = 101325.0
D, d, L, V0 = 0.1, 0.05, 0.4, 50e-6
A_A, A_B = math.pi * D ** 2 / 4, math.pi * (D ** 2 - d ** 2) / 4


def impact_net(v0, vented):
    """25 kg on a D100/d50 cylinder at x0 = 0.2 m flying towards the cap at v0 < 0;
    adiabatic chambers, no friction, undamped stops (c_stop = 0): the only energy leaving
    is the enthalpy through the ports (plugged: orifices of area 0)."""
    net = sepp_net.Netlist(name="impact")
    area = "3 cm^2" if vented else 0.0
    net.add("cyl", "pneumatic.Cylinder", h=0.0, c_stop=0.0)
    net.add("mass", "mechanical.Mass", m=25.0, x0=0.2, v0=v0)
    net.connect("cyl.rod", "mass.flange")
    for side in "AB":
        net.add(f"atm{side}", "pneumatic.Atmosphere")
        net.add(f"o{side}", "pneumatic.Orifice", area=area, cd=1.0)
        net.connect(f"atm{side}.port", f"o{side}.a")
        net.connect(f"o{side}.b", f"cyl.{side}")
    return net


def energy(res):
    """½ M v² + U_A + U_B + p_atm (A_A - A_B) x, U = p V/(k - 1) (the stops store nothing
    when the piston is off them)."""
    kin = 0.5 * 25.0 * res["mass.v"] ** 2
    gas = (res["cyl.pA"] * res["cyl.V_A"] + res["cyl.pB"] * res["cyl.V_B"]) / (K - 1.0)
    return kin + gas + ATM * (A_A - A_B) * res["cyl.x"]


def test_chamber_volume_is_linear_and_floored():
    """V = V0 + A s exactly inside the stroke; V ≥ 1e-3 V0 beyond a penetration of V0/A,
    and dV/ds is A inside and → 0 past the floor (C¹)."""
    V, dV = chamber_volume(V0, A_A, 0.1, A_A * 1e-5)
    assert float(V) == V0 + A_A * 0.1 and float(dV) == A_A
    V, dV = chamber_volume(V0, A_A, -2 * V0 / A_A, A_A * 1e-5)
    assert float(V) == pytest.approx(V_MIN_FRACTION * V0, rel=1e-9) and float(dV) < 1e-12


def test_20_m_s_impact_on_a_vented_cylinder_conserves_energy():
    """Vented chambers (3 cm² to the atmosphere), 25 kg at 20 m/s into the cap: the piston
    penetrates the stop by ~30 mm, far past V0/A = 6.4 mm. Energy balance off the stops:
    ½ M v² + U_A + U_B + p_atm (A_A - A_B) x - ∫ (Ḣ_A + Ḣ_B) dt is constant (Ḣ: enthalpy
    flows into the chambers). It holds to 1e-5; the former floored volume with V̇ = A v
    created 62 % of the initial energy (pA 534 bar)."""
    res = sepp_net.compile(impact_net(-20.0, vented=True)).simulate(
        t_end=0.05, output_step=1e-6, rtol=1e-9, atol=1e-9)
    x = res["cyl.x"]
    assert x.min() < -2 * V0 / A_A                      # far past the old floor
    H_in = cumulative_trapezoid(res["cyl.A.H_flow"] + res["cyl.B.H_flow"], res.time,
                                initial=0.0)
    E = energy(res) - H_in
    off = (x > 1e-3) & (x < L - 1e-3)
    assert E[off][-1] == pytest.approx(E[0], rel=1e-5)
    assert res["mass.v"].max() > 0                     # it bounced back
    assert res["cyl.pA"].max() < 200e5


def test_stop_force_is_zero_at_the_stop_position():
    """The shared contact law pushes 0 N at zero penetration (the old softplus stop pushed
    k x_eps ln 2 = 69 N at x = 0, where most netlists start) and k·pen in contact."""
    k, c, x_eps = 1e7, 2e4, 1e-5
    assert float(laws.contact_force(0.0, 0.0, k, c, x_eps)) == 0.0
    assert float(laws.contact_force(-1e-3, -1.0, k, c, x_eps)) == 0.0
    assert float(laws.contact_force(1e-3, 0.0, k, c, x_eps)) == pytest.approx(k * 1e-3,
                                                                             rel=1e-12)
    # leaving the stop fast: damping may not pull (max(0, .))
    assert float(laws.contact_force(1e-4, -10.0, k, c, x_eps)) >= 0.0


def test_cylinder_at_rest_on_its_stop_feels_no_stop_force():
    """Piston at x = 0 with equal chamber pressures and no load: F_stop = 0, so it stays."""
    net = impact_net(0.0, vented=True)
    net.components["mass"].values["x0"] = 0.0
    res = sepp_net.compile(net).simulate(t_end=0.1, output_step=1e-3)
    assert abs(res["cyl.F_stop"][0]) < 1e-9
    assert np.max(np.abs(res["mass.x"])) < 1e-9


def test_closed_orifice_between_storage_less_nodes_runs():
    """Supply - orifice - [node] - orifice of area 0 - [node] - orifice - tank: the closed
    orifice keeps a 1e-18 m² leak (flow.open_area), so both junctions are determined: the
    first sits at the supply pressure, the second at the tank's, and the tank stays at
    1 atm (the leak is ~1e-15 kg/s). The junctions stay storage-less by choice (the node
    rule would give each the fittings' 2 cm³)."""
    net = sepp_net.Netlist(name="zero")
    net.algebraic_nodes = True
    net.add("supply", "pneumatic.PressureSource", p="6 bar")
    net.add("o1", "pneumatic.Orifice", area="1 mm^2")
    net.add("o0", "pneumatic.Orifice", area=0.0)
    net.add("o2", "pneumatic.Orifice", area="1 mm^2")
    net.add("tank", "pneumatic.Volume", V="1 L", p0="1 atm")
    net.connect("supply.port", "o1.a")
    net.connect("o1.b", "o0.a")
    net.connect("o0.b", "o2.a")
    net.connect("o2.b", "tank.a")
    res = sepp_net.compile(net).simulate(t_end=0.1)
    assert res["o1.b.p"][-1] == pytest.approx(6e5, rel=1e-6)
    assert res["tank.p"][-1] == pytest.approx(ATM, rel=1e-9)
    assert float(flow.open_area(0.0)) == flow.AREA_FLOOR
    assert float(flow.open_area(7e-6)) == 7e-6


@pytest.mark.parametrize("params", [{"b_cr": 0.95}, {"b_lam": 0.9}, {"b_lam": 0.85}])
def test_iso_blend_may_not_start_inside_the_choked_zone(params):
    """b_cr ≤ 0.9 < b_lam: the laminar blend above b_lam can never replace part of the
    choked zone r ≤ b (the ISO 6358 bracket is 1 up to r = b)."""
    net = sepp_net.Netlist(name="iso")
    with pytest.raises(NetlistError, match="bound"):
        net.add("o", "pneumatic.Orifice", law="iso6358", **params)
        sepp_net.compile(net)


def test_commanded_source_pressure_stays_positive():
    """A command p_in below p_min (1 kPa abs) is held at p_min: an absolute pressure cannot
    be negative. A ramp -2 bar -> 2 bar drives the source; the node never goes below p_min
    and follows the ramp above it."""
    net = sepp_net.Netlist(name="neg")
    net.add("cmd", "signal.Ramp", height=4e5, offset=-2e5, duration=1.0)
    net.add("supply", "pneumatic.PressureSource")
    net.add("o", "pneumatic.Orifice", area="1 mm^2")
    net.add("tank", "pneumatic.Volume", V="1 L", p0="1 atm")
    net.connect("cmd.y", "supply.p_in")
    net.connect("supply.port", "o.a")
    net.connect("o.b", "tank.a")
    res = sepp_net.compile(net).simulate(t_end=1.0, output_step=1e-2)
    p = res["supply.port.p"]
    assert p.min() == pytest.approx(1000.0)
    assert p[-1] == pytest.approx(2e5, rel=1e-9)
