"""Mechanical components against closed-form references (translational, rotational, linkage)."""
import math

import numpy as np
import pytest

import sepp_net
from sepp_net.components.mechanical.linkage import scotch_yoke_angle


def _msd(m=2.0, k=200.0, d=None, x0=0.1, v0=0.0):
    net = sepp_net.Netlist(name="msd")
    net.add("mass", "mechanical.Mass", m=m, x0=x0, v0=v0)
    net.add("spring", "mechanical.Spring", k=k)
    net.add("ground", "mechanical.Fixed")
    ends_a, ends_b = ["mass.flange", "spring.a"], ["spring.b", "ground.flange"]
    if d is not None:
        net.add("damper", "mechanical.Damper", d=d)
        ends_a.append("damper.a")
        ends_b.append("damper.b")
    net.connect(*ends_a)
    net.connect(*ends_b)
    return net


def _zero_crossings(t, x):
    """Times where x crosses 0 downwards (linear interpolation)."""
    i = np.where((x[:-1] > 0) & (x[1:] <= 0))[0]
    return t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])


def test_mass_spring_damper_free_response():
    m, k, d, x0 = 2.0, 200.0, 4.0, 0.1
    res = sepp_net.compile(_msd(m, k, d, x0)).simulate(t_end=3.0, output_step=1e-3,
                                                       rtol=1e-9, atol=1e-9)
    t, x = res.time, res["mass.x"]
    wn = math.sqrt(k / m)
    zeta = d / (2 * math.sqrt(k * m))
    wd = wn * math.sqrt(1 - zeta ** 2)
    exact = x0 * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    assert np.max(np.abs(x - exact)) < 1e-6
    # period from successive downward zero crossings: 2π/ω_d
    tz = _zero_crossings(t, x)
    assert len(tz) >= 4
    assert np.mean(np.diff(tz)) == pytest.approx(2 * math.pi / wd, rel=1e-4)
    # amplitude decay over one damped period: exp(-ζ ω_n T_d)
    td = 2 * math.pi / wd
    x_a, x_b = np.interp([0.5, 0.5 + td], t, x)
    assert x_b / x_a == pytest.approx(math.exp(-zeta * wn * td), rel=1e-4)
    # the spring and damper forces are what the mass feels (Σf = 0 at the node)
    assert np.allclose(res["spring.F"], k * x, atol=1e-9)
    assert np.allclose(res["mass.flange.f"], -(k * x + d * res["mass.v"]), atol=1e-6)


def test_spring_mass_period_and_param_override():
    model = sepp_net.compile(_msd(m=2.0, k=200.0, x0=0.05))
    for m in (2.0, 4.5):   # no recompilation between the runs
        res = model.simulate(t_end=2.0, output_step=5e-4, params={"mass.m": m}, rtol=1e-9,
                             atol=1e-9)
        tz = _zero_crossings(res.time, res["mass.x"])
        assert np.mean(np.diff(tz)) == pytest.approx(2 * math.pi * math.sqrt(m / 200.0),
                                                     rel=1e-5)
        # energy is conserved without damping
        e = 0.5 * m * res["mass.v"] ** 2 + 0.5 * 200.0 * res["mass.x"] ** 2
        assert np.ptp(e) < 1e-5 * e[0]


def test_fixed_position_free_length_and_force_sign():
    """Static: spring from a wall at x0 = 0.5 with l0 = 0.2, pulled by F = 30 N in +x."""
    net = sepp_net.Netlist(name="static")
    net.add("mass", "mechanical.Mass", m=1.0, x0=0.7)
    net.add("spring", "mechanical.Spring", k=300.0, l0=0.2)
    net.add("damper", "mechanical.Damper", d=60.0)
    net.add("wall", "mechanical.Fixed", x0=0.5)
    net.add("pull", "mechanical.Force", F=30.0)
    net.connect("mass.flange", "spring.a", "damper.a", "pull.flange")
    net.connect("spring.b", "damper.b", "wall.flange")
    res = sepp_net.compile(net).simulate(t_end=3.0, output_step=1e-2, rtol=1e-9, atol=1e-9)
    assert res["mass.x"][-1] == pytest.approx(0.5 + 0.2 + 30.0 / 300.0, abs=1e-6)
    assert res["spring.F"][-1] == pytest.approx(30.0, abs=1e-4)       # stretched: tension
    assert res["wall.flange.f"][-1] == pytest.approx(30.0, abs=1e-4)   # the spring pulls the wall
    assert res["pull.flange.f"][0] == pytest.approx(-30.0)             # source: f = -F
    assert np.allclose(res["wall.flange.x"], 0.5)


