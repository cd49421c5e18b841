"""Bristle friction (mechanical.LuGreFriction, mechanical.ElastoPlasticFriction):
sticking, breakaway, Stribeck curve, drift, and beside a pneumatic cylinder. Parameters
of issue 11: F_C = 100 N, F_S = 150 N on 10 kg."""
import math

import numpy as np
import pytest

import sepp_net
from sepp_net.components.mechanical.friction import elastoplastic, lugre, stribeck

M, FC, FS, VS, S0 = 10.0, 100.0, 150.0, 0.01, 1e5
S1 = 2 * math.sqrt(S0 * M)                       # critical bristle damping
LUGRE = dict(sigma0=S0, sigma1=S1, sigma2=0.0, f_coulomb=FC, f_static=FS, v_stribeck=VS)
EP = dict(LUGRE, z_ba=0.95 * FC / S0)                 # elastic up to 95 N
BRISTLES = [("mechanical.LuGreFriction", LUGRE), ("mechanical.ElastoPlasticFriction", EP)]


def presliding(F, g=FS, sigma0=S0):
    """Quasi-static LuGre presliding displacement under a force F < g from z = 0.

    For v > 0 and v ≪ v_s, dz/dx = 1 - σ0 z/g, so z(x) = (g/σ0)(1 - exp(-σ0 x/g)); the
    force is held when σ0 z = F: x_p = (g/σ0) ln(g/(g - F)) (> F/σ0: part of the
    deflection is plastic, Canudas de Wit et al. 1995).
    """
    return g / sigma0 * math.log(g / (g - F))


def _pushed_mass(friction="mechanical.LuGreFriction", force=None, **fp):
    """10 kg on friction, pushed by F_in (a signal) into a mechanical.Force."""
    net = sepp_net.Netlist(name="friction")
    net.add("mass", "mechanical.Mass", m=M)
    net.add("fric", friction, **fp)
    net.add("push", "mechanical.Force")
    net.add("load", force[0], **force[1])
    port = "fric.flange" if friction == "mechanical.Friction" else "fric.a"
    net.connect("mass.flange", port, "push.flange")
    net.connect("load.y", "push.F_in")
    return sepp_net.compile(net)


def test_bristle_laws_steady_state_is_the_stribeck_curve():
    """At z = g(v)/σ0·sign(v) both laws give dz/dt = 0 and F = g(v) sign(v) + σ2 v
    (floats); inside z_ba the elasto-plastic bristle is purely elastic."""
    for v in (-0.03, -1e-3, 2e-3, 0.05):
        g = stribeck(v, FC, FS, VS)
        z = g / S0 * math.copysign(1.0, v)
        for dz, F in (lugre(v, z, S0, S1, 3.0, g, 1e-9),
                      elastoplastic(v, z, S0, S1, 3.0, g, 0.5 * FC / S0, 1e-9)):
            assert float(dz) == pytest.approx(0.0, abs=1e-12)
            assert float(F) == pytest.approx(math.copysign(g, v) + 3.0 * v, rel=1e-12)
    # elasto-plastic inside z_ba: a pure spring, dz/dt = v (LuGre relaxes)
    dz, _ = elastoplastic(1e-3, 0.4 * FC / S0, S0, S1, 0.0, FS, 0.5 * FC / S0, 1e-9)
    assert float(dz) == 1e-3
    assert float(lugre(1e-3, 0.4 * FC / S0, S0, S1, 0.0, FS, 1e-9)[0]) < 1e-3
    assert float(stribeck(0.0, FC, FS, VS)) == FS
    assert float(stribeck(VS, FC, FS, VS)) == pytest.approx(FC + (FS - FC) / math.e)


def test_lugre_holds_a_force_below_breakaway_with_presliding_only():
    """50 N ramped in over 1 s, held to 10 s: x(10 s) = x_p = (F_S/σ0) ln(F_S/(F_S - F))
    within 1 % (0.608 mm; F/σ0 = 0.5 mm is the elastic part), and no drift while held;
    the tanh law (mechanical.Friction) creeps ~0.35 mm/s under the same load."""
    model = _pushed_mass(force=("signal.Ramp", {"height": 50.0, "duration": 1.0}), **LUGRE)
    res = model.simulate(t_end=10.0, output_step=0.01)
    x, t = res["mass.x"], res.time
    assert x[-1] == pytest.approx(presliding(50.0), rel=1e-2)
    assert res["fric.z"][-1] == pytest.approx(50.0 / S0, rel=1e-6)      # elastic part
    assert abs(x[-1] - x[t.searchsorted(2.0)]) < 1e-9                   # holds: no creep
    tanh = _pushed_mass("mechanical.Friction", ("signal.Ramp", {"height": 50.0, "duration": 1.0}),
                        f_coulomb=FC, f_static=FS, v_stribeck=VS)
    xt = tanh.simulate(t_end=10.0, output_step=0.01)["mass.x"]
    creep = (xt[-1] - xt[t.searchsorted(2.0)]) / 8.0
    assert creep == pytest.approx(3.47e-4, rel=0.05)                    # issue 11: 0.35 mm/s
    assert xt[-1] > 5 * x[-1]


