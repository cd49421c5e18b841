"""The compiler on small networks with closed-form answers, and its structural checks.

The components here (and the mass and spring-damper of test_analysis_parts) are written
in the tests, as a user would write their own, so the core is tested without the library.
"""
import math

import numpy as np
import pytest

import sepp_net
import test_analysis_parts  # noqa: F401  (registers atest.Mass, atest.SpringDamper)
from sepp_net import Component, Input, Output, Param, Port, State, NetlistError


class TSource(Component, type_name="ctest.Source"):
    """Ideal 'pressure' source for a linear resistive network (storage: sets p)."""
    port = Port("pneumatic", storage=True)
    p = Param("Pa", default=2e5)

    def equations(self):
        self.eq(self.port.p, self.p)
        self.eq(self.port.T, 293.15)


class TResistor(Component, type_name="ctest.Resistor"):
    """Linear resistance: m_flow = G (p_a - p_b); a cubic term makes the node implicit."""
    a = Port("pneumatic")
    b = Port("pneumatic")
    G = Param("kg/(s*Pa)", default=1e-8)
    c3 = Param("1", default=0.0)

    def equations(self):
        dp = self.a.p - self.b.p
        m = self.G * (dp + self.c3 * dp ** 3 / 1e10)
        self.eq(self.a.m_flow, m)
        self.eq(self.b.m_flow, -m)
        # upwind for m > 0, plus a small conduction term so T stays defined at zero flow
        H = 1000 * self.a.T * m + 1e-3 * (self.a.T - self.b.T)
        self.eq(self.a.H_flow, H)
        self.eq(self.b.H_flow, -H)


class TConst(Component, type_name="ctest.Const"):
    y = Output("1")
    k = Param("1", default=1.0)

    def equations(self):
        self.eq(self.y, self.k)


class TGain(Component, type_name="ctest.Gain"):
    u = Input("1")
    y = Output("1")
    k = Param("1", default=2.0)

    def equations(self):
        self.eq(self.y, self.k * self.u)


def msd():
    net = sepp_net.Netlist("msd")
    net.add("mass", "atest.Mass", m=1.0, x0=0.1)
    net.add("sd", "atest.SpringDamper", k="100 N/m", d=1.0)
    net.connect("mass.flange", "sd.flange")
    return net


def test_mass_spring_damper_matches_analytic_response():
    model = sepp_net.compile(msd())
    res = model.simulate(t_end=2.0, output_step=0.01, rtol=1e-9, atol=1e-10)
    zeta_w, wd = 0.5, math.sqrt(100 - 0.25)
    ana = 0.1 * np.exp(-zeta_w * res.time) * (np.cos(wd * res.time)
                                             + zeta_w / wd * np.sin(wd * res.time))
    assert np.max(np.abs(res["mass.x"] - ana)) < 1e-6
    # the spring force is recorded and equals k x + d v
    assert res["sd.flange.f"][0] == pytest.approx(10.0)
    assert model.dae.counts["algebraic variables"] == 0      # aliases all eliminated


def test_parameters_change_without_recompiling():
    model = sepp_net.compile(msd())
    fun = model.dae_function
    r1 = model.simulate(t_end=1.0, params={"mass.m": 4.0, "sd.k": 400.0, "sd.d": 4.0})
    r0 = model.simulate(t_end=1.0)
    assert model.dae_function is fun
    np.testing.assert_allclose(r1["mass.x"], r0["mass.x"], atol=1e-5)   # same w_n, zeta
    assert model.parameters["mass.m"] == 1.0


def test_algebraic_node_is_torn_and_solved():
    """Source - R1 - node - R2 - source with a nonlinear law: node pressure by Newton."""
    net = sepp_net.Netlist("divider")
    net.add("hi", "ctest.Source", p=3e5)
    net.add("lo", "ctest.Source", p=1e5)
    net.add("r1", "ctest.Resistor", G=1e-8, c3=1.0)
    net.add("r2", "ctest.Resistor", G=3e-8, c3=1.0)
    net.add("mass", "atest.Mass")        # a state, so the integrator has something to do
    net.add("sd", "atest.SpringDamper")
    net.connect("mass.flange", "sd.flange")
    net.connect("hi.port", "r1.a")
    net.connect("r1.b", "r2.a")
    net.connect("r2.b", "lo.port")
    model = sepp_net.compile(net)
    assert model.dae.counts["algebraic variables"] >= 1
    res = model.simulate(t_end=0.1)
    pn = res["r1.b.p"][-1]
    f = lambda dp: dp + dp ** 3 / 1e10          # noqa: E731
    assert 1e-8 * f(3e5 - pn) == pytest.approx(3e-8 * f(pn - 1e5), rel=1e-8)
    assert res["r1.b.T"][-1] == pytest.approx(293.15, rel=1e-9)   # energy balance of the node


def test_signal_chain_and_netlist_parameters():
    net = sepp_net.Netlist("sig")
    net.parameter("k", 3.0)
    net.add("c", "ctest.Const", k="$k * 2")
    net.add("g", "ctest.Gain", k=0.5)
    net.add("mass", "atest.Mass")
    net.add("sd", "atest.SpringDamper")
    net.connect("mass.flange", "sd.flange")
    net.connect("c.y", "g.u")
    model = sepp_net.compile(net)
    assert model.simulate(t_end=0.01)["g.y"][-1] == pytest.approx(3.0)
    assert model.simulate(t_end=0.01, params={"k": 5})["g.y"][-1] == pytest.approx(5.0)
    assert model.parameters["k"] == 3.0 and model.parameters["c.k"] == 6.0


