"""Actuators against their static force balances (hand computations): a single-acting
cylinder's spring, (p − p_atm) A = F0 + k x; a rodless carriage and a vane shaft on
springs, x = (pA − pB) A/k and φ = (pA − pB) D_v/k; a gripper's force on a part,
F = η (p − p_atm) A_A/(jaws · ratio)."""
import math

import pytest

import sepp_net

ATM = 101325.0


def fed(net, port, p, area="2 mm^2"):
    """Feed ``port`` from a source at p through an orifice (a chamber is a storage)."""
    name = port.replace(".", "_")
    net.add(f"src_{name}", "pneumatic.PressureSource", p=p)
    net.add(f"orf_{name}", "pneumatic.Orifice", area=area)
    net.connect(f"src_{name}.port", f"orf_{name}.a")
    net.connect(f"orf_{name}.b", port)


def damped(net, flange, m=0.5, d=200.0, rotational=False):
    """A mass (inertia) on ``flange`` with a damper to ground, so the actuator settles."""
    if rotational:
        net.add("J", "mechanical.Inertia", J=1e-4)
        net.add("dmp", "mechanical.RotationalDamper", d=d)
        net.add("gnd", "mechanical.RotationalFixed")
        net.connect(flange, "J.flange", "dmp.a")
    else:
        net.add("M", "mechanical.Mass", m=m)
        net.add("dmp", "mechanical.Damper", d=d)
        net.add("gnd", "mechanical.Fixed")
        net.connect(flange, "M.flange", "dmp.a")
    net.connect("dmp.b", "gnd.flange")


def steady(net, t_end=2.0):
    return sepp_net.compile(net).simulate(t_end=t_end, output_step=1e-2, rtol=1e-8)


@pytest.mark.parametrize("kind", ["push", "pull"])
def test_single_acting_cylinder_spring_balance(kind):
    """D 32 mm (pull: d 12 mm annulus), F0 20 N, k 2000 N/m, 2 bar abs: push x =
    ((p − p_atm) A − F0)/k = 29.68 mm; pull L − x = ((p − p_atm) A_ann − F0)/k."""
    net = sepp_net.Netlist(name="sac")
    x0 = 0.0 if kind == "push" else 0.05
    net.add("cyl", "pneumatic.SingleActingCylinder", kind=kind, bore="32 mm",
            rod_diameter="12 mm", stroke="50 mm", k_spring=2000, F_spring0=20)
    fed(net, "cyl.A", "2 bar")
    damped(net, "cyl.rod")
    net.components["M"].values["x0"] = x0
    res = steady(net)
    D, d = 0.032, 0.012
    area = math.pi * D ** 2 / 4 if kind == "push" else math.pi * (D ** 2 - d ** 2) / 4
    travel = ((2e5 - ATM) * area - 20.0) / 2000.0
    x = float(res["cyl.x"][-1])
    assert float(res["cyl.A.p"][-1]) == pytest.approx(2e5, rel=1e-6)
    if kind == "push":
        assert travel == pytest.approx(0.02968, abs=1e-5)
        assert x == pytest.approx(travel, rel=1e-5)
    else:
        assert 0.05 - x == pytest.approx(travel, rel=1e-5)
    assert float(res["cyl.F_pressure"][-1] + res["cyl.F_spring"][-1]) == pytest.approx(0, abs=1e-4)


def test_single_acting_cylinder_rests_on_its_stop_under_the_preload():
    """Vented: the preload F0 = 20 N holds the rod on the stop at x = 0: the stop takes
    the spring force F0 + k x, the penetration is ≈ F0/k_stop = 2 µm (within the
    softplus rounding k·x_eps of the shared contact law: 1.6-2.4 µm)."""
    net = sepp_net.Netlist(name="rest")
    net.add("cyl", "pneumatic.SingleActingCylinder", F_spring0=20)
    fed(net, "cyl.A", "1 atm")
    damped(net, "cyl.rod")
    res = steady(net, 0.5)
    assert -2.4e-6 < float(res["cyl.x"][-1]) < -1.6e-6
    x = float(res["cyl.x"][-1])
    assert float(res["cyl.F_stop"][-1]) == pytest.approx(20.0 + 1000.0 * x, rel=1e-6)


def test_rodless_carriage_on_a_spring():
    """D 25 mm, pA 3 bar, pB 1 atm, spring 5000 N/m: x = (pA − pB) π D²/4/k = 19.5 mm."""
    net = sepp_net.Netlist(name="rodless")
    net.add("cyl", "pneumatic.RodlessCylinder", bore="25 mm", stroke="0.2 m")
    net.add("spring", "mechanical.Spring", k=5000)
    fed(net, "cyl.A", "3 bar")
    fed(net, "cyl.B", "1 atm")
    damped(net, "cyl.carriage")
    net.connect("cyl.carriage", "spring.a")
    net.connect("spring.b", "gnd.flange")
    res = steady(net)
    x = (3e5 - ATM) * math.pi * 0.025 ** 2 / 4 / 5000
    assert x == pytest.approx(0.0195, abs=1e-4)
    assert float(res["cyl.x"][-1]) == pytest.approx(x, rel=1e-5)


def test_rotary_vane_on_a_torsion_spring():
    """w 30 mm, R 30 mm, r = R/3 = 10 mm: D_v = w (R² − r²)/2 = 1.2e-5 m³/rad; 4 bar vs 1 atm on a
    5 N·m/rad spring: φ = (pA − pB) D_v/k = 0.7168 rad."""
    net = sepp_net.Netlist(name="rotary")
    net.add("act", "pneumatic.RotaryActuator")
    net.add("spring", "mechanical.RotationalSpring", k=5.0)
    fed(net, "act.A", "4 bar")
    fed(net, "act.B", "1 atm")
    damped(net, "act.shaft", d=0.5, rotational=True)
    net.connect("act.shaft", "spring.a")
    net.connect("spring.b", "gnd.flange")
    res = steady(net)
    phi = (4e5 - ATM) * 0.03 * (0.03 ** 2 - 0.01 ** 2) / 2 / 5.0
    assert phi == pytest.approx(0.7168, abs=1e-4)
    assert float(res["act.phi"][-1]) == pytest.approx(phi, rel=1e-5)


def test_gripper_force_on_a_part_and_its_stroke_limit():
    """D 16 mm at 6 bar, B vented, η 0.9, 2 jaws, ratio 0.5: each jaw presses the part
    (a stop at 3 mm) with η (p − p_atm) A_A/(2 × 0.5) = 90.2 N; without a part the jaw
    stops at its 5 mm stroke."""
    def gripper(part):
        net = sepp_net.Netlist(name="grip")
        net.add("g", "pneumatic.Gripper")
        fed(net, "g.A", "6 bar")
        fed(net, "g.B", "1 atm")
        damped(net, "g.jaw", m=0.02, d=50.0)
        if part:
            net.add("part", "mechanical.EndStop", x_min=-1.0, x_max=0.003)
            net.connect("g.jaw", "part.flange")
        return steady(net, 1.0)
    F = 0.9 * (6e5 - ATM) * math.pi * 0.016 ** 2 / 4 / (2 * 0.5)
    assert F == pytest.approx(90.2, abs=0.1)
    res = gripper(True)
    assert float(res["g.F_grip"][-1]) == pytest.approx(F, rel=1e-5)
    assert float(res["part.F"][-1]) == pytest.approx(-F, rel=1e-4)
    assert float(res["g.x"][-1]) == pytest.approx(0.003, abs=1e-5)
    res = gripper(False)
    assert float(res["g.x"][-1]) == pytest.approx(0.005 + F / 1e7, rel=1e-3)
