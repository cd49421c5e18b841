"""Pneumatic components in small networks, against closed forms and hand calculations
(docs/physics.md §Volume cases A and B, §Cylinder, §Valves, §Butterfly valve and linkage,
§Restrictions)."""
import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

import sepp_net
from sepp_net.components.pneumatic import flow
from sepp_net.components.pneumatic.butterfly import CV_TABLE, THETA_TABLE, pchip_expr

K, R, CV, CP = 1.4, 287.0, 717.5, 1004.5
T20 = 293.15
ATM = 101325.0


def at(res, name, t):
    return float(np.interp(t, res.time, res[name]))


# -- sources, volume: docs/physics.md §Volume -----------------------------------------------------
def charge_net(heat="adiabatic", law="eq44", **orifice):
    net = sepp_net.Netlist(name="charge")
    net.add("src", "pneumatic.PressureSource", p="8 bar", T=T20)
    net.add("orf", "pneumatic.Orifice", area="7.30 mm^2", cd=0.82, law=law, **orifice)
    net.add("tank", "pneumatic.Volume", V="1 L", p0="1 atm", heat=heat)
    net.connect("src.port", "orf.a")
    net.connect("orf.b", "tank.a")
    return net


def test_case_a_adiabatic_charging():
    """dp/dt = k sqrt(R Ts) Cd A ps ψmax / V = 13.32 bar/s while choked; T(p) closed form;
    reaches 0.5283 ps at 0.2413 s with T = 374.5 K (docs/physics.md §Volume, case A)."""
    res = sepp_net.compile(charge_net()).simulate(t_end=0.3, output_step=1e-3, rtol=1e-8,
                                                  atol=1e-8)
    p, T, t = res["tank.p"], res["tank.T"], res.time
    S = 0.82 * 7.30e-6
    rate = K * math.sqrt(R * T20) * S * 8e5 * flow.PSI_MAX / 1e-3
    assert rate / 1e5 == pytest.approx(13.32, rel=1e-3)
    assert (p[20] - p[0]) / t[20] == pytest.approx(rate, rel=1e-3)
    choked = p < flow.R_CR * 8e5
    T_th = p / (ATM / T20 + (p - ATM) / (K * T20))
    assert np.max(np.abs(T[choked] / T_th[choked] - 1)) < 1e-4
    t_cr = brentq(lambda tt: at(res, "tank.p", tt) - flow.R_CR * 8e5, 0.1, 0.3)
    assert t_cr == pytest.approx(0.2413, rel=2e-3)
    assert at(res, "tank.T", t_cr) == pytest.approx(374.5, abs=0.3)
    # the source delivers what the orifice passes; the tank's mass grows by it
    assert res["src.m_flow"][5] == pytest.approx(res["orf.m_flow"][5], rel=1e-12)
    assert res["orf.m_flow"][5] == pytest.approx(S * flow.C0 * 8e5 / math.sqrt(T20), rel=1e-9)
    dm = np.trapezoid(res["orf.m_flow"], t)
    assert res["tank.m"][-1] - res["tank.m"][0] == pytest.approx(dm, rel=1e-4)


def test_case_b_choked_blowdown():
    """p(0.05) = 7.009, p(0.1) = 6.156 (T = 272.0 K), p(0.2) = 4.782 bar (case B)."""
    net = sepp_net.Netlist(name="blowdown")
    net.add("tank", "pneumatic.Volume", V="1 L", p0="8 bar", T0=T20, heat="adiabatic")
    net.add("orf", "pneumatic.Orifice", area="11.71 mm^2", cd=0.82)
    net.add("atm", "pneumatic.Atmosphere")
    net.connect("tank.a", "orf.a")
    net.connect("orf.b", "atm.port")
    res = sepp_net.compile(net).simulate(t_end=0.2, output_step=1e-3, rtol=1e-8, atol=1e-8)
    for tt, pbar in [(0.05, 7.009), (0.1, 6.156), (0.2, 4.782)]:
        assert at(res, "tank.p", tt) / 1e5 == pytest.approx(pbar, rel=1e-3)
    assert at(res, "tank.T", 0.1) == pytest.approx(272.0, abs=0.1)
    t, p, T = res.time, res["tank.p"], res["tank.T"]
    S = 0.82 * 11.71e-6
    p_th = 8e5 * (1 + (K - 1) / 2 * S * flow.PSI_MAX * math.sqrt(R * T20) / 1e-3 * t) ** (
        -2 * K / (K - 1))
    assert np.max(np.abs(p / p_th - 1)) < 1e-5
    assert np.max(np.abs(T / (T20 * (p / 8e5) ** ((K - 1) / K)) - 1)) < 1e-5
    assert res["atm.m_flow"][10] == pytest.approx(res["orf.m_flow"][10], rel=1e-12)