def test_force_on_damped_mass_reaches_F_over_b_with_time_constant_m_over_b():
    m, b, F, F_extra = 5.0, 25.0, 40.0, 10.0
    net = sepp_net.Netlist(name="fd")
    net.add("mass", "mechanical.Mass", m=m)
    net.add("damper", "mechanical.Damper", d=b)
    net.add("ground", "mechanical.Fixed")
    net.add("push", "mechanical.Force", F=F)
    net.add("extra", "signal.Constant", k=f"{F_extra} N")    # a force: y [N] feeds F_in
    net.connect("mass.flange", "damper.a", "push.flange")
    net.connect("damper.b", "ground.flange")
    net.connect("extra.y", "push.F_in")
    model = sepp_net.compile(net)
    tau = m / b
    res = model.simulate(t_end=10 * tau, output_step=tau / 100, rtol=1e-9, atol=1e-9)
    v_inf = (F + F_extra) / b
    assert res["mass.v"][-1] == pytest.approx(v_inf * (1 - math.exp(-10)), rel=1e-6)
    i = np.argmin(np.abs(res.time - tau))
    assert res["mass.v"][i] == pytest.approx(v_inf * (1 - math.exp(-1)), rel=1e-5)
    exact = v_inf * (1 - np.exp(-res.time / tau))
    assert np.max(np.abs(res["mass.v"] - exact)) < 1e-6
    # F_in left open counts as 0
    net2 = sepp_net.Netlist(name="fd2")
    net2.add("mass", "mechanical.Mass", m=m)
    net2.add("damper", "mechanical.Damper", d=b)
    net2.add("ground", "mechanical.Fixed")
    net2.add("push", "mechanical.Force", F=F)
    net2.connect("mass.flange", "damper.a", "push.flange")
    net2.connect("damper.b", "ground.flange")
    res2 = sepp_net.compile(net2).simulate(t_end=20 * tau, output_step=tau / 10)
    assert res2["mass.v"][-1] == pytest.approx(F / b, rel=1e-5)


def _stop_net(F, x0=0.05, v0=0.0, m=2.0):
    net = sepp_net.Netlist(name="stop")
    net.add("mass", "mechanical.Mass", m=m, x0=x0, v0=v0)
    net.add("stop", "mechanical.EndStop", x_min=0.0, x_max=0.1)
    net.add("push", "mechanical.Force", F=F)
    net.add("fric", "mechanical.Friction", b_visc=50.0)
    net.connect("mass.flange", "stop.flange", "push.flange", "fric.flange")
    return net


@pytest.mark.parametrize("F", [500.0, -800.0])
def test_end_stop_holds_mass_within_F_over_k(F):
    res = sepp_net.compile(_stop_net(F)).simulate(t_end=1.0, output_step=1e-3)
    k = 1e7
    x_end = res["mass.x"][-1]
    if F > 0:
        assert 0.1 < x_end < 0.1 + 1.001 * F / k
        assert x_end == pytest.approx(0.1 + F / k, abs=0.01 * abs(F) / k)
    else:
        assert -1.001 * abs(F) / k < x_end < 0.0
        assert x_end == pytest.approx(F / k, abs=0.01 * abs(F) / k)
    assert res["stop.F"][-1] == pytest.approx(-F, rel=1e-4)      # the stop balances the push
    assert abs(res["mass.v"][-1]) < 1e-6
    # never more penetration than a few times the static one (critically damped-ish stop)
    assert np.max(res["mass.x"]) < 0.1 + 5e-3 and np.min(res["mass.x"]) > -5e-3