def test_lugre_step_load_moves_less_than_its_presliding_displacement_in_10_s():
    """Issue 11 Done-when: a 50 N step (not ramped) on the resting mass. The bristle-mass
    transient overshoots a little (critically damped σ1): max x < 1.15 x_p, and from
    t = 1 s to 10 s the mass moves less than 1 nm."""
    model = _pushed_mass(force=("signal.Constant", {"k": 50.0}), **LUGRE)
    res = model.simulate(t_end=10.0, output_step=0.01)
    x = res["mass.x"]
    assert np.max(np.abs(x)) < 1.15 * presliding(50.0)
    assert abs(x[-1] - x[100]) < 1e-9


def _breakaway(duration, friction="mechanical.LuGreFriction", params=LUGRE):
    model = _pushed_mass(friction, ("signal.Ramp", {"height": 200.0, "duration": duration}),
                         **params)
    res = model.simulate(t_end=duration, output_step=duration / 2000)
    return float(np.max(res["fric.F"])), res


@pytest.mark.parametrize("friction, params", BRISTLES)
def test_bristles_break_away_at_the_static_force(friction, params):
    """Force ramped 0 -> 200 N at 2 N/s: the peak friction force (the breakaway force)
    is within 3 % below F_S = 150 N, then the mass slides on the Coulomb level; a
    faster ramp (10 N/s) breaks away lower, the rate dependence Canudas de Wit et al. 1995 show."""
    slow, res = _breakaway(100.0, friction, params)
    assert 0.97 * FS < slow < FS
    assert res["mass.v"][-1] > 0.1                                 # sliding at the end
    fast, _ = _breakaway(20.0, friction, params)
    assert fast < slow


@pytest.mark.parametrize("friction, params", BRISTLES)
def test_bristles_stribeck_curve_at_steady_velocity(friction, params):
    """Very heavy masses coasting at v_k (they barely slow down): after the bristle
    transient F = F_C + (F_S - F_C) exp(-(v/v_s)²) + σ2 v at the measured v, and the
    same for a negative velocity, through flange b (relative velocity v_a - v_b)."""
    speeds = [2e-3, 5e-3, 1e-2, 2e-2, 5e-2]
    net = sepp_net.Netlist(name="stribeck")
    for k, v in enumerate(speeds):
        net.add(f"m{k}", "mechanical.Mass", m=1e9, v0=v)
        net.add(f"f{k}", friction, **{**params, "sigma2": 400.0})
        net.connect(f"m{k}.flange", f"f{k}.a")
    net.add("ground", "mechanical.Mass", m=1e9, v0=0.01)          # b moves: v = -0.01
    net.add("body", "mechanical.Fixed")
    net.add("fb", friction, **{**params, "sigma2": 400.0})
    net.connect("body.flange", "fb.a")
    net.connect("ground.flange", "fb.b")
    res = sepp_net.compile(net).simulate(t_end=10.0, output_step=0.1)   # τ_z = g/(σ0 v) ≤ 0.75 s
    for k in range(len(speeds)):
        v = res[f"m{k}.v"][-1]
        ref = FC + (FS - FC) * math.exp(-(v / VS) ** 2) + 400.0 * v
        assert res[f"f{k}.F"][-1] == pytest.approx(ref, rel=1e-4)
    v = res["fb.v"][-1]
    assert v == pytest.approx(-0.01, rel=1e-3)
    ref = -(FC + (FS - FC) * math.exp(-(v / VS) ** 2)) + 400.0 * v
    assert res["fb.F"][-1] == pytest.approx(ref, rel=1e-4)


