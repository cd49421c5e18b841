"""What a user sees on the command line and in Result: messages in words, --y and
--output-step, times with units, bare-gain hints, blame at the user's line (the first-hour
review of issue 14, each one a test of what the user sees)."""
from __future__ import annotations

import builtins
import sys

import numpy as np
import pytest

import sepp_net
from sepp_net import cli
from sepp_net.errors import UserError
from sepp_net.result import Result

LEAKY_PARTS = "docs/examples/leaky_parts.py"


def small_result() -> Result:
    t = np.array([0.0, 0.5, 1.0])
    return Result(t, {"x": 2 * t}, {}, ["x"], names=["x"])


def test_to_dataframe_is_indexed_by_time():
    """res.to_dataframe() has time as its index, not as a column: df.loc[0.5, "x"] = 2 * 0.5."""
    pytest.importorskip("pandas")
    df = small_result().to_dataframe()
    assert df.index.name == "time" and list(df.columns) == ["x"]
    assert df.loc[0.5, "x"] == 1.0


def test_to_dataframe_without_pandas_says_which_extra(monkeypatch):
    """Without pandas the message names the extra, not a bare ModuleNotFoundError."""
    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas":
            raise ModuleNotFoundError("No module named 'pandas'", name="pandas")
        return real_import(name, *args, **kwargs)
    monkeypatch.delitem(sys.modules, "pandas", raising=False)
    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(UserError, match=r"sepp-net\[pandas\]"):
        small_result().to_dataframe()


def test_components_import_lists_a_custom_type(capsys):
    """`sepp-net components TYPE --import parts.py` describes a type defined in that file."""
    assert cli.main(["components", "custom.LaminarLeak", "--import", LEAKY_PARTS]) == 0
    out = capsys.readouterr().out
    assert out.startswith("custom.LaminarLeak") and "leak conductance" in out


def test_components_import_missing_file_is_exit_2(capsys):
    """A parts file that does not exist: one line naming it, exit 2, no traceback."""
    assert cli.main(["components", "--import", "no_such_parts.py"]) == 2
    err = capsys.readouterr().err
    assert "no_such_parts.py" in err and "not found" in err and "Traceback" not in err


SPRING = """
name: spring
parameters: {F0: 1 N}
components:
  wall:   {type: mechanical.Fixed}
  spring: {type: mechanical.Spring, k: 100 N/m}
  damper: {type: mechanical.Damper, d: 10 N*s/m}
  mass:   {type: mechanical.Mass, m: 1 kg}
  force:  {type: mechanical.Force, F: $F0}
connections:
  - [wall.flange, spring.a, damper.a]
  - [spring.b, damper.b, mass.flange, force.flange]
outputs: {x: mass.x}
simulation: {t_end: 1 s, output_step: 10 ms}
"""


@pytest.fixture
def spring(tmp_path):
    path = tmp_path / "spring.yaml"
    path.write_text(SPRING)
    return str(path)


@pytest.mark.parametrize("flag", ["-o", "--output"])
def test_bode_y_names_the_variable_and_o_the_file(spring, tmp_path, capsys, flag):
    """`bode --y x -o FILE` (or `--output FILE`, as in every command): the variable is
    --y, the table -o; DC gain of x/F0 for a spring k = 100 N/m is 1/k = 0.01 m/N
    = -40 dB."""
    table = tmp_path / "bode.csv"
    assert cli.main(["bode", spring, "--input", "F0", "--y", "x", "--f-min", "0.01",
                     "--f-max", "0.1", "--points", "2", flag, str(table)]) == 0
    first = table.read_text().splitlines()[1].split(",")
    assert float(first[1]) == pytest.approx(-40.0, abs=0.01)
    assert "deprecated" not in capsys.readouterr().out


def test_bode_output_is_the_table_not_the_variable(spring, tmp_path, capsys):
    """`--output x` is the table file as `-o` (the old variable-name spelling is gone):
    without --y, exit 2 naming --y, and no file written."""
    assert cli.main(["bode", spring, "--input", "F0", "--output", str(tmp_path / "x"),
                     "--points", "2"]) == 2
    assert "required: --y" in capsys.readouterr().err and not (tmp_path / "x").exists()


def test_bode_without_y_is_exit_2(spring, capsys):
    """No --y: one line saying so, exit 2."""
    assert cli.main(["bode", spring, "--input", "F0"]) == 2
    assert "required: --y" in capsys.readouterr().err


