"""Every kind of bad input: exit status 2, FILE:LINE and a useful message, no traceback."""
import textwrap

import pytest

from sepp_net.cli import main

GOOD = """\
name: tank
components:
  supply:  {type: pneumatic.PressureSource, p: 8 bar}
  orifice: {type: pneumatic.Orifice, area: 7.3 mm^2, cd: 0.82}
  tank:    {type: pneumatic.Volume, V: 1 L}
connections:
  - [supply.port, orifice.a]
  - [orifice.b, tank.a]
simulation: {t_end: 0.05 s}
"""


def run(tmp_path, text, capsys, *args, name="net.yaml", command="check"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    code = main([command, str(path), *args])
    out = capsys.readouterr()
    return code, out.out, out.err, str(path)


def test_good_netlist_checks(tmp_path, capsys):
    code, out, err, _ = run(tmp_path, GOOD, capsys)
    assert code == 0, err
    assert "states" in out and "connection sets" in out


CASES = [
    # (replace this, with this, expected line, expected words)
    ("supply:  {type: pneumatic.PressureSource, p: 8 bar}",
     "supply:  {type: pneumatic.PressureSource, p: 8 bar", 4, ["YAML syntax error"]),
    ("pneumatic.Orifice,", "pneumatic.Orifise,", 4, ["unknown component type",
                                                     "pneumatic.Orifice"]),
    ("cd: 0.82}", "cdd: 0.82}", 4, ["no parameter 'cdd'", "did you mean 'cd'"]),
    ("p: 8 bar}", "p: 8 m}", 3, ["dimension"]),
    ("p: 8 bar}", "p: eight bar}", 3, ["cannot read"]),
    ("V: 1 L}", "V: -1 L}", 5, ["lower bound"]),
    ("cd: 0.82}", "cd: 1.2}", 4, ["upper bound"]),
    ("[orifice.b, tank.a]", "[orifice.b, tnak.a]", 8, ["unknown component 'tnak'",
                                                        "did you mean 'tank'"]),
    ("[orifice.b, tank.a]", "[orifice.b, tank.aa]", 8, ["has no port 'aa'"]),
    ("  tank:    {type: pneumatic.Volume, V: 1 L}",
     "  tank:    {type: pneumatic.Volume, V: 1 L}\n  tank:    {type: pneumatic.Volume, V: 2 L}",
     6, ["given twice"]),
    ("  - [orifice.b, tank.a]\n", "", 4, ["required port 'orifice.b'"]),
    ("simulation: {t_end: 0.05 s}", "simulation: {t_ned: 0.05 s}", 9,
     ["unknown simulation setting", "t_end"]),
]


@pytest.mark.parametrize("old, new, line, words", CASES)
def test_bad_input(tmp_path, capsys, old, new, line, words):
    assert old in GOOD
    code, out, err, path = run(tmp_path, GOOD.replace(old, new), capsys)
    assert code == 2
    assert "Traceback" not in err
    assert f"{path}:{line}:" in err, err
    for w in words:
        assert w in err, err


def test_two_volumes_in_one_node_merge(tmp_path, capsys):
    """Two Volumes in one node are one well-mixed volume (the node rule): check says so."""
    text = GOOD.replace("  - [orifice.b, tank.a]",
                        "  - [orifice.b, tank.a, tank2.a]").replace(
        "  tank:    {type: pneumatic.Volume, V: 1 L}",
        "  tank:    {type: pneumatic.Volume, V: 1 L}\n  tank2:   {type: pneumatic.Volume, V: 1 L}")
    code, out, _, path = run(tmp_path, text, capsys)
    assert code == 0
    assert f"{path}:9: node orifice.b–tank.a–tank2.a: two storages; tank2" in out
    assert "merged into tank.a" in out


def test_a_volume_at_a_source_is_two_storages(tmp_path, capsys):
    """A source and a Volume in one node cannot merge: an error naming both, with a hint."""
    text = GOOD.replace("  - [supply.port, orifice.a]",
                        "  - [supply.port, orifice.a, tank2.a]").replace(
        "  tank:    {type: pneumatic.Volume, V: 1 L}",
        "  tank:    {type: pneumatic.Volume, V: 1 L}\n  tank2:   {type: pneumatic.Volume, V: 1 L}")
    code, _, err, path = run(tmp_path, text, capsys)
    assert code == 2
    assert "two storages" in err and "supply.port" in err and "tank2.a" in err
    assert "restriction" in err and f"{path}:8:" in err


def test_ports_of_different_domains(tmp_path, capsys):
    text = GOOD + "  - [tank.b, mass.flange]\n" if False else GOOD.replace(
        "connections:", "  mass: {type: mechanical.Mass, m: 1 kg}\nconnections:").replace(
        "  - [orifice.b, tank.a]", "  - [orifice.b, tank.a]\n  - [tank.b, mass.flange]")
    code, _, err, path = run(tmp_path, text, capsys)
    assert code == 2 and "different domains" in err and f"{path}:10:" in err


def test_missing_and_failing_imports(tmp_path, capsys):
    code, _, err, path = run(tmp_path, "imports: [nothere.py]\n" + GOOD, capsys)
    assert code == 2 and "nothere.py" in err and "not found" in err and f"{path}:1:" in err
    (tmp_path / "broken.py").write_text("raise ValueError('bad parts file')\n")
    code, _, err, path = run(tmp_path, "imports: [broken.py]\n" + GOOD, capsys)
    assert code == 2 and "bad parts file" in err and "ValueError" in err


def test_missing_netlist_file(tmp_path, capsys):
    code = main(["check", str(tmp_path / "nope.yaml")])
    err = capsys.readouterr().err
    assert code == 2 and "not found" in err and "Traceback" not in err


def test_undefined_netlist_parameter(tmp_path, capsys):
    code, _, err, path = run(tmp_path, GOOD.replace("p: 8 bar", "p: $p_supply"), capsys)
    assert code == 2 and "$p_supply" in err and f"{path}:3:" in err


def test_bad_set_and_output_kept_on_failure(tmp_path, capsys):
    out_csv = tmp_path / "out.csv"
    out_csv.write_text("old results\n")
    code, _, err, _ = run(tmp_path, GOOD, capsys, "--set", "tank.V=-1", "-o", str(out_csv),
                          command="simulate")
    assert code == 2 and "lower bound" in err
    assert out_csv.read_text() == "old results\n"
    code, _, err, _ = run(tmp_path, GOOD, capsys, "--set", "tank.VV=1", command="simulate")
    assert code == 2 and "did you mean 'tank.V'" in err


def test_simulate_writes_csv(tmp_path, capsys):
    out_csv = tmp_path / "out.csv"
    code, out, err, _ = run(tmp_path, GOOD, capsys, "-o", str(out_csv), "--set",
                            "supply.p=6 bar", command="simulate")
    assert code == 0, err
    header = out_csv.read_text().splitlines()[0].split(",")
    assert header[0] == "time" and "tank.p" in header
    assert "simulated 0.05 s" in out


def test_structurally_singular_system(tmp_path, capsys):
    text = """\
    components:
      push: {type: mechanical.Force, F: 10 N}
      pull: {type: mechanical.Force, F: -10 N}
    connections:
      - [push.flange, pull.flange]
    """
    code, _, err, path = run(tmp_path, text, capsys)
    assert code == 2 and "structurally singular" in err
    assert "pull.flange.x" in err and f"{path}:3:" in err


@pytest.mark.parametrize("value, words", [
    ("$k *", ["cannot read the expression"]),
    ("$k.real", ["only numbers"]),
    ("$k / ($k - 1)", ["cannot be evaluated", "division by zero"]),
])
def test_bad_parameter_expressions(tmp_path, capsys, value, words):
    text = "parameters: {k: 1}\n" + GOOD.replace("cd: 0.82}", f"cd: {value}}}")
    code, _, err, path = run(tmp_path, text, capsys)
    assert code == 2 and "Traceback" not in err and f"{path}:5:" in err, err
    for w in words:
        assert w in err, err


def test_unknown_record_name_and_bad_t_end(tmp_path, capsys):
    code, _, err, path = run(tmp_path, GOOD + "record: [tank.pp]\n", capsys)
    assert code == 2 and f"{path}:10:" in err and "did you mean 'tank.p'" in err
    code, _, err, path = run(tmp_path, GOOD.replace("t_end: 0.05 s", "t_end: -1 s"), capsys,
                             command="simulate")
    assert code == 2 and f"{path}:9:" in err and "must be positive" in err
    code, _, err, _ = run(tmp_path, GOOD, capsys, "--t-end", "-2", command="simulate")
    assert code == 2 and "--t-end" in err


def test_sweep_value_with_a_bad_unit_stops_before_any_run(tmp_path, capsys):
    code, out, err, _ = run(tmp_path, GOOD, capsys, "--vary", "supply.p=6 bar,7 m",
                            command="sweep")
    assert code == 2 and "supply.p" in err and "dimension" in err and "Traceback" not in err
