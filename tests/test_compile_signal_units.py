"""Signal units end to end (issue 14): values keep their unit, generic blocks declare unit
rules, the compiler infers every signal's unit over the connection sets and reports a
contradiction at the connection's line; results, CSV headers and `components` show it.

The reference is dimensional analysis by hand: a gain's y has unit(k)·unit(u), a sum's
terms one unit, a PID's y unit(kp)·unit(u) and its ki unit(y)/(unit(u)·s).
"""
import re
from pathlib import Path

import pytest

import sepp_net
from sepp_net import Component, Input, Output, Param, cli
from sepp_net.errors import NetlistError
from sepp_net.unit_rules import parse, show
from sepp_net.units import named_unit_of, unit

ROOT = Path(__file__).resolve().parents[1]


def _position_into(block: str, **values) -> sepp_net.Netlist:
    """A mass's position (m, from a PositionSensor) into ``blk`` of type ``block``."""
    net = sepp_net.Netlist("units")
    net.add("mass", "mechanical.Mass", m="1 kg")
    net.add("sensor", "mechanical.PositionSensor")
    net.add("blk", block, **values)
    net.connect("mass.flange", "sensor.flange")
    net.connect("sensor.x", "blk.u")
    return net


def test_a_gain_of_25_V_per_m_turns_metres_into_volts():
    """y = k·u: [V/m]·[m] = [V] for k written '25 V/m' and for k = $kt of a netlist
    parameter '25 V/m'; the gain itself shows as V/m (compound named units)."""
    model = sepp_net.compile(_position_into("signal.Gain", k="25 V/m"))
    assert model.unit("blk.u") == "m" and model.unit("blk.y") == "V"
    assert model.unit("blk.k") == "V/m"
    net = sepp_net.Netlist("units")
    net.parameter("kt", "25 V/m")
    net.add("mass", "mechanical.Mass", m="1 kg")
    net.add("sensor", "mechanical.PositionSensor")
    net.add("blk", "signal.Gain", k="$kt")
    net.connect("mass.flange", "sensor.flange")
    net.connect("sensor.x", "blk.u")
    assert sepp_net.compile(net).unit("blk.y") == "V"


def test_a_bare_gain_is_a_pure_number_and_agrees_with_its_input():
    """k: 5 is dimensionless, so y = 5·u keeps u's unit (m) and may feed an m input; the
    bare gain's own unit is 1."""
    model = sepp_net.compile(_position_into("signal.Gain", k=5))
    assert model.unit("blk.k") == "1" and model.unit("blk.y") == "m"
    res = model.simulate(t_end=0.01)
    assert res.unit("blk.y") == "m"


SUM_OF_V_AND_M = """\
name: mixed
components:
  mass:   {type: mechanical.Mass, m: 1 kg}
  sensor: {type: mechanical.PositionSensor}
  ref:    {type: signal.Step, height: 10 V}
  sum:    {type: signal.Sum, k1: 1, k2: -1}
connections:
  - [mass.flange, sensor.flange]
  - [ref.y, sum.u1]
  - [sensor.x, sum.u2]
"""


def test_a_sum_of_volts_and_metres_is_exit_2_at_the_connection(tmp_path, capsys):
    """Sum: y = k1·u1 and u2 = y/k2 with pure-number gains, so u1 and u2 must be of one
    unit, but u1 is fed V (line 8) and u2 m (line 9): exit 2 with FILE:LINE of one of
    those connections, the block and the rule that fails."""
    path = tmp_path / "mixed.yaml"
    path.write_text(SUM_OF_V_AND_M)
    assert cli.main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert re.search(r"mixed\.yaml:[89]: sum: signal units do not match: "
                     r"(y = k1\*u1|u2 = y/k2) gives \[(V|m)\]", err), err
    assert "[m]" in err and "[V]" in err and "Traceback" not in err


def test_a_conflict_is_collected_with_the_other_problems(tmp_path):
    """A units conflict and a second mistake (two outputs on one node) come in one
    NetlistError, each with its line."""
    text = SUM_OF_V_AND_M.replace("  sum:", "  c2:     {type: signal.Constant}\n  sum:")
    path = tmp_path / "two.yaml"
    path.write_text(text + "  - [c2.y, sum.u1]\n")
    with pytest.raises(NetlistError) as exc:
        sepp_net.compile(sepp_net.load(path))
    found = {(p.line, p.message.split(":")[0]) for p in exc.value.problems}
    assert {line for line, msg in found if msg == "signal units do not match"} <= {8, 9, 12}
    assert any(msg.startswith("signal node driven by 2 outputs") for _, msg in found)