def test_end_stop_is_inactive_between_the_stops():
    """Free coasting between the stops: no force, the mass keeps its velocity."""
    net = sepp_net.Netlist(name="coast")
    net.add("mass", "mechanical.Mass", m=1.0, x0=0.01, v0=0.1)
    net.add("stop", "mechanical.EndStop", x_min=0.0, x_max=0.1)
    net.connect("mass.flange", "stop.flange")
    res = sepp_net.compile(net).simulate(t_end=0.5, output_step=1e-3)
    assert np.max(np.abs(res["stop.F"][res["mass.x"] < 0.099])) < 1e-9
    i = np.searchsorted(res.time, 0.5)
    assert res["mass.x"][i] == pytest.approx(0.06, abs=1e-9)
    # after the bounce at x_max it moves back (the stop pushes but never pulls)
    res = sepp_net.compile(net).simulate(t_end=1.5, output_step=1e-3)
    assert np.max(res["mass.x"]) < 0.1 + 1e-3
    assert res["mass.v"][-1] < 0
    assert np.min(res["stop.F"]) <= 0 and np.max(res["stop.F"]) < 1e-9


def test_coulomb_friction_decelerates_at_Fc_over_m():
    m, Fc, v0 = 2.0, 10.0, 1.0
    net = sepp_net.Netlist(name="coulomb")
    net.add("mass", "mechanical.Mass", m=m, v0=v0)
    net.add("fric", "mechanical.Friction", f_coulomb=Fc, v_eps=1e-4)
    net.connect("mass.flange", "fric.flange")
    res = sepp_net.compile(net).simulate(t_end=0.4, output_step=1e-3, rtol=1e-8, atol=1e-8)
    t, v = res.time, res["mass.v"]
    a = Fc / m                                 # 5 m/s², stops at t = v0/a = 0.2 s
    sliding = t < 0.19
    assert np.max(np.abs(v[sliding] - (v0 - a * t[sliding]))) < 1e-4
    assert np.allclose(res["fric.F"][sliding], Fc, rtol=1e-6)
    assert abs(v[-1]) < 1e-3                   # at rest after the stop
    assert res["mass.x"][-1] == pytest.approx(v0 ** 2 / (2 * a), abs=1e-4)


def test_stribeck_curve_matches_eq_4_8():
    """F(v) = tanh(v/v_eps)[F_C + (F_S - F_C) exp(-(v/V_S)²)] + b v along a run."""
    Fc, Fs, vs, b, ve = 50.0, 75.0, 0.01, 100.0, 1e-3
    net = sepp_net.Netlist(name="stribeck")
    net.add("mass", "mechanical.Mass", m=1.0, v0=0.05)
    net.add("fric", "mechanical.Friction", f_coulomb=Fc, f_static=Fs, v_stribeck=vs,
            b_visc=b, v_eps=ve)
    net.add("push", "mechanical.Force", F=55.0)
    net.connect("mass.flange", "fric.flange", "push.flange")
    res = sepp_net.compile(net).simulate(t_end=0.1, output_step=1e-3)
    v = res["mass.v"]
    ref = np.tanh(v / ve) * (Fc + (Fs - Fc) * np.exp(-(v / vs) ** 2)) + b * v
    assert np.allclose(res["fric.F"], ref, rtol=1e-12, atol=1e-9)
    assert res["fric.F"][0] == pytest.approx(
        math.tanh(50) * (Fc + 25 * math.exp(-25)) + 5.0, rel=1e-12)
    # f_static defaults to f_coulomb: no Stribeck bump
    net.add("fric2", "mechanical.Friction", f_coulomb=Fc, v_eps=ve)
    net.add("mass2", "mechanical.Mass", m=1.0, v0=0.004)
    net.connect("mass2.flange", "fric2.flange")
    res = sepp_net.compile(net).simulate(t_end=1e-4, output_step=1e-4)
    assert res["fric2.F"][0] == pytest.approx(Fc * math.tanh(4.0), rel=1e-12)


def test_position_sensor_reads_offset_position_and_takes_no_force():
    net = sepp_net.Netlist(name="sensor")
    net.add("mass", "mechanical.Mass", m=1.0, x0=0.3, v0=0.2)
    net.add("sensor", "mechanical.PositionSensor", offset=0.1)
    net.add("gain", "signal.Gain", k=25.0)         # thesis transducer, 25 V/m
    net.connect("mass.flange", "sensor.flange")
    net.connect("sensor.x", "gain.u")
    res = sepp_net.compile(net).simulate(t_end=1.0, output_step=0.01)
    assert np.allclose(res["mass.v"], 0.2)             # no force from the sensor
    assert np.allclose(res["sensor.x"], 0.2 + 0.2 * res.time, atol=1e-9)
    assert np.allclose(res["sensor.v"], 0.2)
    assert np.allclose(res["gain.y"], 25.0 * (0.2 + 0.2 * res.time), atol=1e-8)