def test_iso6358_orifice_charges_like_eq44():
    """C = 0 takes the sonic conductance of cd·area: the choked rate is the same."""
    res = sepp_net.compile(charge_net(law="iso6358")).simulate(t_end=0.05, output_step=1e-3,
                                                               rtol=1e-8, atol=1e-8)
    assert (res["tank.p"][20] - res["tank.p"][0]) / 0.02 / 1e5 == pytest.approx(13.32, rel=2e-3)


def test_iso6358_orifice_with_given_sonic_conductance():
    """C = 1.5 dm³/(s bar): choked ṁ = C ρ0 ps sqrt(T0/Ts), dp/dt = k R Ts ṁ / V."""
    net = charge_net(law="iso6358", C="1.5 dm^3/(s*bar)")
    res = sepp_net.compile(net).simulate(t_end=0.05, output_step=1e-3, rtol=1e-8, atol=1e-8)
    m = 1.5e-8 * 1.185 * 8e5
    assert res["orf.m_flow"][5] == pytest.approx(m, rel=1e-9)
    assert (res["tank.p"][20] - res["tank.p"][0]) / 0.02 == pytest.approx(K * R * T20 * m / 1e-3,
                                                                          rel=2e-3)


def test_isothermal_charging():
    """Isothermal volume: dp/dt = R T_wall ṁ/V = (13.32 / k) bar/s while choked."""
    res = sepp_net.compile(charge_net("isothermal")).simulate(t_end=0.05, output_step=1e-3,
                                                              rtol=1e-8, atol=1e-8)
    assert (res["tank.p"][20] - res["tank.p"][0]) / 0.02 / 1e5 == pytest.approx(13.32 / K,
                                                                                 rel=2e-3)
    assert np.allclose(res["tank.a.T"], T20)
    # the wall supplies cv T ṁ - ṁ cp T = -R T ṁ (the heat of isothermal compression leaves)
    m = res["orf.m_flow"][10]
    assert res["tank.Q_flow"][10] == pytest.approx(-R * T20 * m, rel=1e-6)


def test_wall_heat_relaxation_with_sphere_area():
    """Closed rigid volume at 350 K: T - Tw = (T0 - Tw) exp(-t/τ), τ = m cv/(h A_w),
    A_w = (36π)^(1/3) V^(2/3) when A_w = 0 (docs/physics.md §Volume)."""
    net = sepp_net.Netlist(name="cool")
    net.add("tank", "pneumatic.Volume", V="1 L", p0="5 bar", T0=350.0, h=50.0)
    net.add("plug", "pneumatic.Orifice", area=0.0)     # a closed valve to the atmosphere
    net.add("atm", "pneumatic.Atmosphere")
    net.connect("tank.a", "plug.a")
    net.connect("plug.b", "atm.port")
    res = sepp_net.compile(net).simulate(t_end=20.0, output_step=0.01, rtol=1e-8, atol=1e-8)
    A_w = (36 * math.pi) ** (1 / 3) * 1e-3 ** (2 / 3)
    assert A_w == pytest.approx(0.04836, abs=1e-5)
    m = 5e5 * 1e-3 / (R * 350.0)
    tau = m * CV / (50.0 * A_w)
    for tt in (0.5 * tau, tau, 2 * tau):
        assert at(res, "tank.T", tt) - T20 == pytest.approx((350 - T20) * math.exp(-tt / tau),
                                                            rel=2e-4)
    # rigid and closed: p/T constant
    assert np.allclose(res["tank.p"] / res["tank.T"], 5e5 / 350.0, rtol=1e-6)