def test_elastoplastic_holds_exactly_the_elastic_displacement():
    """Issue 11 Done-when, strictly: a 50 N step below σ0 z_ba = 95 N on the resting
    mass: a critically damped spring, so x rises to F/σ0 = 0.5 mm without overshoot and
    stays there (|x| <= F/σ0 over 10 s, x(10 s) = F/σ0)."""
    model = _pushed_mass("mechanical.ElastoPlasticFriction", ("signal.Constant", {"k": 50.0}),
                         **EP)
    x = model.simulate(t_end=10.0, output_step=0.01)["mass.x"]
    assert np.max(np.abs(x)) <= 50.0 / S0 * (1 + 1e-6)
    assert x[-1] == pytest.approx(50.0 / S0, rel=1e-6)


def test_oscillating_force_below_breakaway_lugre_drifts_elastoplastic_does_not():
    """F = 50 + 40 sin(2π t) N (10..90 N < F_C): over 8 cycles LuGre drifts by about
    0.7 mm per cycle (plastic presliding, Dupont et al. 2002); the elasto-plastic
    model (elastic up to 95 N) returns to the same x every cycle (< 1 nm)."""
    drift = {}
    for friction, params in BRISTLES:
        model = _pushed_mass(friction, ("signal.Sine", {"amplitude": 40.0, "offset": 50.0,
                                                        "freq": 1.0}), **params)
        x = model.simulate(t_end=10.0, output_step=0.01)["mass.x"]
        drift[friction] = x[1000] - x[200]
    assert drift["mechanical.LuGreFriction"] > 4e-3
    assert abs(drift["mechanical.ElastoPlasticFriction"]) < 1e-9


def _cylinder_on_lugre(dp):
    """A D100 cylinder at mid-stroke with its own friction zero, chamber A fed at
    p_atm + dp, B vented; the rod carries 10 kg and a LuGre element to the ground."""
    p_atm = 101325.0
    net = sepp_net.Netlist(name="cyl_lugre")
    net.add("supply", "pneumatic.PressureSource", p=p_atm + dp)
    net.add("vent", "pneumatic.Atmosphere")
    net.add("inlet", "pneumatic.Orifice", area=5e-6)
    net.add("outlet", "pneumatic.Orifice", area=5e-6)
    net.add("cyl", "pneumatic.Cylinder", f_coulomb=0.0, b_visc=0.0)
    net.add("mass", "mechanical.Mass", m=M, x0=0.2)
    net.add("seals", "mechanical.LuGreFriction", **LUGRE)
    net.connect("supply.port", "inlet.a")
    net.connect("inlet.b", "cyl.A")
    net.connect("cyl.B", "outlet.a")
    net.connect("outlet.b", "vent.port")
    net.connect("cyl.rod", "mass.flange", "seals.a")
    return sepp_net.compile(net).simulate(t_end=2.0, output_step=0.01)


def test_lugre_beside_a_cylinder_holds_below_and_slides_above_breakaway():
    """Pressure force dp·πD²/4 on the rod: 80 N (dp = 10.19 kPa) is held with a
    presliding displacement below x_p(80 N) + 10 %; 250 N breaks away and the rod
    slides (more than 5 cm in 2 s)."""
    area = math.pi * 0.1 ** 2 / 4
    res = _cylinder_on_lugre(80.0 / area)
    assert res["cyl.F_pressure"][-1] == pytest.approx(80.0, rel=1e-3)
    assert res["seals.F"][-1] == pytest.approx(80.0, rel=1e-3)
    assert 0.0 < res["mass.x"][-1] - 0.2 < 1.1 * presliding(80.0)
    res = _cylinder_on_lugre(250.0 / area)
    assert res["mass.x"][-1] - 0.2 > 0.05


def test_one_stribeck_level_for_every_friction_law():
    """The LuGre level g(v) is the shared law of mechanical/laws.py (one law per
    phenomenon), and stribeck_friction is tanh(v/v_eps)·g(v) + b v with that same g:
    g(v_S) = F_C + (F_S - F_C)/e."""
    from sepp_net.components.mechanical import laws
    assert stribeck is laws.stribeck_level
    v, ve, b = 0.7 * VS, 1e-4, 3.0
    assert float(laws.stribeck_level(VS, FC, FS, VS)) == pytest.approx(
        FC + (FS - FC) / math.e, rel=1e-12)
    assert float(laws.stribeck_friction(v, FC, FS, VS, ve, b)) == pytest.approx(
        math.tanh(v / ve) * float(stribeck(v, FC, FS, VS)) + b * v, rel=1e-12)
