"""Typed, symbolic netlist parameters: units, bounds, SX expressions, dimension checks.

Every wrong-dimension path (a netlist parameter, ``--set``, ``params=``, ``--vary``, a
subsystem parameter) must be a NetlistError / exit 2 naming the file and the line.
The closed forms checked are the expressions themselves: ``$kp * 2`` at kp = 3 is 6,
d(2 kp)/d kp = 2, d(a²)/da = 2a.
"""
import textwrap

import casadi as ca
import numpy as np
import pytest

import sepp_net
import test_analysis_parts  # noqa: F401  (registers the atest.* parts)
from sepp_net import NetlistError
from sepp_net.cli import main
from sepp_net.dimensions import Dim
from sepp_net.units import UnitError, dimension_of
from test_analysis_parts import HERE
ROOT_NETLISTS = HERE.parent.parent / "netlists"

LAG = """\
name: lag
imports: [{parts}]
parameters:
  kp: {{value: 5, min: 0, doc: proportional gain}}
  p_s: {{value: 6 bar, min: 1 bar, doc: supply pressure}}
  tau: 0.5 s
  two_kp: $kp * 2
components:
  st:     {{type: atest.Step, height: 1, t_step: 0.1 s}}
  lag:    {{type: atest.Lag, k: $two_kp, tau: $tau}}
  supply: {{type: atest.PressureSource, p: $p_s}}
  vent:   {{type: atest.Vent}}
connections:
  - [st.y, lag.u]
  - [supply.port, vent.a]
simulation: {{t_end: 0.2 s, output_step: 10 ms}}
"""
LINE = {"kp": 4, "p_s": 5, "lag": 10, "supply": 11}