def test_conservation_two_volumes():
    """Closed adiabatic system: total mass and internal energy Σ m cv T stay constant."""
    net = sepp_net.Netlist(name="closed")
    net.add("v1", "pneumatic.Volume", V="1 L", p0="6 bar", T0=320.0, heat="adiabatic")
    net.add("v2", "pneumatic.Volume", V="0.5 L", p0="1 bar", T0=280.0, heat="adiabatic")
    net.add("orf", "pneumatic.Orifice", area="2 mm^2", cd=0.8)
    net.connect("v1.a", "orf.a")
    net.connect("orf.b", "v2.a")
    res = sepp_net.compile(net).simulate(t_end=1.0, output_step=1e-3, rtol=1e-10, atol=1e-10)
    m = res["v1.m"] + res["v2.m"]
    U = res["v1.m"] * CV * res["v1.T"] + res["v2.m"] * CV * res["v2.T"]
    assert np.max(np.abs(m / m[0] - 1)) < 1e-6
    assert np.max(np.abs(U / U[0] - 1)) < 1e-6
    # it equalised: same pressure at the end, U = (p1V1 + p2V2)/(k-1) fixed
    assert res["v1.p"][-1] == pytest.approx(res["v2.p"][-1], rel=1e-5)
    assert res["v1.p"][-1] == pytest.approx((6e5 * 1e-3 + 1e5 * 0.5e-3) / 1.5e-3, rel=1e-5)


def test_two_port_volume_through_flow_and_signal_source():
    """Source (p from a signal) -> orifice -> volume (a, b) -> orifice -> atmosphere.
    Steady state: T = T_source (adiabatic mixing), ṁ1(ps, p) = ṁ2(p, p_atm)."""
    net = sepp_net.Netlist(name="through")
    net.add("cmd", "signal.Constant", k=4e5)
    net.add("src", "pneumatic.PressureSource", p="7 bar", T=300.0)
    net.add("o1", "pneumatic.Orifice", area="3 mm^2", cd=1.0)
    net.add("vol", "pneumatic.Volume", V="0.1 L", heat="adiabatic")
    net.add("o2", "pneumatic.Orifice", area="2 mm^2", cd=1.0)
    net.add("atm", "pneumatic.Atmosphere")
    net.connect("cmd.y", "src.p_in")
    net.connect("src.port", "o1.a")
    net.connect("o1.b", "vol.a")
    net.connect("vol.b", "o2.a")
    net.connect("o2.b", "atm.port")
    res = sepp_net.compile(net).simulate(t_end=6.0, output_step=1e-2, rtol=1e-8, atol=1e-8)
    assert res["src.port.p"][-1] == pytest.approx(4e5)       # the signal overrides p
    assert res["vol.T"][-1] == pytest.approx(300.0, rel=1e-5)
    p_ss = brentq(lambda p: f(flow.mdot_eq44(3e-6, 4e5, 300, p, 300))
                  - f(flow.mdot_eq44(2e-6, p, 300, ATM, 300)), 1.1e5, 3.99e5)
    assert res["vol.p"][-1] == pytest.approx(p_ss, rel=1e-5)
    assert res["vol.a.m_flow"][-1] == pytest.approx(-res["vol.b.m_flow"][-1], rel=1e-5)


def f(x):
    return float(x)


# -- valve: docs/physics.md §Valves ---------------------------------------------------------------
def valve_net(u=0.0, o_T=0.0, order=2, p_cham="3 bar", area_PA="7 mm^2", cd=0.72, ps="7 bar",
              V="1 L", step=None, f_n=80.0, zeta=0.8):
    net = sepp_net.Netlist(name="valve")
    if step is None:
        net.add("cmd", "signal.Constant", k=u)
    else:
        net.add("cmd", "signal.Step", height=step, t_step=0.0)
    net.add("src", "pneumatic.PressureSource", p=ps)
    net.add("atm", "pneumatic.Atmosphere")
    net.add("valve", "pneumatic.ProportionalValve43", area="7 mm^2", area_PA=area_PA, cd=cd,
            o_T=o_T, order=order, f_n=f_n, zeta=zeta)
    net.add("va", "pneumatic.Volume", V=V, p0=p_cham, heat="adiabatic")
    net.add("vb", "pneumatic.Volume", V=V, p0=p_cham, heat="adiabatic")
    net.connect("cmd.y", "valve.u")
    net.connect("src.port", "valve.P")
    net.connect("valve.T", "atm.port")
    net.connect("valve.A", "va.a")
    net.connect("valve.B", "vb.a")
    return net


def test_spool_second_order_step_overshoot():
    """ζ = 0.8: overshoot exp(-πζ/sqrt(1-ζ²)) = 1.52 %, peak at π/(ωn sqrt(1-ζ²)) 
    (docs/physics.md §Valves)."""
    res = sepp_net.compile(valve_net(step=5.0)).simulate(t_end=0.03, output_step=1e-5,
                                                         rtol=1e-9, atol=1e-9)
    xs = res["valve.xs"]
    z = 0.8
    over = math.exp(-math.pi * z / math.sqrt(1 - z * z))
    assert over == pytest.approx(0.0152, abs=1e-4)
    assert xs.max() / 0.5 - 1 == pytest.approx(over, abs=1e-4)
    wn = 2 * math.pi * 80
    assert res.time[np.argmax(xs)] == pytest.approx(math.pi / (wn * math.sqrt(1 - z * z)),
                                                    rel=1e-2)
    assert xs[-1] == pytest.approx(0.5, rel=1e-4)
    assert res["valve.s"][-1] == pytest.approx(xs[-1], rel=1e-9)   # inside ±1: s = xs


