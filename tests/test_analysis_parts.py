"""Small components and netlists with closed-form answers, shared by the analysis tests.

Written here, as a user writes their own, so that the analyses are tested without the
library. The other test_analysis_* files import this module; YAML netlists in the CLI
tests import this file with ``imports:``.
"""
import math
from pathlib import Path

import casadi as ca
import numpy as np

import sepp_net
from sepp_net import Component, Input, Output, Param, Port, State, Var
from sepp_net.components.pneumatic.accounts import Exhaust, Stored, Supply
from sepp_net.excitation import Harmonic, StepTime
from sepp_net.netlist import Loc

HERE = Path(__file__).resolve()
R_AIR, T_AIR = 287.05, 293.15


class AMass(Component, type_name="atest.Mass"):
    flange = Port("translational", storage=True)
    m = Param("kg", default=1.0, min=0, min_open=True)
    x0 = Param("m", default=0.0)
    x = State("m", start="x0", nominal=0.1)
    v = State("m/s", nominal=0.1)

    def equations(self):
        self.eq(self.flange.x, self.x)
        self.eq(self.flange.v, self.v)
        self.der(self.x, self.v)
        self.der(self.v, self.flange.f / self.m)


class ASpringDamper(Component, type_name="atest.SpringDamper"):
    """f = k x + d v (to ground)."""
    flange = Port("translational")
    k = Param("N/m", default=100.0)
    d = Param("N*s/m", default=2.0)

    def equations(self):
        self.eq(self.flange.f, self.k * self.flange.x + self.d * self.flange.v)


class AImplicitSpring(Component, type_name="atest.ImplicitSpring"):
    """A hardening spring given implicitly: g + c g³ = k x, f = g (g is torn: z)."""
    flange = Port("translational")
    k = Param("N/m", default=100.0)
    c = Param("1/N^2", default=1e-3)
    g = Var("N", nominal=10.0, start=0.0)

    def equations(self):
        self.eq(self.g + self.c * self.g ** 3, self.k * self.flange.x)
        self.eq(self.flange.f, self.g)


class ADamper(Component, type_name="atest.Damper"):
    flange = Port("translational")
    d = Param("N*s/m", default=2.0)

    def equations(self):
        self.eq(self.flange.f, self.d * self.flange.v)


class AFriction(Component, type_name="atest.Friction"):
    """Regularised Coulomb friction to ground: f = Fc tanh(v / vs)."""
    flange = Port("translational")
    Fc = Param("N", default=1.0)
    vs = Param("m/s", default=1e-4)

    def equations(self):
        self.eq(self.flange.f, self.Fc * ca.tanh(self.flange.v / self.vs))


class AForce(Component, type_name="atest.Force"):
    """Pushes its node in +x with F + u."""
    flange = Port("translational")
    F = Param("N", default=0.0)
    u = Input("N", default=0.0)

    def equations(self):
        self.eq(self.flange.f, -(self.F + self.u))


class AStep(Component, type_name="atest.Step"):
    height = Param("1", default=1.0)
    offset = Param("1", default=0.0)
    t_step = Param("s", default=0.0)
    y = Output("1")
    step = StepTime("t_step")

    def equations(self):
        self.eq(self.y, self.offset + ca.if_else(self.time >= self.t_step, self.height, 0.0))

    def breakpoints(self, t_end):
        return [self.t_step] if 0 < self.t_step < t_end else []


class ASine(Component, type_name="atest.Sine"):
    """y = offset + amplitude sin(2π freq (t − t_start) + phase) for t ≥ t_start."""
    amplitude = Param("1", default=1.0)
    freq = Param("Hz", default=1.0, min=0)
    phase = Param("rad", default=0.0)
    offset = Param("1", default=0.0)
    t_start = Param("s", default=0.0)
    y = Output("1")
    wave = Harmonic(offset="offset", amplitude="amplitude", freq="freq", start="t_start")

    def equations(self):
        t = self.time - self.t_start
        wave = self.amplitude * ca.sin(2 * math.pi * self.freq * t + self.phase)
        self.eq(self.y, self.offset + ca.if_else(t >= 0, wave, 0.0))

    def breakpoints(self, t_end):
        return [self.t_start] if 0 < self.t_start < t_end else []


class ALag(Component, type_name="atest.Lag"):
    """First-order lag tau y' = k u − y."""
    u = Input("1")
    y = Output("1")
    k = Param("1", default=1.0)
    tau = Param("s", default=0.5)
    s = State("1", nominal=1.0)

    def equations(self):
        self.der(self.s, (self.k * self.u - self.s) / self.tau)
        self.eq(self.y, self.s)