def test_pid_output_is_kp_times_its_input_and_ki_is_checked():
    """y = kp·u: kp 250 V/m on an error in m gives y [V]; the integral part I is in y's
    unit; ki must be y/(u·s) = V/(m·s): '2 V/(m*s)' passes, '2 V' is an error at ki's
    parameter (its line)."""
    model = sepp_net.compile(_position_into("signal.PID", kp="250 V/m", ki="2 V/(m*s)",
                                            y_min="-10 V", y_max="10 V"))
    assert model.unit("blk.y") == "V" and model.unit("blk.I") == "V"
    assert model.unit("blk.ki") == named_unit_of(unit("V/(m*s)").dimensionality)
    with pytest.raises(NetlistError, match=r"ki = y/\(u\*s\) gives"):
        sepp_net.compile(_position_into("signal.PID", kp="250 V/m", ki="2 V"))
    bare = sepp_net.compile(_position_into("signal.PID", kp=5, ki=2))   # bare ki: SI of y/(u s)
    assert bare.unit("blk.y") == "m" and bare.unit("blk.ki") == "Hz"


def test_what_nothing_decides_stays_1_without_error():
    """A constant of the default k feeding a generic block: nothing gives a unit, so
    every signal is '1' and the netlist compiles."""
    net = sepp_net.Netlist("free")
    net.add("c", "signal.Constant")
    net.add("g", "signal.FirstOrder", tau="1 s")
    net.connect("c.y", "g.u")
    model = sepp_net.compile(net)
    assert model.unit("c.y") == model.unit("g.y") == model.unit("g.x") == "1"


def test_an_open_input_takes_the_unit_of_the_parameter_it_defaults_to():
    """Compare with ref open: ref = threshold, and threshold has u's unit: '5 mm' on a
    position passes, '5 V' is an error."""
    ok = sepp_net.compile(_position_into("signal.Compare", threshold="5 mm"))
    assert ok.unit("blk.ref") == "m" and ok.unit("blk.y") == "1"
    with pytest.raises(NetlistError, match="signal units do not match"):
        sepp_net.compile(_position_into("signal.Compare", threshold="5 V"))


def test_closed_loop_csv_headers_carry_volts():
    """closed_loop.yaml: ref (a step of $u_ref = 10 V) and u (the P controller's output,
    kp·u with kp a pure number) are V; the transducer's y = 25 V/m · m is V; the CLI's
    --header-units writes them in the header."""
    model = sepp_net.compile(sepp_net.load(ROOT / "netlists" / "closed_loop.yaml"))
    assert model.unit("transducer.y") == "V" and model.unit("transducer.k") == "V/m"
    res = model.simulate(t_end=0.01)
    header = res.to_csv(units=True).splitlines()[0].split(",")
    assert {"u [V]", "ref [V]", "x [m]", "pA [Pa abs]"} <= set(header)
    assert res.unit("u") == res.unit("ref") == model.unit("u_ref") == "V"


def test_cli_units_header_of_closed_loop(tmp_path, capsys):
    """`simulate closed_loop.yaml --header-units -o out.csv` writes 'ref [V]' and 'u [V]'."""
    out = tmp_path / "o.csv"
    assert cli.main(["simulate", str(ROOT / "netlists" / "closed_loop.yaml"), "-o", str(out),
                     "--header-units", "--t-end", "0.01"]) == 0
    header = out.read_text().splitlines()[0]
    assert "ref [V]" in header and "u [V]" in header


def test_components_shows_the_unit_rule(capsys):
    """`components signal.Gain` shows y as [k·u]; `signal.PID` shows ki as [y/(u·s)]."""
    assert cli.main(["components", "signal.Gain"]) == 0
    out = capsys.readouterr().out
    assert "signal output [k·u]" in out
    assert cli.main(["components", "signal.PID"]) == 0
    assert "[y/(u·s)]" in capsys.readouterr().out
    assert "signal output [k·u]" in (ROOT / "docs" / "components.md").read_text()


class Integrate(Component, type_name="custom.UnitIntegrator"):
    """A user's integrator ``dy/dt = u``: y has the unit of u times seconds."""
    u = Input("*", doc="rate")
    y = Output("*", rule="u*s", doc="integral of u")
    y0 = Param("*", default=0.0, rule="y", doc="start value")

    def equations(self):
        self.eq(self.y, self.y0 + self.u * self.time)     # u constant in this test


def test_a_custom_component_declares_its_rule():
    """A user block with rule 'u*s' on a velocity (m/s) gives y in m; y0 '1 V' would
    contradict it; a rule naming something that is neither a declaration nor a unit is
    a TypeError when the class is made."""
    def net(**values):
        out = sepp_net.Netlist("custom")
        out.add("mass", "mechanical.Mass", m="1 kg")
        out.add("sensor", "mechanical.PositionSensor")
        out.add("int", "custom.UnitIntegrator", **values)
        out.connect("mass.flange", "sensor.flange")
        out.connect("sensor.v", "int.u")
        return out
    assert sepp_net.compile(net()).unit("int.y") == "m"
    assert sepp_net.compile(net(y0="2 mm")).unit("int.y0") == "m"
    with pytest.raises(NetlistError, match="y0 = y gives"):
        sepp_net.compile(net(y0="1 V"))
    with pytest.raises(TypeError, match="neither a declaration"):
        class Bad(Component, type_name="custom.BadRule"):
            u = Input("*")
            y = Output("*", rule="gain*u")

            def equations(self):
                self.eq(self.y, self.u)
    with pytest.raises(TypeError, match="needs the unit"):
        class Bad2(Component, type_name="custom.BadRule2"):
            y = Output("V", rule="u")

            def equations(self):
                pass