def test_spool_first_order():
    res = sepp_net.compile(valve_net(step=10.0, order=1)).simulate(t_end=0.02, output_step=1e-5,
                                                                   rtol=1e-9, atol=1e-9)
    tau = 1 / (2 * math.pi * 80)
    assert at(res, "valve.xs", tau) == pytest.approx(1 - math.exp(-1), rel=1e-4)
    assert np.all(res["valve.vs"] == 0.0)
    # a saturated spool opens the edges fully: A_PA = area + leak
    assert res["valve.A_PA"][-1] == pytest.approx(7e-6 + 1e-10, rel=1e-12)
    assert res["valve.A_AT"][-1] == pytest.approx(1e-10, rel=1e-12)


def test_closed_centre_leaks_only():
    """u = 0, critical centre: every edge is at its leakage floor, the chambers hold."""
    res = sepp_net.compile(valve_net(u=0.0)).simulate(t_end=1.0, output_step=1e-2)
    for e in ("A_PA", "A_PB", "A_AT", "A_BT"):
        assert np.all(res[f"valve.{e}"] == pytest.approx(1e-10, rel=1e-12))
    S = 0.72 * 1e-10
    expect = f(flow.mdot_eq44(S, 7e5, T20, 3e5, T20)) - f(flow.mdot_eq44(S, 3e5, T20, ATM, T20))
    assert res["valve.m_flow_A"][0] == pytest.approx(expect, rel=1e-9)
    assert abs(expect) < 1e-7
    assert abs(res["va.p"][-1] - 3e5) < 50.0
    assert abs(res["vb.p"][-1] - 3e5) < 50.0


def test_abt_centre_vents_a_and_b():
    """Semi-open ABT centre (o_T = -0.05): at u = 0 the chambers vent, P stays closed."""
    res = sepp_net.compile(valve_net(u=0.0, o_T=-0.05, V="0.05 L")).simulate(t_end=3.0,
                                                                             output_step=1e-2)
    A_exh = 7e-6 * f(flow.edge_opening(0.0, -0.05, 1e-3)) + 1e-10
    assert res["valve.A_AT"][0] == pytest.approx(A_exh, rel=1e-12)
    assert A_exh / 7e-6 == pytest.approx(0.05 / 1.05, rel=0.02)
    assert res["valve.A_PA"][0] == pytest.approx(1e-10, rel=1e-12)
    # initial venting flow out of A is the orifice flow A -> T
    assert -res["valve.m_flow_A"][0] == pytest.approx(
        f(flow.mdot_eq44(0.72 * A_exh, 3e5, T20, ATM, T20))
        - f(flow.mdot_eq44(0.72e-10, 7e5, T20, 3e5, T20)), rel=1e-9)
    assert res["va.p"][-1] < 1.02 * ATM and res["vb.p"][-1] < 1.02 * ATM
    assert res["valve.P.m_flow"][-1] < 1e-6


def test_valve_full_opening_reproduces_case_a():
    """u = 10 V, P -> A 0.82 × 7.30 mm² from 8 barA into 1 L: 13.32 bar/s once the spool
    is open (docs/physics.md §Volume case A, 'charge through P -> A, full opening')."""
    net = valve_net(step=10.0, o_T=0.0, p_cham="1 atm", area_PA="7.30 mm^2", cd=0.82,
                    ps="8 bar")
    res = sepp_net.compile(net).simulate(t_end=0.06, output_step=1e-4, rtol=1e-8, atol=1e-8)
    rate = (at(res, "va.p", 0.05) - at(res, "va.p", 0.03)) / 0.02
    assert rate / 1e5 == pytest.approx(13.32, rel=5e-3)
    # B is connected to the exhaust: it stays at 1 atm
    assert res["vb.p"][-1] == pytest.approx(ATM, rel=1e-3)