def test_simulate_output_step_sets_the_grid(spring, tmp_path):
    """`simulate --output-step 0.1` on t_end = 1 s writes 11 rows (0, 0.1, ..., 1)."""
    out = tmp_path / "s.csv"
    assert cli.main(["simulate", spring, "--output-step", "0.1", "-o", str(out)]) == 0
    assert len(out.read_text().splitlines()) == 1 + 11


def test_simulate_y_unknown_is_exit_2(spring, tmp_path, capsys):
    """`simulate --plot F --y nope`: exit 2 naming --y, no figure written."""
    fig = tmp_path / "f.png"
    assert cli.main(["simulate", spring, "--plot", str(fig), "--y", "nope"]) == 2
    assert "--y nope" in capsys.readouterr().err and not fig.exists()


def test_result_plot_draws_alias_and_state_once(spring):
    """Result.plot(names=[alias, its variable]) draws one curve under the alias (with its
    unit, as every legend entry), titled with the model."""
    model = sepp_net.compile(sepp_net.load(spring))
    fig = model.simulate().plot(names=["x", "mass.x"])
    lines = [ln for ax in fig.axes for ln in ax.get_lines()]
    assert len(lines) == 1 and lines[0].get_label() == "x [mm]"
    assert fig.axes[0].get_title() == "spring"


def test_check_explains_its_connection_sets(capsys):
    """tank_charge has 2 connections and 4 connection sets: check says 2 are joined by
    connections: and the other 2 are ports of their own (the tank's open ports)."""
    assert cli.main(["check", "docs/examples/tank_charge.yaml"]) == 0
    out = capsys.readouterr().out
    assert "4 connection sets: 2 joined by connections:, 2 other" in out


IF_PARTS = '''
from sepp_net import Component, Param, Port


class IfDamper(Component, type_name="custom.IfDamperUX"):
    """A damper written with a Python if on a symbol (the mistake under test)."""
    a = Port("translational")
    d = Param("N*s/m", default=10.0)

    def equations(self):
        f = self.d * self.a.v
        if self.a.v > 0:
            f = 2 * f
        self.eq(self.a.f, f)
'''


def test_python_if_on_a_symbol_names_the_line_and_the_fix(tmp_path, capsys):
    """A Python `if` on a symbol: exit 2 at the component's netlist line, naming the line
    of the user's code and casadi.if_else, without CasADi's source path."""
    (tmp_path / "parts.py").write_text(IF_PARTS)
    net = tmp_path / "net.yaml"
    net.write_text("imports: [parts.py]\ncomponents:\n  m: {type: mechanical.Mass, m: 1 kg}\n"
                   "  d: {type: custom.IfDamperUX}\nconnections:\n  - [m.flange, d.a]\n")
    assert cli.main(["check", str(net)]) == 2
    err = capsys.readouterr().err
    assert "net.yaml:4: d:" in err and "at parts.py:12" in err
    assert "casadi.if_else" in err and ".cpp" not in err


def test_a_misspelt_port_variable_names_the_line_of_the_users_code(tmp_path, capsys):
    """``self.a.vv`` in equations(): the port's AttributeError is blamed on the line of
    parts.py that asked for it (line 12), not on the core's component.py."""
    (tmp_path / "parts.py").write_text(IF_PARTS.replace("if self.a.v > 0:", "if self.a.vv:"))
    net = tmp_path / "net.yaml"
    net.write_text("imports: [parts.py]\ncomponents:\n  m: {type: mechanical.Mass, m: 1 kg}\n"
                   "  d: {type: custom.IfDamperUX}\nconnections:\n  - [m.flange, d.a]\n")
    assert cli.main(["check", str(net)]) == 2
    err = capsys.readouterr().err
    assert "net.yaml:4: d:" in err and "at parts.py:12" in err and "component.py" not in err
    assert "has no variable 'vv'" in err


SENSOR_INTO_VALVE = """
components:
  supply: {type: pneumatic.PressureSource, p: 7 bar}
  exhaust: {type: pneumatic.Atmosphere}
  valve: {type: pneumatic.ProportionalValve43, area: 7 mm^2, cd: 0.72}
  cyl: {type: pneumatic.Cylinder, bore: 50 mm, rod_diameter: 12 mm, stroke: 0.1 m}
  mass: {type: mechanical.Mass, m: 5 kg}
  sensor: {type: mechanical.PositionSensor}
  gain: {type: signal.Gain, k: 25}
connections:
  - [supply.port, valve.P]
  - [exhaust.port, valve.T]
  - [valve.A, cyl.A]
  - [valve.B, cyl.B]
  - [cyl.rod, mass.flange, sensor.flange]
  - [sensor.x, valve.u]
"""