def test_two_storages_in_one_node_are_named():
    net = sepp_net.Netlist("bad")
    net.add("m1", "atest.Mass")
    net.add("m2", "atest.Mass")
    net.connect("m1.flange", "m2.flange")
    with pytest.raises(NetlistError) as err:
        sepp_net.compile(net)
    text = str(err.value)
    assert "m1.flange" in text and "m2.flange" in text and "Spring" in text


def test_structurally_singular_system_names_the_variables():
    net = sepp_net.Netlist("singular")
    net.add("r1", "ctest.Resistor")      # a resistor between two open ports: p undetermined
    net.add("mass", "atest.Mass")
    net.add("sd", "atest.SpringDamper")
    net.connect("mass.flange", "sd.flange")
    with pytest.raises(NetlistError, match="required port 'r1.a'"):
        sepp_net.compile(net)


def test_signal_input_driven_by_two_outputs():
    net = sepp_net.Netlist("two")
    net.add("c1", "ctest.Const")
    net.add("c2", "ctest.Const")
    net.add("g", "ctest.Gain")
    net.connect("c1.y", "g.u", "c2.y")
    with pytest.raises(NetlistError, match="driven by 2 outputs"):
        sepp_net.compile(net)


def test_signal_input_driven_by_nothing():
    net = sepp_net.Netlist("none")
    net.add("g", "ctest.Gain")
    with pytest.raises(NetlistError, match="driven by no output"):
        sepp_net.compile(net)


def test_parameter_bounds_checked_on_override():
    model = sepp_net.compile(msd())
    with pytest.raises(NetlistError, match="lower bound"):
        model.simulate(t_end=0.1, params={"mass.m": -1.0})
    with pytest.raises(NetlistError, match="did you mean 'mass.m'"):
        model.simulate(t_end=0.1, params={"mass.mm": 1.0})


def test_result_csv_round_trip(tmp_path):
    model = sepp_net.compile(msd())
    res = model.simulate(t_end=0.1, output_step=0.01)
    path = tmp_path / "out.csv"
    res.to_csv(path)
    back = sepp_net.Result.from_csv(path)
    assert list(back.names) == res.recorded
    np.testing.assert_allclose(back["mass.x"], res["mass.x"], rtol=1e-9)


def test_model_without_states_runs():
    net = sepp_net.Netlist("gains")
    net.add("c", "ctest.Const", k=2.0)
    net.add("g", "ctest.Gain", k=1.5)
    net.connect("c.y", "g.u")
    res = sepp_net.compile(net).simulate(t_end=0.1, output_step=0.05)
    np.testing.assert_allclose(res["g.y"], 3.0)


def test_output_grid_may_start_after_zero():
    model = sepp_net.compile(msd())
    full = model.simulate(t_end=1.0, output_step=0.25, rtol=1e-9, atol=1e-10)
    late = model.simulate(t_grid=[0.5, 0.75, 1.0], rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(late["mass.x"], full["mass.x"][2:], atol=1e-8)


class TLag(Component, type_name="ctest.Lag"):
    """First or second order lag; in order 1 the velocity state is dropped."""
    u = Input("1", default=1.0)
    order = Param(default=2, structural=True, choices=(1, 2))
    x = State("1", nominal=1.0)
    w = State("1/s", nominal=1.0)

    def equations(self):
        if self.order == 2:
            self.der(self.x, self.w)
            self.der(self.w, 100 * (self.u - self.x) - 20 * self.w)
        else:
            self.der(self.x, (self.u - self.x) / 0.1)
            self.drop(self.w, 0.0)


def test_dropped_state_becomes_a_variable():
    net = sepp_net.Netlist("lag")
    net.add("lag", "ctest.Lag", order=1)
    model = sepp_net.compile(net)
    assert [s.name for s in model.dae.states] == ["lag.x"]
    res = model.simulate(t_end=0.1, output_step=0.1, rtol=1e-9, atol=1e-10)
    assert res["lag.x"][-1] == pytest.approx(1 - math.exp(-1), rel=1e-6)
    assert res["lag.w"][-1] == 0.0


def test_algebraic_node_where_plain_newton_diverges():
    """A linear divider started at p = 1e5, T = 300: Newton diverges on the node's
    bilinear energy balance; the line-search fallback finds p = (G1 p1 + G2 p2)/(G1 + G2)."""
    net = sepp_net.Netlist("linear_divider")
    net.add("hi", "atest.PressureSource", p=3e5)
    net.add("lo", "atest.PressureSource", p=1e5)
    net.add("r1", "atest.Resistor", G=1e-8)
    net.add("r2", "atest.Resistor", G=1e-8)
    net.connect("hi.port", "r1.a")
    net.connect("r1.b", "r2.a")
    net.connect("r2.b", "lo.port")
    res = sepp_net.compile(net).simulate(t_end=0.01, output_step=0.01)
    assert res["r1.b.p"][-1] == pytest.approx(2e5, rel=1e-9)
    assert res["r1.b.T"][-1] == pytest.approx(293.15, rel=1e-9)