def test_valve_with_volume_less_junctions():
    """Exhaust through a silencer orifice and A through a hose orifice: the junctions have
    no volume (algebraic p, T: kept so by choice, ``algebraic_nodes``, against the node
    rule); closed centre first (leakage only), then a 10 V step."""
    net = sepp_net.Netlist(name="junctions")
    net.algebraic_nodes = True
    net.add("cmd", "signal.Step", height=10.0, t_step=0.5)
    net.add("src", "pneumatic.PressureSource", p="7 bar")
    net.add("atm", "pneumatic.Atmosphere")
    net.add("sil", "pneumatic.Orifice", area="20 mm^2")
    net.add("valve", "pneumatic.ProportionalValve43")
    net.add("hose", "pneumatic.Orifice", area="10 mm^2")
    net.add("va", "pneumatic.Volume", V="0.2 L")
    net.add("vb", "pneumatic.Volume", V="0.2 L", p0="3 bar")
    net.connect("cmd.y", "valve.u")
    net.connect("src.port", "valve.P")
    net.connect("valve.T", "sil.a")
    net.connect("sil.b", "atm.port")
    net.connect("valve.A", "hose.a")
    net.connect("hose.b", "va.a")
    net.connect("valve.B", "vb.a")
    model = sepp_net.compile(net)
    assert model.dae.counts["algebraic variables"] >= 2
    res = model.simulate(t_end=2.0, output_step=1e-3)
    # closed centre: B holds 3 bar, A stays at 1 atm (leakage of order 1e-7 kg/s only)
    assert abs(at(res, "vb.p", 0.49) - 3e5) < 50 and abs(at(res, "va.p", 0.49) - ATM) < 50
    assert abs(at(res, "valve.T.p", 0.49) - ATM) < 1.0
    # the junction balances (to the solver's tolerance): what the valve exhausts passes the
    # silencer
    scale = np.abs(res["sil.m_flow"]).max()
    assert scale > 1e-3
    assert np.max(np.abs(res["sil.m_flow"] + res["valve.T.m_flow"])) < 1e-4 * scale
    # open: A fills to the supply, B vents to the atmosphere
    assert res["va.p"][-1] == pytest.approx(7e5, rel=1e-3)
    assert res["vb.p"][-1] == pytest.approx(ATM, rel=1e-3)


# -- cylinder: docs/physics.md §Cylinder ----------------------------------------------------------
def cylinder_net(pA="5 bar", pB="2 bar", kind="asymmetric", fixed_x=None, mass=None, x0=0.2,
                 v0=0.0, big="1 cm^2", **cyl):
    net = sepp_net.Netlist(name="cyl")
    net.add("sa", "pneumatic.PressureSource", p=pA)
    net.add("sb", "pneumatic.PressureSource", p=pB)
    net.add("oa", "pneumatic.Orifice", area=big, cd=1.0)
    net.add("ob", "pneumatic.Orifice", area=big, cd=1.0)
    net.add("cyl", "pneumatic.Cylinder", kind=kind, pA0=pA, pB0=pB, **cyl)
    if fixed_x is not None:
        net.add("ground", "mechanical.Fixed", x0=fixed_x)
        net.connect("cyl.rod", "ground.flange")
    else:
        net.add("mass", "mechanical.Mass", m=mass, x0=x0, v0=v0)
        net.connect("cyl.rod", "mass.flange")
    net.connect("sa.port", "oa.a")
    net.connect("oa.b", "cyl.A")
    net.connect("sb.port", "ob.a")
    net.connect("ob.b", "cyl.B")
    return net


@pytest.mark.parametrize("kind", ["asymmetric", "symmetric"])
def test_cylinder_static_force_balance(kind):
    res = sepp_net.compile(cylinder_net(kind=kind, fixed_x=0.2)).simulate(t_end=0.2,
                                                                          output_step=1e-2)
    D, d = 0.1, 0.05
    A_ann = math.pi * (D ** 2 - d ** 2) / 4
    A_A = math.pi * D ** 2 / 4 if kind == "asymmetric" else A_ann
    if kind == "asymmetric":
        assert A_A * 1e6 == pytest.approx(7853.98, abs=0.01)
        assert A_ann * 1e6 == pytest.approx(5890.49, abs=0.01)
    pA, pB = res["cyl.pA"][-1], res["cyl.pB"][-1]
    assert pA == pytest.approx(5e5) and pB == pytest.approx(2e5)
    F = 5e5 * A_A - 2e5 * A_ann - ATM * (A_A - A_ann)
    assert res["cyl.F_pressure"][-1] == pytest.approx(F, rel=1e-9)
    # the ground takes the whole rod force (no friction at rest, stops far away)
    assert res["ground.flange.f"][-1] == pytest.approx(F, rel=1e-6)
    assert res["cyl.V_A"][-1] == pytest.approx(50e-6 + A_A * 0.2, rel=1e-12)
    assert res["cyl.V_B"][-1] == pytest.approx(50e-6 + A_ann * 0.2, rel=1e-12)
    assert abs(res["cyl.F_stop"][-1]) < 1e-9


