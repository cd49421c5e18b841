"""No bare number silently SI (issue 20): a value that runs but was probably meant in
another unit gets a note with its line or flag and the unit probably meant, once; a
netlist parameter written as a bare number takes the dimension of what it feeds."""
from __future__ import annotations

import warnings

import pytest

import sepp_net
from sepp_net import cli
from sepp_net.component import Param
from sepp_net.errors import NetlistError
from sepp_net.values import PlausibilityWarning, plausibility_notes

TANK = """name: tank
parameters:
  kp: {kp}
components:
  supply:  {{type: pneumatic.PressureSource, p: {p}, T: {T}}}
  orifice: {{type: pneumatic.Orifice, area: 7.3 mm^2, cd: 0.82}}
  vent:    {{type: pneumatic.Orifice, area: 1 mm^2, cd: 0.8}}
  cylinder: {{type: pneumatic.Cylinder, bore: {bore}, rod_diameter: 10 mm, stroke: 100 mm}}
  mass:    {{type: mechanical.Mass, m: {m}}}
  sensor:  {{type: pneumatic.PressureSensor}}
  gain:    {{type: signal.Gain, k: $kp}}
  atm:     {{type: pneumatic.Atmosphere}}
connections:
  - [supply.port, orifice.a]
  - [orifice.b, cylinder.A, sensor.a]
  - [cylinder.B, vent.a]
  - [vent.b, atm.port]
  - [cylinder.rod, mass.flange]
  - [sensor.p, gain.u]
simulation: {{t_end: 1 ms, output_step: 1 ms}}
"""
GOOD = dict(p="7 bar", T="293.15 K", bore="32 mm", m="2 kg", kp="2 V/bar")


def netlist(tmp_path, **changes):
    path = tmp_path / "n.yaml"
    path.write_text(TANK.format(**{**GOOD, **changes}))
    return path


def notes(tmp_path, **changes) -> list[str]:
    path = netlist(tmp_path, **changes)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlausibilityWarning)
        model = sepp_net.compile(sepp_net.load(path))
    return [str(n) for n in plausibility_notes(model.netlist, model.dae.param_units)]


def test_good_values_get_no_note(tmp_path):
    """Values with their units, in range: nothing to say (a note that always fires would
    be noise)."""
    assert notes(tmp_path) == []


@pytest.mark.parametrize("change, line, expected", [
    ({"bore": "32"}, 8, "cylinder.bore = 32 is read as 32 m (a bare number is SI), above "
     "the plausible 500 mm; did you mean '32 mm'?"),
    ({"T": "20"}, 5, "supply.T = 20 is read as 20 K (a bare number is SI), below the "
     "plausible 200 K; did you mean '20 degC'?"),
    ({"T": "180"}, 5, "supply.T = 180 is read as 180 K (a bare number is SI), below the "
     "plausible 200 K; did you mean '180 degC'?"),
    ({"p": "8"}, 5, "supply.p = 8 is read as 8 Pa (a bare number is SI), below the "
     "plausible 0.5 bar abs; did you mean '8 bar'?"),
    ({"p": "0.3 bar"}, 5, "supply.p = 30000 is read as 30000 Pa, below the plausible 0.5 "
     "bar abs; did you mean '0.3 barg'?"),
    ({"p": "200 bar"}, 5, "above the plausible 100 bar abs"),
    ({"m": "20000"}, 9, "mass.m = 20000 is read as 20000 kg (a bare number is SI), above "
     "the plausible 1e+07 g; did you mean '20000 g'?")])
def test_each_mistake_gets_a_note_at_its_line(tmp_path, change, line, expected):
    """bore: 32 (m), T: 20 (K), T: 180 (K), p: 8 (Pa), p: 0.3 bar (absolute: a vacuum),
    p: 200 bar, m: 20000 (kg): one note each, at the value's line, with the unit
    probably meant where one lands in the plausible range."""
    got = notes(tmp_path, **change)
    assert len(got) == 1 and expected in got[0], got
    assert got[0].startswith(f"{tmp_path / 'n.yaml'}:{line}:")


def test_set_kp_bare_is_noted_with_the_unit_of_its_use(tmp_path):
    """kp: 2 V/bar feeds a gain of Pa -> V; --set kp=20 is 20 V/Pa, 1e6 times the
    netlist's value: the note names kp, the gain it feeds and '20 V/bar'."""
    model = sepp_net.compile(sepp_net.load(netlist(tmp_path)))
    with pytest.warns(PlausibilityWarning) as caught:
        model.parameter_values(params={"kp": 20})
    assert str(caught[0].message) == (
        f"{tmp_path / 'n.yaml'}: parameter 'kp' (set for this run; feeds gain.k on line 11)"
        " = 20 is read as 20 V/Pa (a bare number is SI), 1e+06 times 2e-05 V/Pa; did you "
        "mean '20 V/bar'?")