class APressureSource(Component, type_name="atest.PressureSource"):
    port = Port("pneumatic", storage=True)
    p = Param("Pa", default=6e5)
    drawn = Supply("port", gas_constant=R_AIR)

    def equations(self):
        self.eq(self.port.p, self.p)
        self.eq(self.port.T, T_AIR)


class AResistor(Component, type_name="atest.Resistor"):
    """Linear pneumatic resistance m_flow = G (p_a − p_b), upwind enthalpy."""
    a = Port("pneumatic")
    b = Port("pneumatic")
    G = Param("kg/(s*Pa)", default=1e-8)

    def equations(self):
        m = self.G * (self.a.p - self.b.p)
        self.eq(self.a.m_flow, m)
        self.eq(self.b.m_flow, -m)
        H = 1005.0 * self.a.T * m + 1e-3 * (self.a.T - self.b.T)
        self.eq(self.a.H_flow, H)
        self.eq(self.b.H_flow, -H)


class ATank(Component, type_name="atest.Tank"):
    """Isothermal tank: p' = R T Σṁ / V; Var m = p V / (R T) [kg]."""
    a = Port("pneumatic", storage=True)
    V = Param("m^3", default=1e-3)
    p0 = Param("Pa", default=1e5)
    p = State("Pa", start="p0", nominal=1e5)
    m = Var("kg", nominal=1e-3)
    stored = Stored("m")

    def equations(self):
        self.der(self.p, R_AIR * T_AIR * self.a.m_flow / self.V)
        self.eq(self.a.p, self.p)
        self.eq(self.a.T, T_AIR)
        self.eq(self.m, self.p * self.V / (R_AIR * T_AIR))


class AVent(Component, type_name="atest.Vent"):
    """Leak from its node to a fixed ambient pressure: m_flow = G (p − p_amb)."""
    a = Port("pneumatic")
    G = Param("kg/(s*Pa)", default=1e-9)
    p_amb = Param("Pa", default=1e5)
    exhausted = Exhaust("a")

    def equations(self):
        m = self.G * (self.a.p - self.p_amb)
        self.eq(self.a.m_flow, m)
        self.eq(self.a.H_flow, 1005.0 * self.a.T * m)


# -- netlists -----------------------------------------------------------------------------
def _out(net, alias, target):
    net.outputs[alias] = (target, Loc())


def msd(m=1.0, k=100.0, d=2.0, step=True, t_step=0.1):
    """Mass–spring–damper pushed by F0 (netlist parameter) from a step at t_step.

    x(s)/F(s) = 1 / (m s² + d s + k)."""
    net = sepp_net.Netlist("msd")
    net.parameter("F0", 1.0)
    net.add("mass", "atest.Mass", m=m)
    net.add("sd", "atest.SpringDamper", k=k, d=d)
    net.add("force", "atest.Force", F=0.0 if step else "$F0")
    net.connect("mass.flange", "sd.flange", "force.flange")
    if step:
        net.add("st", "atest.Step", height="$F0", t_step=t_step)
        net.connect("st.y", "force.u")
    _out(net, "x", "mass.x")
    _out(net, "v", "mass.v")
    net.simulation.update(t_end=5.0, output_step=1e-3, rtol=1e-8, atol=1e-9)
    return net


def msd_sine(m=1.0, k=100.0, d=2.0):
    """The mass–spring–damper driven by a sine source whose offset is $F_off."""
    net = sepp_net.Netlist("msd_sine")
    net.parameter("F_off", 5.0)
    net.parameter("F_amp", 1.0)
    net.add("mass", "atest.Mass", m=m)
    net.add("sd", "atest.SpringDamper", k=k, d=d)
    net.add("force", "atest.Force")
    net.add("src", "atest.Sine", offset="$F_off", amplitude="$F_amp", freq=1.0)
    net.connect("mass.flange", "sd.flange", "force.flange")
    net.connect("src.y", "force.u")
    _out(net, "x", "mass.x")
    _out(net, "F", "src.y")
    net.simulation.update(t_end=5.0, output_step=1e-3, rtol=1e-8, atol=1e-9)
    return net


def implicit_spring(m=1.0, k=100.0, c=1e-3, d=2.0):
    net = sepp_net.Netlist("implicit")
    net.parameter("F0", 10.0)
    net.add("mass", "atest.Mass", m=m)
    net.add("spring", "atest.ImplicitSpring", k=k, c=c)
    net.add("damper", "atest.Damper", d=d)
    net.add("force", "atest.Force", F="$F0")
    net.connect("mass.flange", "spring.flange", "damper.flange", "force.flange")
    _out(net, "x", "mass.x")
    return net