def test_end_stop_holds_the_piston():
    """6 bar in A pushes a 25 kg piston into the stroke end: it rests at L + F/k_stop."""
    net = cylinder_net(pA="6 bar", pB="1 atm", mass=25.0, x0=0.35, b_visc=75.0)
    res = sepp_net.compile(net).simulate(t_end=1.0, output_step=1e-3, rtol=1e-7, atol=1e-7)
    F = res["cyl.F_pressure"][-1]
    assert F == pytest.approx(6e5 * math.pi * 0.1 ** 2 / 4 - ATM * math.pi * 0.1 ** 2 / 4,
                              rel=1e-5)
    assert res["cyl.x"][-1] == pytest.approx(0.4 + F / 1e7, abs=1e-5)
    assert abs(res["mass.v"][-1]) < 1e-6
    assert res["cyl.F_stop"][-1] == pytest.approx(-F, rel=1e-4)
    # the impact overshoot stays below the undamped bound v_impact sqrt(m/k), and above F/k
    v_imp = float(np.interp(0.4, res["cyl.x"][:np.argmax(res["cyl.x"])],
                            res["mass.v"][:np.argmax(res["cyl.x"])]))
    assert v_imp > 1.0
    assert 0.4 + F / 1e7 < res["cyl.x"].max() < 0.4 + v_imp * math.sqrt(25.0 / 1e7)


def test_cylinder_friction_coast_down():
    """Vented chambers, 20 kg coasting at 0.2 m/s against b v + Fc: closed form
    v = (v0 + Fc/b) exp(-b t/m) - Fc/b (f_static defaults to f_coulomb)."""
    m, b, Fc = 20.0, 200.0, 20.0
    net = cylinder_net(pA="1 atm", pB="1 atm", mass=m, x0=0.1, v0=0.2, big="20 cm^2",
                       b_visc=b, f_coulomb=Fc)
    res = sepp_net.compile(net).simulate(t_end=0.05, output_step=1e-3, rtol=1e-8, atol=1e-8)
    for tt in (0.02, 0.05):
        v = (0.2 + Fc / b) * math.exp(-b * tt / m) - Fc / b
        assert at(res, "mass.v", tt) == pytest.approx(v, rel=2e-3)
    v = res["mass.v"]
    assert res["cyl.F_friction"] == pytest.approx(b * v + Fc * np.tanh(v / 1e-3), rel=1e-9)


def test_stribeck_friction_value():
    net = cylinder_net(pA="1 atm", pB="1 atm", mass=2.0, x0=0.1, v0=0.01, big="3 cm^2",
                       f_coulomb=10.0, f_static=15.0, v_stribeck=0.01)
    res = sepp_net.compile(net).simulate(t_end=0.002, output_step=1e-3, rtol=1e-8, atol=1e-8)
    v = res["mass.v"][0]
    assert v == 0.01
    # tanh(10) [Fc + (Fs - Fc) e^-1]
    assert res["cyl.F_friction"][0] == pytest.approx(math.tanh(10.0) * (10 + 5 * math.exp(-1)),
                                                     rel=1e-12)


def test_closed_chamber_is_isentropic_air_spring():
    """h = 0, chamber A sealed (orifice of area 0): p_A V_A^k and T_A V_A^(k-1) stay constant
    while the piston oscillates on the air spring."""
    net = sepp_net.Netlist(name="spring")
    net.add("atm", "pneumatic.Atmosphere")
    net.add("seal", "pneumatic.Orifice", area=0.0)
    net.add("vent", "pneumatic.Orifice", area="3 cm^2", cd=1.0)
    net.add("atm2", "pneumatic.Atmosphere")
    net.add("cyl", "pneumatic.Cylinder", bore=0.05, rod_diameter=0.02, V0_A=20e-6, h=0.0,
            pA0="3 bar")
    net.add("mass", "mechanical.Mass", m=5.0, x0=0.1)
    net.connect("atm.port", "seal.a")
    net.connect("seal.b", "cyl.A")
    net.connect("cyl.B", "vent.a")
    net.connect("vent.b", "atm2.port")
    net.connect("cyl.rod", "mass.flange")
    res = sepp_net.compile(net).simulate(t_end=0.5, output_step=1e-3, rtol=1e-9, atol=1e-9)
    assert res["cyl.x"].max() - res["cyl.x"].min() > 0.05        # it really moves
    inv = res["cyl.pA"] * res["cyl.V_A"] ** K
    assert np.max(np.abs(inv / inv[0] - 1)) < 1e-5
    invT = res["cyl.TA"] * res["cyl.V_A"] ** (K - 1)
    assert np.max(np.abs(invT / invT[0] - 1)) < 1e-5
    assert np.max(np.abs(res["cyl.m_A"] / res["cyl.m_A"][0] - 1)) < 1e-6