def test_a_position_into_a_voltage_input_is_exit_2_at_its_line(tmp_path, capsys):
    """sensor.x [m] wired to valve.u [V]: exit 2 at the connection's line (16)."""
    net = tmp_path / "net.yaml"
    net.write_text(SENSOR_INTO_VALVE)
    assert cli.main(["check", str(net)]) == 2
    err = capsys.readouterr().err
    assert "net.yaml:16: signal units do not match: sensor.x [m] feeds valve.u [V]" in err


def test_a_generic_block_between_them_is_accepted(tmp_path, capsys):
    """Through a signal.Gain of 25 V/m the same wiring compiles (y = k·u: V/m · m = V, the
    valve's unit). The bare gain 25 is a pure number, so its y is in m and feeding the
    valve's V is exit 2 at the connection's line (17) -- since signals carry units
    (issue 14); before, any gain passed."""
    net = tmp_path / "net.yaml"
    wired = SENSOR_INTO_VALVE.replace("[sensor.x, valve.u]",
                                      "[sensor.x, gain.u]\n  - [gain.y, valve.u]")
    net.write_text(wired.replace("k: 25}", "k: 25 V/m}"))
    assert cli.main(["check", str(net)]) == 0
    net.write_text(wired)
    assert cli.main(["check", str(net)]) == 2
    assert "net.yaml:17: gain: signal units do not match: y = k*u gives [m]" in \
        capsys.readouterr().err


def test_signal_units_agree_rule():
    """Same dimension agrees (V and mV), 1 and * agree with anything, m and V do not."""
    from sepp_net.units import signal_units_agree
    assert signal_units_agree("V", "mV") and signal_units_agree("1", "m")
    assert signal_units_agree("*", "Pa") and not signal_units_agree("m", "V")


def test_components_shows_signal_units(capsys):
    """`components pneumatic.ProportionalValve43` lists u as `signal input [V]`."""
    assert cli.main(["components", "pneumatic.ProportionalValve43"]) == 0
    assert "signal input [V]" in capsys.readouterr().out


def test_csv_units_header_round_trips(tmp_path):
    """to_csv(units=True) writes `time [s],x [m]`; from_csv reads names and units back."""
    res = Result(np.array([0.0, 1.0]), {"x": np.array([0.0, 2.0])}, {}, ["x"],
                 units={"x": "m"}, names=["x"])
    path = tmp_path / "r.csv"
    res.to_csv(path, units=True)
    assert path.read_text().splitlines()[0] == "time [s],x [m]"
    back = Result.from_csv(path)
    assert back.names == ["x"] and back.unit("x") == "m" and back["x"][1] == 2.0
    assert res.to_csv().splitlines()[0] == "time,x"


def test_a_misnamed_output_suggests_the_variable_the_word_describes(tmp_path, capsys):
    """`x: cyl.position` suggests cyl.x (documented "rod position"), not the closest
    spelling cyl.F_friction."""
    text = open("netlists/single_acting_cylinder.yaml").read().replace("x: cyl.x",
                                                                        "x: cyl.position")
    net = tmp_path / "net.yaml"
    net.write_text(text)
    assert cli.main(["check", str(net)]) == 2
    assert "did you mean 'cyl.x'?" in capsys.readouterr().err


def test_sweep_figure_labels_every_column_and_plots_quantities():
    """Five metrics on a 3 x 2 grid: Ts (the lowest panel of the right column) keeps its x
    tick labels; the legend has the unit of the other parameter; quantity strings
    ('20 l/min') are read as SI (20/60000 m^3/s) and shown in the display unit of a volume
    flow, l/min (x 60000): back at 20."""
    from sepp_net.analysis.plots import plot_sweep
    from sepp_net.analysis.sweep import Table
    rows = [{"qn": q, "h": h, "T63": 0.1 * k, "T90": 0.2, "Td": 0.01, "Ts": 0.3,
             "overshoot": 0.0} for k, (q, h) in enumerate(
                 [("20 l/min", 0.0), ("30 l/min", 0.0), ("20 l/min", 50.0),
                  ("30 l/min", 50.0)])]
    table = Table(rows, columns=["qn", "h", "T63", "T90", "Td", "Ts", "overshoot"])
    fig = plot_sweep(table, ["qn", "h"], units={"qn": "m^3/s", "h": "W/(m^2*K)"})
    ts = next(ax for ax in fig.axes if ax.get_ylabel() == "Ts [s]")
    assert ts.xaxis.get_tick_params()["labelbottom"] and ts.get_xlabel().startswith("qn")
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert labels == ["h = 0 W/(m^2*K)", "h = 50 W/(m^2*K)"]
    x = fig.axes[0].get_lines()[0].get_xdata()
    assert x[0] == pytest.approx(20.0, rel=1e-9) and ts.get_xlabel() == "qn [l/min]"