def test_scotch_yoke_angle_closed_form():
    r = 0.1 / math.sqrt(2)
    assert float(scotch_yoke_angle(0.0, r)) == pytest.approx(0.0, abs=1e-12)
    assert float(scotch_yoke_angle(0.1, r)) == pytest.approx(math.pi / 2, abs=1e-12)
    assert float(scotch_yoke_angle(r * math.sin(math.pi / 4), r)) == pytest.approx(math.pi / 4)
    # inverse of s = r [sin(θ - 45°) + sin 45°]
    for th in (0.3, 0.9, 1.4):
        s = r * (math.sin(th - math.pi / 4) + math.sin(math.pi / 4))
        assert float(scotch_yoke_angle(s, r)) == pytest.approx(th, abs=1e-12)
    # guarded beyond the geometric range: finite
    assert math.isfinite(float(scotch_yoke_angle(0.2, r)))


def _linkage_net(kind="scotch_yoke", x0=0.0, F=0.0, T=0.0, b=200.0):
    net = sepp_net.Netlist(name="link")
    net.add("rod", "mechanical.Mass", m=5.0, x0=x0)
    net.add("fric", "mechanical.Friction", b_visc=b)
    net.add("push", "mechanical.Force", F=F)
    net.add("link", "mechanical.Linkage", kind=kind)
    net.add("load", "mechanical.Torque", tau=T)
    net.connect("rod.flange", "fric.flange", "push.flange", "link.a")
    net.connect("link.b", "load.flange")
    return net


def test_linkage_angle_at_stroke_ends_and_power_balance():
    r = 0.1 / math.sqrt(2)
    model = sepp_net.compile(_linkage_net())
    for x0, phi in ((0.0, 0.0), (0.1, math.pi / 2), (0.05, scotch_yoke_angle(0.05, r))):
        res = model.simulate(t_end=1e-3, output_step=1e-3, params={"rod.x0": x0})
        assert res["link.b.phi"][0] == pytest.approx(float(phi), abs=1e-12)
    # a rod force opens the disc against a load torque: equilibrium where F = T θ'(s),
    # i.e. cos(θ - π/4) = T/(F r); with T = F r cos(π/8) the disc settles at θ = 3π/8
    F = 400.0
    T = F * r * math.cos(math.pi / 8)
    x_mid = r * math.sin(math.pi / 4)
    res = sepp_net.compile(_linkage_net(x0=x_mid, F=F, T=-T)).simulate(
        t_end=3.0, output_step=1e-3, rtol=1e-9, atol=1e-9)
    assert res["link.b.phi"][-1] == pytest.approx(3 * math.pi / 8, abs=1e-5)
    assert res["rod.x"][-1] == pytest.approx(r * (math.sin(math.pi / 8) + math.sin(math.pi / 4)),
                                             abs=1e-6)
    # kinematics and virtual work all along the run
    th = np.array([float(scotch_yoke_angle(s, r)) for s in res["rod.x"]])
    assert np.allclose(res["link.b.phi"], th, atol=1e-12)
    assert np.allclose(res["link.b.w"], res["rod.v"] / (r * np.cos(th - math.pi / 4)),
                       rtol=1e-9, atol=1e-12)
    power = res["link.a.f"] * res["link.a.v"] + res["link.b.tau"] * res["link.b.w"]
    scale = np.max(np.abs(res["link.a.f"] * res["link.a.v"]))
    assert scale > 1.0 and np.max(np.abs(power)) < 1e-9 * scale
    # the torque on the shaft of a rod force f_a is f_a r cos(θ - π/4) (virtual work)
    assert np.allclose(-res["link.b.tau"], res["link.a.f"] * r * np.cos(th - math.pi / 4),
                       rtol=1e-9)
    assert np.allclose(res["link.b.tau"], -T)