# -- butterfly valve: docs/physics.md §Butterfly valve and linkage --------------------------------
def test_pchip_log_cv_through_table_and_monotone():
    th = ca.SX.sym("th")
    fun = ca.Function("cv", [th], [ca.exp(pchip_expr(THETA_TABLE, np.log(CV_TABLE), th))])
    vals = np.array(fun(np.array(THETA_TABLE)[None, :])).ravel()
    assert vals == pytest.approx(CV_TABLE, rel=1e-12)
    grid = np.linspace(0, 90, 9001)
    cv = np.array(fun(grid[None, :])).ravel()
    assert np.all(np.diff(cv) > 0)
    # C¹: left and right slopes agree at the interior nodes
    dfun = ca.Function("dcv", [th], [ca.jacobian(pchip_expr(THETA_TABLE, np.log(CV_TABLE), th),
                                                 th)])
    for x in THETA_TABLE[1:-1]:
        assert float(dfun(x - 1e-9)) == pytest.approx(float(dfun(x + 1e-9)), rel=1e-6)
    # between 10° and 20° log Cv is monotone cubic, not linear: Cv(15°) lies between the ends
    assert 4.0 < float(fun(15.0)) < 148.0


def butterfly_net(angle_deg=90.0, p1="1.2 bar", law="iec60534", Ct=0.0, use_flange=False, **kw):
    net = sepp_net.Netlist(name="bfv")
    net.add("src", "pneumatic.PressureSource", p=p1)
    net.add("bfv", "pneumatic.ButterflyValve", law=law, Ct=Ct,
            angle=math.radians(angle_deg), **kw)
    net.add("atm", "pneumatic.Atmosphere")
    net.connect("src.port", "bfv.a")
    net.connect("bfv.b", "atm.port")
    if use_flange:
        net.add("shaft", "mechanical.RotationalFixed", phi0=math.radians(angle_deg))
        net.connect("bfv.flange", "shaft.flange")
    return net


def iec_flow(cv, xT, p1, p2, T=T20):
    x = (p1 - p2) / p1
    xs = min(x, xT)
    Y = 1 - xs / (3 * xT)
    return 2.4027e-5 * cv * Y * math.sqrt(p1 / (R * T) * p1 * xs)


def test_butterfly_iec_subsonic_and_choked():
    res = sepp_net.compile(butterfly_net(90.0, "1.2 bar")).simulate(t_end=0.01,
                                                                    output_step=1e-2)
    assert res["bfv.Cv"][0] == pytest.approx(3250.0, rel=1e-3)
    assert res["bfv.m_flow"][0] == pytest.approx(iec_flow(3250.0, 0.25, 1.2e5, ATM), rel=2e-3)
    # 40° at 3 bar: x = 0.66 > x_T = 0.4375: choked, Y = 2/3
    res = sepp_net.compile(butterfly_net(40.0, "3 bar", use_flange=True)).simulate(
        t_end=0.01, output_step=1e-2)
    assert res["bfv.theta"][0] == pytest.approx(40.0, rel=1e-9)
    assert res["bfv.Cv"][0] == pytest.approx(420.0, rel=1e-9)
    assert res["bfv.m_flow"][0] == pytest.approx(iec_flow(420.0, 0.4375, 3e5, ATM), rel=1e-6)


def test_butterfly_linear_cv_interpolation():
    net = butterfly_net(11.7, "1.2 bar", interp="linear")
    res = sepp_net.compile(net).simulate(t_end=0.01, output_step=1e-2)
    from scipy.interpolate import PchipInterpolator
    assert res["bfv.Cv"][0] == pytest.approx(float(PchipInterpolator(THETA_TABLE, CV_TABLE)(11.7)),
                                             rel=1e-6)
    res = sepp_net.compile(butterfly_net(11.7, "1.2 bar")).simulate(t_end=0.01, output_step=1e-2)
    assert res["bfv.Cv"][0] == pytest.approx(math.exp(float(PchipInterpolator(
        THETA_TABLE, np.log(CV_TABLE))(11.7))), rel=1e-6)