def test_rules_parse_to_products():
    """'y/(u*s)' is y¹u⁻¹s⁻¹; 'a = b' two terms; '1' the empty product; 'u^2' u²."""
    assert parse("y/(u*s)") == [{"y": 1, "u": -1, "s": -1}]
    assert parse("height = offset") == [{"height": 1}, {"offset": 1}]
    assert parse("1") == [{}] and parse("u^2/s") == [{"u": 2, "s": -1}]
    assert show("k*u") == "k·u"
    with pytest.raises(ValueError):
        parse("k+u")


def test_named_units_of_compound_dimensions():
    """V/m, m/V, V*s, 1/V and V/(kg/s) are named as such (each reads back to the same
    dimension)."""
    for text in ("V/m", "m/V", "V*s", "1/V", "V/(kg/s)", "N*s"):
        dims = unit(text).dimensionality
        assert named_unit_of(dims) == text and unit(named_unit_of(dims)).dimensionality == dims


def test_a_bare_source_value_takes_the_unit_of_what_it_feeds():
    """A step of bare height $h = 10 into a force input: height has the rule 'y', so the
    bare 10 is SI of y, and y is N (F_in is declared N); the netlist parameter h shows N
    too. The same bare 10 as a gain's k would be a pure number."""
    net = sepp_net.Netlist("push")
    net.parameter("h", 10)
    net.add("mass", "mechanical.Mass", m="1 kg")
    net.add("push", "mechanical.Force", F=0.0)
    net.add("step", "signal.Step", height="$h")
    net.connect("mass.flange", "push.flange")
    net.connect("step.y", "push.F_in")
    model = sepp_net.compile(net)
    assert model.unit("step.y") == model.unit("step.height") == model.unit("h") == "N"
    assert model.simulate(t_end=0.1)["mass.v"][-1] == pytest.approx(10 * 0.1, rel=1e-6)


def test_components_says_what_its_bracketed_signal_units_mean(tmp_path, capsys):
    """`components pneumatic.Valve32` shows u as [1] and u_on as [*]: a footnote says [*]
    is inferred and [1] on a signal port agrees with any unit (a 24 V coil on u checks);
    `signal.Gain` explains [k·u]; `mechanical.Mass` (no signals) has no footnote."""
    assert cli.main(["components", "pneumatic.Valve32"]) == 0
    out = capsys.readouterr().out
    assert "signal input [1]" in out and "u_on           [*]" in out
    assert "[*]  any unit: inferred" in out and "[1] on a signal port  no unit declared" in out
    assert cli.main(["components", "signal.Gain"]) == 0
    assert "[k·u], [y], ...  the unit of that product" in capsys.readouterr().out
    assert cli.main(["components", "mechanical.Mass"]) == 0
    assert "signal units" not in capsys.readouterr().out
    net = tmp_path / "coil.yaml"
    net.write_text("components:\n  coil: {type: signal.Step, height: 24 V}\n"
                   "  valve: {type: pneumatic.Valve32, u_on: 24 V}\n"
                   "  supply: {type: pneumatic.PressureSource, p: 6 bar}\n"
                   "  tank: {type: pneumatic.Volume, V: 1 L}\n  vent: {type: pneumatic.Atmosphere}\n"
                   "connections:\n  - [coil.y, valve.u]\n  - [supply.port, valve.P]\n"
                   "  - [valve.A, tank.a]\n  - [valve.R, vent.port]\n")
    assert cli.main(["check", str(net)]) == 0


RELAY_ON_METRES = """\
name: relay_units
components:
  mass:   {type: mechanical.Mass, m: 1 kg, x0: 0.1 m}
  sensor: {type: mechanical.PositionSensor}
  ref:    {type: signal.Constant, k: 0.05 m}
  error:  {type: signal.Sum, k1: 1, k2: -1}
  relay:  {type: signal.Relay, u_on: 2 V, u_off: -2 V}
connections:
  - [mass.flange, sensor.flange]
  - [ref.y, error.u1]
  - [sensor.x, error.u2]
  - [error.y, relay.u]
"""


def test_a_threshold_given_in_volts_on_a_position_error_says_it_was_given(tmp_path, capsys):
    """A relay's u_on: 2 V on an error in m: the relay's rule u_on = u gives [m], and the
    message says u_on is [V] "as given", not "set by relay.u_on [V]" (itself)."""
    path = tmp_path / "relay.yaml"
    path.write_text(RELAY_ON_METRES)
    assert cli.main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:12: relay: signal units do not match" in err
    assert "relay.u_on is [V] (as given)" in err and "set by relay.u_on" not in err