def test_rack_and_pinion_linkage():
    rp = 0.2 / math.pi
    res = sepp_net.compile(_linkage_net(kind="rack_pinion", x0=0.02, F=50.0, T=-2.0)).simulate(
        t_end=0.5, output_step=1e-3)
    assert np.allclose(res["link.b.phi"], res["rod.x"] / rp, atol=1e-12)
    assert np.allclose(res["link.b.w"], res["rod.v"] / rp, atol=1e-12)
    assert np.allclose(res["link.a.f"], 2.0 / rp, rtol=1e-12)     # T = F r_p
    # steady speed: (F - T/r_p) / b
    assert res["rod.v"][-1] == pytest.approx((50.0 - 2.0 / rp) / 200.0, rel=1e-4)


def test_inertia_torsion_spring_period_and_damped_torque():
    J, k = 0.02, 8.0
    net = sepp_net.Netlist(name="torsion")
    net.add("disc", "mechanical.Inertia", J=J, phi0=0.3)
    net.add("shaft", "mechanical.RotationalSpring", k=k)
    net.add("frame", "mechanical.RotationalFixed")
    net.connect("disc.flange", "shaft.a")
    net.connect("shaft.b", "frame.flange")
    res = sepp_net.compile(net).simulate(t_end=1.0, output_step=2e-4, rtol=1e-9, atol=1e-9)
    w = math.sqrt(k / J)
    assert np.max(np.abs(res["disc.phi"] - 0.3 * np.cos(w * res.time))) < 1e-6
    assert np.allclose(res["shaft.T"], k * res["disc.phi"], atol=1e-9)
    # torque source on a damped inertia: w -> T/d with time constant J/d
    J, d, T = 0.5, 2.0, 3.0
    net = sepp_net.Netlist(name="spin")
    net.add("disc", "mechanical.Inertia", J=J, w0=0.0)
    net.add("bearing", "mechanical.RotationalDamper", d=d)
    net.add("frame", "mechanical.RotationalFixed", phi0=1.0)
    net.add("motor", "mechanical.Torque", tau=T)
    net.connect("disc.flange", "bearing.a", "motor.flange")
    net.connect("bearing.b", "frame.flange")
    res = sepp_net.compile(net).simulate(t_end=2.5, output_step=1e-3, rtol=1e-9, atol=1e-9)
    exact = T / d * (1 - np.exp(-res.time * d / J))
    assert np.max(np.abs(res["disc.w"] - exact)) < 1e-6
    assert np.allclose(res["frame.flange.phi"], 1.0)


def test_shared_stribeck_law_closed_form():
    """stribeck_friction(v) = tanh(v/v_eps)[F_C + (F_S - F_C) exp(-(v/v_S)²)] + b v
    (thesis eq. 4.8): at v = v_S, F = tanh(v_S/v_eps)(F_C + (F_S - F_C)/e) + b v_S; odd in v;
    F_S at the peak for v_eps ≪ v ≪ v_S."""
    import math
    from sepp_net.components.mechanical.laws import stribeck_friction
    Fc, Fs, vs, ve, b = 100.0, 150.0, 0.01, 1e-4, 75.0
    F = float(stribeck_friction(vs, Fc, Fs, vs, ve, b))
    assert F == pytest.approx(math.tanh(vs / ve) * (Fc + (Fs - Fc) / math.e) + b * vs, rel=1e-12)
    assert float(stribeck_friction(-vs, Fc, Fs, vs, ve, b)) == pytest.approx(-F, rel=1e-12)
    assert float(stribeck_friction(1e-3, Fc, Fs, vs, ve, 0.0)) == pytest.approx(Fs, rel=0.02)


def test_contact_gate_is_c1():
    """g(s) = 3s² - 2s³ on [0, 1], 0 below, 1 above: value and slope continuous at both ends."""
    from sepp_net.components.mechanical.laws import contact_gate
    g = lambda d: float(contact_gate(d, 1.0))   # noqa: E731
    h = 1e-7
    assert g(0.0) == 0.0 and g(1.0) == 1.0 and g(0.5) == 0.5
    assert (g(h) - g(0.0)) / h < 1e-6 and (g(1.0) - g(1.0 - h)) / h < 1e-6
