"""Composite components: Parts declared and connected in Python, flattened by the compiler.

Closed forms: a mass m on a spring-damper (k, d) released from x0 moves as
x(t) = x0 e^{-ζω t} (cos ω_d t + ζω/ω_d sin ω_d t), ζω = d / 2m, ω_d = sqrt(k/m - (ζω)²);
pushed by a constant force F it settles at x = F / k.
"""
import math

import numpy as np
import pytest

import sepp_net
import test_analysis_parts  # noqa: F401  (registers atest.Mass, atest.SpringDamper, ...)
from sepp_net import Component, NetlistError, Output, Param, Part, Port


class Oscillator(Component, type_name="comptest.Oscillator"):
    """A mass on a spring-damper to ground; its flange is the mass's."""
    flange = Port("translational", doc="the moving mass")
    m = Param("kg", default=1.0)
    k = Param("N/m", default=100.0)
    x0 = Param("m", default=0.0)
    pos = Output("m", doc="position of the mass")
    mass = Part("atest.Mass", m="m", x0="x0")
    spring = Part("atest.SpringDamper", k="k", d="1 N*s/m")
    connections = (("flange", "mass.flange", "spring.flange"),)

    def equations(self):
        self.eq(self.pos, self.mass.x)          # a part's variables, by attribute


class Twin(Component, type_name="comptest.Twin"):
    """An oscillator and a second spring on one flange (a composite of a composite):
    stiffness 2 k."""
    flange = Port("translational")
    k = Param("N/m", default=100.0)
    osc = Part(Oscillator, k="k", m=0.5)
    extra = Part("atest.SpringDamper", k="k", d=0.0)
    connections = (("flange", "osc.flange"), ("flange", "extra.flange"))


def free_oscillator(**values):
    net = sepp_net.Netlist("free")
    net.add("osc", "comptest.Oscillator", x0=0.1, **values)
    return net


def test_free_response_of_a_composite_matches_the_closed_form():
    model = sepp_net.compile(free_oscillator())
    res = model.simulate(t_end=2.0, output_step=0.01, rtol=1e-9, atol=1e-10)
    zw, wd = 0.5, math.sqrt(100 - 0.25)
    t = res.time
    ana = 0.1 * np.exp(-zw * t) * (np.cos(wd * t) + zw / wd * np.sin(wd * t))
    assert np.max(np.abs(res["osc.mass.x"] - ana)) < 1e-6
    assert np.max(np.abs(res["osc.pos"] - ana)) < 1e-6
    assert "osc.spring.flange.f" in model.names


def test_parts_take_the_parents_parameters_in_every_run():
    model = sepp_net.compile(free_oscillator())
    assert model.parameters["osc.spring.k"] == 100.0
    p = model.param_vector(params={"osc.k": 400.0})
    assert p[model.param_names.index("osc.spring.k")] == 400.0
    _, dp = model.parameter_sensitivity("osc.k")
    assert dp[model.param_names.index("osc.spring.k")] == 1.0
    # the part's own parameter can still be set on its own
    p = model.param_vector(params={"osc.spring.k": 9.0})
    assert p[model.param_names.index("osc.spring.k")] == 9.0
    assert p[model.param_names.index("osc.k")] == 100.0


def test_composite_ports_connect_like_any_port():
    """A force F = 10 N on a composite of stiffness 2 k = 200 N/m: x -> F / 2k = 0.05 m."""
    net = sepp_net.Netlist("pushed")
    net.add("tw", "comptest.Twin", k="100 N/m")
    net.add("push", "atest.Force", F=10.0)
    net.connect("tw.flange", "push.flange")
    res = sepp_net.compile(net).simulate(t_end=30.0, output_step=0.1)
    assert res["tw.osc.mass.x"][-1] == pytest.approx(0.05, rel=1e-4)
    assert res["tw.osc.pos"][-1] == pytest.approx(0.05, rel=1e-4)


def test_composite_in_yaml(tmp_path):
    path = tmp_path / "net.yaml"
    path.write_text(f"imports: [{__file__}]\n"
                    "parameters: {k_s: 400 N/m}\n"
                    "components:\n"
                    "  osc: {type: comptest.Oscillator, k: $k_s, x0: 1 cm}\n"
                    "  push: {type: atest.Force, F: 4 N}\n"
                    "connections:\n"
                    "  - [osc.flange, push.flange]\n"
                    "outputs: {x: osc.pos}\n")
    res = sepp_net.compile(sepp_net.load(path)).simulate(t_end=20.0, output_step=0.1)
    assert res["x"][0] == pytest.approx(0.01)
    assert res["x"][-1] == pytest.approx(4 / 400, rel=1e-4)


def test_describe_lists_the_parts():
    parts = Oscillator.describe()["parts"]
    assert parts == {"mass": {"type": "atest.Mass", "doc": ""},
                     "spring": {"type": "atest.SpringDamper", "doc": ""}}


def test_a_bad_connection_inside_a_composite_is_a_netlist_error():
    class Broken(Component, type_name="comptest.Broken"):
        flange = Port("translational")
        mass = Part("atest.Mass")
        connections = (("flange", "mass.flang"),)
    try:
        with pytest.raises(NetlistError, match="has no port 'flang'"):
            sepp_net.Netlist("b").add("b", "comptest.Broken")
    finally:
        from sepp_net.component import REGISTRY
        REGISTRY.pop("comptest.Broken")


def test_a_composite_needs_parts_or_equations():
    with pytest.raises(TypeError, match="equations"):
        class Empty(Component, type_name="comptest.Empty"):
            flange = Port("translational")



def test_the_generated_reference_lists_parts(monkeypatch):
    from sepp_net import docgen        # (the YAML test re-imports this file: look it up)
    monkeypatch.setattr(sepp_net.lookup("comptest.Oscillator"), "__module__",
                        "sepp_net.components.comptest")
    text = docgen.component_reference()
    assert "### `comptest.Oscillator`" in text
    assert "Parts: `mass` (atest.Mass), `spring` (atest.SpringDamper)." in text


def test_the_documented_library_composite(tmp_path):
    """docs/examples/oscillator_parts.py: m = 2 kg, k = 200 N/m: x = 0.1 cos(10 t)."""
    from pathlib import Path
    example = Path(__file__).resolve().parent.parent / "docs" / "examples" / "oscillator_parts.py"
    path = tmp_path / "osc.yaml"
    path.write_text(f"imports: [{example}]\ncomponents:\n  osc: {{type: custom.Oscillator}}\n")
    res = sepp_net.compile(sepp_net.load(path)).simulate(t_end=1.0, output_step=0.01,
                                                         rtol=1e-10, atol=1e-12)
    assert np.max(np.abs(res["osc.mass.x"] - 0.1 * np.cos(10 * res.time))) < 1e-6
    assert res["osc.spring.F"][0] == pytest.approx(200 * 0.1)