def test_compile_warns_once(tmp_path):
    """compile() warns about bore: 32 naming cylinder.bore; a second compile of the
    same netlist does not repeat it; the run is not refused."""
    net = sepp_net.load(netlist(tmp_path, bore="32"))
    with pytest.warns(PlausibilityWarning, match="cylinder.bore = 32 .*'32 mm'"):
        model = sepp_net.compile(net)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        sepp_net.compile(net)
    assert model.parameters["cylinder.bore"] == 32.0


def test_api_override_warns_once_and_runs(tmp_path):
    """params={'supply.p': 6}: 6 Pa, 'did you mean 6 bar?', once; a hard bound still
    refuses (p > 0)."""
    model = sepp_net.compile(sepp_net.load(netlist(tmp_path)))
    with pytest.warns(PlausibilityWarning, match="'supply.p' .* = 6 is read as 6 Pa.*'6 bar'"):
        assert model.parameter_values(params={"supply.p": 6})["supply.p"] == 6.0
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        model.parameter_values(params={"supply.p": 6})
    with pytest.raises(NetlistError, match="lower bound"):
        model.parameter_values(params={"supply.p": -1})


def test_cli_set_warns_naming_the_flag(tmp_path, capsys):
    """sepp-net simulate --set supply.p=6: runs (exit 0), and the warning names the flag,
    the value and '6 bar'."""
    code = cli.main(["simulate", str(netlist(tmp_path)), "--set", "supply.p=6"])
    err = capsys.readouterr().err
    assert code == 0
    assert "sepp-net: warning: --set supply.p=6:" in err and "did you mean '6 bar'?" in err


def test_cli_vary_warns_naming_the_flag(tmp_path, capsys):
    """sepp-net sweep --vary supply.p=6,7e5: the bare 6 (Pa) is named with its --vary
    item before any run; the sweep still runs (exit 0)."""
    code = cli.main(["sweep", str(netlist(tmp_path)), "--vary", "supply.p=6,7e5",
                     "--metric", "sensor.p"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "sepp-net: warning: --vary supply.p=6,7e5:" in err and "'6 bar'?" in err


def test_cli_check_and_simulate_note_a_netlist_value(tmp_path, capsys):
    """check lists bore: 32 as a note (once, on stdout); simulate warns on stderr."""
    path = str(netlist(tmp_path, bore="32"))
    assert cli.main(["check", path]) == 0
    out, err = capsys.readouterr()
    assert out.count("cylinder.bore = 32") == 1 and "[note]" in out and "bore" not in err
    assert cli.main(["simulate", path]) == 0
    assert "sepp-net: warning: " in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["simulate", "--set", "kp=1 m"],
                                  ["sweep", "--vary", "kp=1 m,2 m"]])
def test_a_value_of_another_dimension_than_the_use_is_exit_2(tmp_path, capsys, argv):
    """kp: 5 (bare) feeds a pure-number gain: '1 m' is exit 2 naming the flag and the
    line of kp."""
    path = tmp_path / "k.yaml"
    path.write_text(TANK.format(**{**GOOD, "kp": "5"}))
    code = cli.main([argv[0], str(path)] + argv[1:])
    err = capsys.readouterr().err
    assert code == 2
    assert f"{argv[1]} {argv[2]}: parameter 'kp': '1 m' has the dimension of a length" in err
    assert "feeds a pure number [1]" in err and f"line 3 of {path}" in err


def test_a_bare_parameter_takes_the_dimension_of_its_use(tmp_path):
    """kp: 5 bound to a gain: a bare gain is a pure number, so '2 V/V' is accepted (2)
    and '2 V/bar' refused; no note for a pure number far from its value (no unit to
    have been meant)."""
    model = sepp_net.compile(sepp_net.load(netlist(tmp_path, kp="5")))
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        assert model.parameter_values(params={"kp": "2 V/V"})["gain.k"] == 2.0
        assert model.parameter_values(params={"kp": 5e4})["gain.k"] == 5e4
    with pytest.raises(NetlistError, match="'2 V/bar' has the dimension.*feeds a pure"):
        model.parameter_values(params={"kp": "2 V/bar"})


def test_a_declared_plausible_range_warns_and_hard_bounds_refuse():
    """r = 0.5 m is outside (1 mm, 100 mm): a note, '500 mm' not offered (also outside);
    r = -1 breaks min = 0: an error."""
    from sepp_net.values import value_note
    decl = Param("m", default=0.01, min=0, plausible=(1e-3, 0.1), doc="a radius")
    assert value_note(decl, "m", 0.5, False, 0.01, 101325.0) == \
        "0.5 is read as 0.5 m, above the plausible 100 mm"
    assert value_note(decl, "m", 50, True, 0.01, 101325.0).endswith("did you mean '50 mm'?")
    assert value_note(decl, "m", 0.05, True, 0.01, 101325.0) is None
    assert decl.check(-1.0) and not decl.check(0.5)