def tank(V=1e-3, G=1e-8, p_src=6e5, p0=1e5, vent=False):
    """Source – linear resistor – isothermal tank (– optional vent): an RC circuit with
    τ = V / (R T G) (with a vent: V / (R T (G + G_vent)))."""
    net = sepp_net.Netlist("tank")
    net.add("supply", "atest.PressureSource", p=p_src)
    net.add("r", "atest.Resistor", G=G)
    net.add("tank", "atest.Tank", V=V, p0=p0)
    net.connect("supply.port", "r.a")
    if vent:
        net.add("vent", "atest.Vent", G=vent)
        net.connect("r.b", "tank.a", "vent.a")
    else:
        net.connect("r.b", "tank.a")
    _out(net, "p", "tank.p")
    net.simulation.update(t_end=2.0, output_step=1e-3, rtol=1e-8, atol=1e-9)
    return net


def lag_step(tau=0.5, k=2.0, height=1.0, t_step=0.2):
    """A step into a first-order lag k/(tau s + 1)."""
    net = sepp_net.Netlist("lag")
    net.parameter("h", height)
    net.add("st", "atest.Step", height="$h", t_step=t_step)
    net.add("lag", "atest.Lag", tau=tau, k=k)
    net.connect("st.y", "lag.u")
    _out(net, "y", "lag.y")
    net.simulation.update(t_end=4.0, output_step=1e-3, rtol=1e-9, atol=1e-10)
    return net


MSD_YAML = """\
name: msd_yaml
imports: [{parts}]
parameters: {{F0: 1.0, t_step: 0.1}}
components:
  mass:  {{type: atest.Mass, m: 1 kg}}
  sd:    {{type: atest.SpringDamper, k: 100 N/m, d: 4 N*s/m}}
  force: {{type: atest.Force}}
  shaker: {{type: atest.Force}}
  st:    {{type: atest.Step, height: $F0, t_step: $t_step}}
  src:   {{type: atest.Sine, offset: 0, amplitude: 0, freq: 1 Hz}}
connections:
  - [mass.flange, sd.flange, force.flange, shaker.flange]
  - [st.y, force.u]
  - [src.y, shaker.u]
outputs: {{x: mass.x, v: mass.v}}
simulation: {{t_end: 4 s, output_step: 1 ms, rtol: 1e-8, atol: 1e-9}}
"""

TANK_YAML = """\
name: tank_yaml
imports: [{parts}]
components:
  supply: {{type: atest.PressureSource, p: 6 bar}}
  r:      {{type: atest.Resistor, G: 1e-8}}
  tank:   {{type: atest.Tank, V: 1 L, p0: 1 bar}}
  vent:   {{type: atest.Vent, G: 1e-9}}
connections:
  - [supply.port, r.a]
  - [r.b, tank.a, vent.a]
outputs: {{p: tank.p}}
simulation: {{t_end: 1 s, output_step: 1 ms, rtol: 1e-8, atol: 1e-9}}
"""


def write_yaml(tmp_path, text, name="net.yaml"):
    path = Path(tmp_path) / name
    path.write_text(text.format(parts=HERE))
    return path


# -- the parts themselves -------------------------------------------------------------------
def test_msd_free_response_matches_the_closed_form():
    model = sepp_net.compile(msd(step=True, t_step=0.0))
    res = model.simulate(t_end=2.0, params={"F0": 100.0})
    zw, wd = 1.0, math.sqrt(100 - 1.0)
    t = res.time
    ana = 1.0 - np.exp(-zw * t) * (np.cos(wd * t) + zw / wd * np.sin(wd * t))
    assert np.max(np.abs(res["x"] - ana)) < 1e-6


def test_implicit_spring_has_an_algebraic_variable():
    model = sepp_net.compile(implicit_spring())
    assert model.nz >= 1


# A YAML netlist's ``imports:`` runs this file again under another module name, which
# re-registers the types with classes that a spawned process cannot import by name; keep
# the registry on this module's classes when it is imported as a test module too.
def _keep_registry_on_canonical_classes():
    import sys
    from sepp_net.component import REGISTRY
    canon = sys.modules.get("test_analysis_parts")
    if canon is None or __name__ == "test_analysis_parts":
        return
    for obj in list(vars(canon).values()):
        if isinstance(obj, type) and issubclass(obj, Component) and obj.type_name:
            REGISTRY[obj.type_name] = obj


_keep_registry_on_canonical_classes()