def test_bode_figure_from_python_names_the_model_and_the_gain(spring):
    """BodeResult.plot() from Python: the title names the model, the gain axis the ratio
    and its unit (x in m over F0 in N: dB re 1 m/N)."""
    from sepp_net.analysis import bode_linear
    model = sepp_net.compile(sepp_net.load(spring))
    fig = bode_linear(model, "F0", "x", [0.1, 1.0]).plot()
    assert fig.axes[0].get_title() == "spring: x / F0"
    assert fig.axes[0].get_ylabel() == "|x/F0| [dB re 1 m/N]"


def test_plot_of_a_csv_draws_an_alias_and_its_state_once(tmp_path, monkeypatch):
    """README's tank: the CSV holds p, T (aliases) and tank.p, tank.T (the same states);
    `sepp-net plot` without --y draws two curves, not four."""
    import matplotlib.figure
    csv = tmp_path / "tank.csv"
    assert cli.main(["simulate", "docs/examples/tank_charge.yaml", "-o", str(csv)]) == 0
    header = csv.read_text().splitlines()[0].split(",")
    assert {"p", "tank.p"} <= set(header)
    saved = []
    real = matplotlib.figure.Figure.savefig
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                        lambda fig, *a, **k: (saved.append(fig), real(fig, *a, **k)))
    assert cli.main(["plot", str(csv), "-o", str(tmp_path / "f.png")]) == 0
    labels = [ln.get_label() for ax in saved[0].axes for ln in ax.get_lines()]
    assert "tank.p [bar abs]" not in labels and "p [bar abs]" in labels


def test_apply_effect_takes_its_options_by_keyword():
    """effects.apply_effect(net, effect, *, at, values): the old bare positional call
    (net, eff, None, {...}) is a TypeError, an effect id is accepted, and the override is
    the effect's closed form (valve.lag: the spool time constant tau)."""
    from pathlib import Path

    import sepp_net
    from sepp_net.diagnosis import effects
    stand = Path(__file__).resolve().parent.parent / "netlists" / "test_stand.yaml"
    net = sepp_net.load(stand)
    with pytest.raises(TypeError):
        effects.apply_effect(net, effects.get("valve.lag"), None, {"tau": 0.03})
    new, placement, over = effects.apply_effect(net, "valve.lag", values={"tau": 0.03})
    assert placement.effect.id == "valve.lag"
    assert 0.03 in over.values()


def test_a_misspelt_y_stops_simulate_before_the_run(tmp_path, capsys):
    """`simulate --y xx --plot f.png`: exit 2 naming the nearest variable (x), and no
    simulation is run first (no 'simulated' summary, no figure)."""
    from pathlib import Path
    net = str(Path(__file__).resolve().parents[1] / "netlists" / "single_acting_cylinder.yaml")
    fig = tmp_path / "f.png"
    assert cli.main(["simulate", net, "--y", "xx", "--plot", str(fig)]) == 2
    out, err = capsys.readouterr()
    assert "--y xx: not a variable of the model (did you mean 'x'" in err
    assert "simulated" not in out and not fig.exists()


def test_a_bare_transducer_gain_is_named_as_the_likely_culprit(tmp_path, capsys):
    """closed_loop.yaml with the transducer's k: 25 V/m written k: 25: the contradiction
    shows at the error sum (V from the reference, m through the bare gain), and the hint
    names the bare gains each of which, given a unit, would remove it -- transducer.k on
    line 22 among them; a unit given where it is wrong (a relay's u_on: 2 V on an error in
    m) is not blamed on a bare gain."""
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    text = (root / "netlists" / "closed_loop.yaml").read_text()
    net = tmp_path / "net.yaml"
    net.write_text(text.replace("k: 25 V/m}", "k: 25}"))
    assert cli.main(["check", str(net)]) == 2
    err = capsys.readouterr().err
    assert "signal units do not match" in err and "transducer.k (line 22)" in err
    assert "a bare number is a pure number and converts no unit" in err
    net.write_text(text.replace("connections:", "  relay: {type: signal.Relay, u_on: 2 V, "
                                "u_off: -2 V}\nconnections:\n  - [sensor.x, relay.u]"))
    assert cli.main(["check", str(net)]) == 2
    err = capsys.readouterr().err
    assert "relay.u_on is [V]" in err and "bare number" not in err