def write(tmp_path, text=LAG, name="net.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).format(parts=HERE))
    return path


def cli(path, *args, command="check", capsys=None):
    code = main([command, str(path), *args])
    return code, capsys.readouterr().err


# -- symbols and expressions ------------------------------------------------------------
def test_a_bound_expression_is_one_sx_expression_of_the_netlist_symbol(tmp_path):
    model = sepp_net.compile(sepp_net.load(write(tmp_path)))
    dae = model.dae
    names = [s.name for s in dae.netlist_params]
    assert names == ["kp", "p_s", "tau", "two_kp"]
    k = model.param_names.index("lag.k")
    expr = dae.p_of_q[k]             # lag.k = $two_kp: the symbol two_kp itself
    assert ca.depends_on(expr, dae.q[names.index("two_kp")])
    f = ca.Function("f", [dae.q], [dae.p_of_q])
    assert float(f([3.0, 6e5, 0.5, 7.0])[k]) == 7.0
    # a run sets a vector: two_kp = 2 kp follows kp
    assert model.param_vector(params={"kp": 3})[k] == 6.0
    assert model.parameters["two_kp"] == 10.0
    assert dae.netlist_params[names.index("p_s")].unit == "kg / m / s ** 2"
    assert dae.netlist_params[names.index("p_s")].start == 6e5


def test_parameter_sensitivity_is_exact(tmp_path):
    """d(lag.k)/d(kp) = 2 through two_kp = $kp * 2; d(a²)/da = 2a = 6 at a = 3."""
    model = sepp_net.compile(sepp_net.load(write(tmp_path)))
    value, dp = model.parameter_sensitivity("kp", params={"kp": 4})
    assert value == 4.0
    assert dp[model.param_names.index("lag.k")] == 2.0
    assert np.count_nonzero(dp) == 1
    _, dp = model.parameter_sensitivity("lag.tau")
    assert dp[model.param_names.index("lag.tau")] == 1.0
    net = sepp_net.Netlist("sq")
    net.parameter("a", 3.0)
    net.add("st", "atest.Step", height="$a ** 2")
    model = sepp_net.compile(net)
    _, dp = model.parameter_sensitivity("a")
    assert dp[model.param_names.index("st.height")] == pytest.approx(6.0, rel=1e-14)


def test_mapping_form_bounds_and_doc(tmp_path, capsys):
    net = sepp_net.load(write(tmp_path))
    assert net.parameters["kp"].doc == "proportional gain"
    assert net.parameters["p_s"].min == 1e5
    model = sepp_net.compile(net)
    with pytest.raises(NetlistError) as exc:
        model.param_vector(params={"p_s": "0.5 bar"})
    msg = str(exc.value)       # a run's value: not the netlist's mistake, but where it is declared
    assert "set for this run" in msg and f"declared on line {LINE['p_s']}" in msg
    assert "lower bound" in msg
    bad = LAG.replace("min: 1 bar,", "min: 1 m,")
    code, err = cli(write(tmp_path, bad), capsys=capsys)
    assert code == 2 and f"net.yaml:{LINE['p_s']}:" in err and "dimension" in err
    bad = LAG.replace("{value: 5, min: 0,", "{valu: 5, min: 0,")
    code, err = cli(write(tmp_path, bad), capsys=capsys)
    assert code == 2 and f"net.yaml:{LINE['kp']}:" in err and "valu" in err


# -- every wrong-dimension path ---------------------------------------------------------
def test_netlist_parameter_of_the_wrong_dimension(tmp_path, capsys):
    """parameters: {p_s: 6 m} bound to a pressure."""
    code, err = cli(write(tmp_path, LAG.replace("value: 6 bar, min: 1 bar", "value: 6 m")),
                    capsys=capsys)
    assert code == 2 and "Traceback" not in err
    assert f"net.yaml:{LINE['supply']}:" in err and "'$p_s' has dimension [length]" in err
    assert "expected [Pa]" in err


def test_set_of_the_wrong_dimension(tmp_path, capsys):
    """--set u_ref='5 bar' where u_ref is a voltage (bound to a unit-free '*' height)."""
    text = """\
    parameters:
      u_ref: 10 V
    components:
      ref: {{type: signal.Step, height: $u_ref}}
    simulation: {{t_end: 0.01 s}}
    """
    path = write(tmp_path, text)
    code, err = cli(path, "--set", "u_ref=5 bar", command="simulate", capsys=capsys)
    assert code == 2 and "Traceback" not in err
    assert err.startswith("sepp-net: --set u_ref=5 bar:")      # blamed on the flag ...
    assert f"declared on line 2 of {path}" in err and "'5 bar'" in err and "10 V" in err  # ... and the line
    assert cli(path, "--set", "u_ref=5 V", command="simulate", capsys=capsys)[0] == 0
    assert cli(path, "--set", "u_ref=5", command="simulate", capsys=capsys)[0] == 0


def test_params_of_the_wrong_dimension_in_python(tmp_path):
    """params={"kp": "1 m"}: kp is a bare number whose use (a gain, unit 1) is checked."""
    model = sepp_net.compile(sepp_net.load(write(tmp_path)))
    with pytest.raises(NetlistError) as exc:
        model.simulate(params={"kp": "1 m"})
    msg = str(exc.value)
    assert f"net.yaml:{LINE['lag']}:" in msg and "dimension [length]" in msg
    with pytest.raises(NetlistError) as exc:
        model.param_vector(params={"lag.tau": "3 kg"})
    assert f"net.yaml:{LINE['lag']}:" in str(exc.value)
    assert model.param_vector(params={"kp": "2"})[model.param_names.index("lag.k")] == 4.0


def test_vary_of_the_wrong_dimension(tmp_path, capsys):
    """sepp-net sweep --vary 'kp=1 m,2 m' is an exit-2 error with file and line."""
    path = write(tmp_path)
    code, err = cli(path, "--vary", "kp=1 m,2 m", "--metric", "lag.y", command="sweep",
                    capsys=capsys)
    assert code == 2 and "Traceback" not in err
    assert err.startswith("sepp-net: --vary") and "dimension [length]" in err
    assert f"line {LINE['lag']} of " in err and "net.yaml" in err


def test_subsystem_parameter_of_the_wrong_dimension(tmp_path, capsys):
    write(tmp_path, LAG, name="sub.yaml")
    parent = """\
    components:
      axis: {{type: subsystem, file: sub.yaml,
             p_s: 6 m}}
    """
    code, err = cli(write(tmp_path, parent), capsys=capsys)
    assert code == 2 and f"net.yaml:3:" in err and "'6 m'" in err
    ok = sepp_net.compile(sepp_net.load(write(tmp_path, parent.replace("6 m", "5 bar"))))
    assert ok.parameters["axis.p_s"] == 5e5
    with pytest.raises(NetlistError) as exc:
        ok.param_vector(params={"axis.kp": "1 m"})
    assert f"sub.yaml:{LINE['lag']}:" in str(exc.value)


def test_hand_built_netlist_is_checked_at_compile():
    net = sepp_net.Netlist("hand")
    net.parameter("p_s", "6 m")
    net.add("supply", "atest.PressureSource", p="$p_s")
    with pytest.raises(NetlistError, match="dimension"):
        sepp_net.compile(net)


# -- the dimension algebra ---------------------------------------------------------------
P = Dim(dimension_of("1 bar"))
L = Dim(dimension_of("1 m"))


@pytest.mark.parametrize("text, dims, unit, ok", [
    ("$p + 1e5", {"p": P}, "Pa", True),          # a literal takes the other's dimension
    ("$p * 2", {"p": P}, "Pa", True),
    ("$p * 2", {"p": P}, "m", False),
    ("$p * $k", {"p": P}, "m", True),            # a bare number k: SI of anything
    ("sqrt($a)", {"a": Dim(dimension_of("1 cm^2"))}, "m", True),
    ("$l ** 2 * pi / 4", {"l": L}, "m^2", True),
    ("$l ** 2", {"l": L}, "m", False),
    ("$k", {}, "Pa", True),
    ("min($p, 2e5)", {"p": P}, "Pa", True),
])
def test_dimension_of_expressions(text, dims, unit, ok):
    from sepp_net.netlist import Expr
    assert Expr(text).dimension(dims).matches(unit) is ok


def test_unlike_dimensions_cannot_be_added():
    from sepp_net.netlist import Expr
    with pytest.raises(UnitError, match="cannot add"):
        Expr("$p + $l").dimension({"p": P, "l": L})
    with pytest.raises(UnitError, match="pure number"):
        Expr("exp($l)").dimension({"l": L})


def test_a_quantity_of_the_wrong_kind_is_named_as_an_engineer_names_it(tmp_path, capsys):
    """``p: 6 mm`` on a pressure: the message names both kinds in words and in SI units
    ('of a length [m], expected a pressure [Pa]') with the unit to write, not pint's
    ``[mass] / [length] / [time] ** 2``; a unit on a pure number says to drop it."""
    code, err = cli(write(tmp_path, LAG.replace("p: $p_s", "p: 6 mm")), capsys=capsys)
    assert code == 2 and f"net.yaml:{LINE['supply']}: supply: parameter 'p':" in err
    assert "'6 mm' has the dimension of a length [m], expected a pressure [Pa] (give it in Pa or a unit" in err
    assert "[mass]" not in err and "Traceback" not in err
    code, err = cli(write(tmp_path, LAG.replace("k: $two_kp", "k: 2 V")),
                    capsys=capsys)
    assert code == 2 and "'2 V' has the dimension of a voltage [V], expected a pure number [1]" in err
    assert "(write it without a unit)" in err


def test_set_and_subsystem_dimension_messages_name_the_kinds(tmp_path, capsys):
    """--set p_s='6 m' on a pressure parameter, and a subsystem's p_s given as 6 m: both
    say 'the dimension of a length [m]' and 'a pressure [Pa]', not pint's dimensions."""
    code, err = cli(write(tmp_path), "--set", "p_s=6 m", command="simulate", capsys=capsys)
    assert code == 2 and "'6 m' has the dimension of a length [m], but 'p_s' is 6 bar" in err
    assert "(a pressure [Pa])" in err and "[mass]" not in err
    write(tmp_path, LAG, name="sub.yaml")
    parent = "components:\n  axis: {{type: subsystem, file: sub.yaml, p_s: 6 m}}\n"
    code, err = cli(write(tmp_path, parent), capsys=capsys)
    assert code == 2 and "'6 m' has the dimension of a length [m], but 'p_s' of sub.yaml" in err
    assert "(a pressure [Pa])" in err and "[mass]" not in err


def test_check_notes_a_bare_number_far_from_its_default(tmp_path, capsys):
    """`p: 7` on a pressure source is 7 Pa (a bare number is SI), 7 / 7e5 = 1e-5 times the
    default 7 bar: `check` still exits 0 but notes it at the value's line with the
    quantity probably meant ('7 bar': 7e5 Pa, ratio 1). A bare 6.5e5 (ratio 0.93) and a
    value with its unit get no note."""
    text = (ROOT_NETLISTS / "closed_loop.yaml").read_text()
    assert "p: 7 bar, T: 293.15 K" in text
    bad = tmp_path / "bare.yaml"
    bad.write_text(text.replace("p: 7 bar, T: 293.15 K", "p: 7, T: 293.15 K"))
    line = 1 + text[:text.index("p: 7 bar")].count("\n")
    assert main(["check", str(bad)]) == 0
    notes = [ln for ln in capsys.readouterr().out.splitlines() if ln.endswith("[note]")]
    assert len(notes) == 1 and notes[0].startswith(f"{bad}:{line}: supply.p = 7 is read as 7 Pa")
    assert "did you mean '7 bar'?" in notes[0]
    fine = tmp_path / "fine.yaml"
    fine.write_text(text.replace("p: 7 bar, T: 293.15 K", "p: 6.5e5, T: 293.15 K"))
    assert main(["check", str(fine)]) == 0
    assert "[note]" not in capsys.readouterr().out
    assert main(["check", str(ROOT_NETLISTS / "closed_loop.yaml")]) == 0
    assert "[note]" not in capsys.readouterr().out