def test_butterfly_orifice_law_and_torque():
    res = sepp_net.compile(butterfly_net(20.0, "1.6 bar", law="orifice", Ct=0.1,
                                         use_flange=True)).simulate(t_end=0.01, output_step=1e-2)
    S = 2.4027e-5 * 148.0 / math.sqrt(2)
    assert res["bfv.m_flow"][0] == pytest.approx(f(flow.mdot_eq44(S, 1.6e5, T20, ATM, T20)),
                                                 rel=1e-9)
    dp = 1.6e5 - ATM
    # T_h = Ct D³ Δp (closing): the shaft holds it (24 N m at 0.3 bar)
    assert res["bfv.torque"][0] == pytest.approx(0.1 * 0.2 ** 3 * dp, rel=1e-9)
    assert res["shaft.flange.tau"][0] == pytest.approx(-0.1 * 0.2 ** 3 * dp, rel=1e-9)


# -- diffuser, pipe, sensors: docs/physics.md §Restrictions --------------------------------
def test_diffuser_choked_and_subsonic():
    for p, choked in ((3e5, True), (1.5e5, False)):
        net = sepp_net.Netlist(name="dif")
        net.add("src", "pneumatic.PressureSource", p=p)
        net.add("dif", "pneumatic.Diffuser", area="325 mm^2", cd=0.7)
        net.connect("src.port", "dif.a")
        res = sepp_net.compile(net).simulate(t_end=0.01, output_step=1e-2)
        S = 0.7 * 325e-6
        if choked:
            expect = S * flow.C0 * p / math.sqrt(T20)
        else:
            expect = S * p / math.sqrt(R * T20) * f(flow.psi(ATM / p))
        assert res["dif.m_flow"][0] == pytest.approx(expect, rel=1e-12)
        assert res["src.m_flow"][0] == pytest.approx(expect, rel=1e-12)


def test_pipe_between_source_and_atmosphere():
    net = sepp_net.Netlist(name="pipe")
    net.add("src", "pneumatic.PressureSource", p="1.1 bar")
    net.add("pipe", "pneumatic.Pipe", length=5.0, diameter=0.008, roughness=0.0)
    net.add("atm", "pneumatic.Atmosphere", p=1e5)
    net.connect("src.port", "pipe.a")
    net.connect("pipe.b", "atm.port")
    res = sepp_net.compile(net).simulate(t_end=0.01, output_step=1e-2)
    m, Re = res["pipe.m_flow"][0], res["pipe.Re"][0]
    D = 0.008
    A = math.pi * D ** 2 / 4
    fr = brentq(lambda fr: 1 / math.sqrt(fr) + 2 * math.log10(2.51 / (Re * math.sqrt(fr))),
                1e-3, 0.2)
    assert Re == pytest.approx(m * D / (A * flow.MU_AIR), rel=1e-9)
    assert Re > 1e4
    assert m == pytest.approx(A * math.sqrt((1.1e5 ** 2 - 1e10) / (R * T20 * fr * 5.0 / D)),
                              rel=5e-3)


def test_flow_sensor_first_order_lag_and_pressure_sensor():
    net = sepp_net.Netlist(name="meter")
    net.add("src", "pneumatic.PressureSource", p="4 bar")
    net.add("fm", "pneumatic.FlowSensor", tau=0.2)
    net.add("orf", "pneumatic.Orifice", area="2 mm^2", cd=0.8)
    net.add("atm", "pneumatic.Atmosphere")
    net.add("ps", "pneumatic.PressureSensor")
    net.connect("src.port", "fm.a")
    net.connect("fm.b", "orf.a", "ps.a")
    net.connect("orf.b", "atm.port")
    res = sepp_net.compile(net).simulate(t_end=1.0, output_step=1e-3, rtol=1e-8, atol=1e-8)
    m = 0.8 * 2e-6 * flow.C0 * 4e5 / math.sqrt(T20)
    assert res["orf.m_flow"][-1] == pytest.approx(m, rel=1e-9)
    assert at(res, "fm.m_flow", 0.2) == pytest.approx(m * (1 - math.exp(-1)), rel=1e-4)
    assert res["fm.m_flow"][-1] == pytest.approx(m * (1 - math.exp(-5)), rel=1e-4)
    assert np.allclose(res["ps.p"], 4e5)
    assert res["fm.b.T"][-1] == pytest.approx(T20)