def test_times_on_the_command_line_take_units_as_in_a_netlist(capsys):
    """`simulate --t-end '500 ms' --output-step '10 ms'`: 0.5 s on a 10 ms grid, 51
    points; a length ('1 m') is exit 2 naming both kinds; a bare number stays seconds."""
    from pathlib import Path
    net = str(Path(__file__).resolve().parents[1] / "netlists" / "single_acting_cylinder.yaml")
    assert cli.main(["simulate", net, "--t-end", "500 ms", "--output-step", "10 ms"]) == 0
    out = capsys.readouterr().out
    assert "simulated 0.5 s" in out and "51 points" in out
    assert cli.main(["simulate", net, "--t-end", "0.2"]) == 0
    assert "simulated 0.2 s" in capsys.readouterr().out
    assert cli.main(["simulate", net, "--t-end", "1 m"]) == 2
    assert "'1 m' has the dimension of a length [m], expected a time [s]" in \
        capsys.readouterr().err


def test_a_port_variable_spelt_out_suggests_its_symbol(tmp_path, capsys):
    """`cyl.A.pressure` suggests `cyl.A.p` (not `cyl.F_pressure`), `mass.flange.position`
    suggests `mass.flange.x`: a port's variables carry their domain's word for them."""
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "netlists" /
            "single_acting_cylinder.yaml").read_text()
    net = tmp_path / "net.yaml"
    for wrong, meant in (("cyl.A.pressure", "cyl.A.p"), ("mass.flange.position",
                                                         "mass.flange.x")):
        net.write_text(text.replace("x: cyl.x", f"x: {wrong}"))
        assert cli.main(["check", str(net)]) == 2
        assert f"unknown variable '{wrong}' (did you mean '{meant}'?)" in \
            capsys.readouterr().err


def test_plot_says_when_it_guessed_the_units_from_column_names(tmp_path, capsys):
    """`plot run.csv` of a bare-header CSV reads a spool's valve.x as m like a rod's x:
    it says the units were guessed and how to get exact ones; with --netlist, or a CSV
    written with --header-units, it says nothing of the kind."""
    from pathlib import Path
    net = str(Path(__file__).resolve().parents[1] / "netlists" / "single_acting_cylinder.yaml")
    bare, with_units = tmp_path / "run.csv", tmp_path / "runu.csv"
    assert cli.main(["simulate", net, "-o", str(bare), "--t-end", "0.2"]) == 0
    assert cli.main(["simulate", net, "-o", str(with_units), "--header-units", "--t-end", "0.2"]) == 0
    capsys.readouterr()
    assert cli.main(["plot", str(bare), "--y", "x,valve.x", "-o", str(tmp_path / "a.png")]) == 0
    out = capsys.readouterr().out
    assert "units guessed from the column names: x [m], valve.x [m]" in out
    assert "--netlist NETLIST, or a CSV written by simulate --header-units" in out
    for args in (["--netlist", net], []):
        src = bare if args else with_units
        assert cli.main(["plot", str(src), "--y", "x,valve.x", "-o",
                         str(tmp_path / "b.png"), *args]) == 0
        assert "units guessed" not in capsys.readouterr().out


def test_plot_step_metrics_print_their_units(tmp_path, capsys):
    """`plot run.csv --y x --step-metrics`: the times in s, the overshoot in %, the final
    value in x's unit (m): 'T63 0.1... s', 'overshoot 0 %', 'final 0.1 m' for the
    single-acting cylinder's 100 mm stroke."""
    from pathlib import Path
    net = str(Path(__file__).resolve().parents[1] / "netlists" / "single_acting_cylinder.yaml")
    run = tmp_path / "run.csv"
    assert cli.main(["simulate", net, "-o", str(run), "--t-end", "1"]) == 0
    capsys.readouterr()
    assert cli.main(["plot", str(run), "--y", "x", "--step-metrics", "--t-step", "0.1",
                     "-o", str(tmp_path / "s.png")]) == 0
    line = next(ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("x: "))
    assert " s, T90 " in line and "overshoot 0 %" in line and line.endswith("final 0.1 m")
