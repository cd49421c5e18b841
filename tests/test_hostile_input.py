"""Regression tests for the hostile input of issue 10 (front end): each case is one
example of the issue, named after it. The contract checked for every case: exit 2, every
line of stderr a well-formed ``FILE:LINE: ... what (hint)`` problem naming the expected
line and words, no traceback, within a few seconds (a SIGALRM turns a hang into a failure),
and the netlist file unchanged."""
import re
import signal
import textwrap
from pathlib import Path

import pytest

from sepp_net import guard
from sepp_net.cli import main
from test_cli_errors import GOOD

TANK = GOOD      # the tank of test_cli_errors: supply, orifice, 1 L volume
P_LINE, CD_LINE, V_LINE, SIM_LINE = 3, 4, 5, 9


def sub(old, new):
    assert old in TANK
    return TANK.replace(old, new)


def laughs(levels=9):
    """The 'billion laughs': 10 aliases of 10 aliases of ... (10**9 values expanded)."""
    lines = ["lol0: &l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"lol{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 10) + "]"
              for i in range(1, levels + 1)]
    return "\n".join(lines) + "\n"


# (case id = the example, netlist text, extra CLI args, line, words in the message)
CASES = [
    # tracebacks in units
    ("quantity 1/0 bar", sub("p: 8 bar", "p: 1/0 bar"), [], P_LINE, ["divides by zero"]),
    ("quantity '0/0'", sub("p: 8 bar", "p: '0/0'"), [], P_LINE, ["divides by zero"]),
    ("quantity 7 bar**1e10", sub("p: 8 bar", "p: 7 bar**1e10"), [], P_LINE,
     ["exponent", "larger than 12"]),
    # YAML tags and merge keys
    ("tag !!python/object/apply", sub("p: 8 bar", 'p: !!python/object/apply:os.system ["x"]'),
     [], P_LINE, ["YAML tag", "not allowed"]),
    ("tag !custom", sub("p: 8 bar", "p: !custom 8"), [], P_LINE, ["'!custom'", "not allowed"]),
    ("tag !!float abc", sub("p: 8 bar", "p: !!float abc"), [], P_LINE, ["cannot read 'abc'"]),
    ("tag !!set", sub("p: 8 bar", "p: !!set {a}"), [], P_LINE, ["'!!set'"]),
    ("merge key <<", sub("  tank:    {type: pneumatic.Volume, V: 1 L}",
                         "  tank:    {<<: {type: pneumatic.Volume}, V: 1 L}"), [], V_LINE,
     ["merge keys"]),
    # recursion
    ("recursive anchor", TANK + "record: &r [*r]\n", [], 10, ["recursive anchor"]),
    ("very deep nesting", TANK + "record: " + "[" * 5000 + "]" * 5000 + "\n", [], 10,
     ["nested more than"]),
    ("very deep nesting of mappings", TANK + "record: " + "{a: " * 3000 + "1" + "}" * 3000
     + "\n", [], 10, ["nested more than"]),
    # simulation settings
    ("t_end NaN", sub("t_end: 0.05 s", "t_end: .nan"), [], SIM_LINE, ["'t_end'", "finite"]),
    ("t_end inf", sub("t_end: 0.05 s", "t_end: .inf"), [], SIM_LINE, ["'t_end'", "finite"]),
    ("output_step NaN", sub("t_end: 0.05 s", "t_end: 1, output_step: .nan"), [], SIM_LINE,
     ["'output_step'", "finite"]),
    ("output_step inf", sub("t_end: 0.05 s", "t_end: 1, output_step: .inf s"), [], SIM_LINE,
     ["'output_step'"]),
    ("negative rtol", sub("t_end: 0.05 s", "t_end: 0.05 s, rtol: -1e-6"), [], SIM_LINE,
     ["'rtol'", "positive"]),
    ("negative atol", sub("t_end: 0.05 s", "t_end: 0.05 s, atol: -1"), [], SIM_LINE,
     ["'atol'", "positive"]),
    ("negative max_step", sub("t_end: 0.05 s", "t_end: 0.05 s, max_step: -1 ms"), [],
     SIM_LINE, ["'max_step'"]),
    ("rtol .nan hang", sub("t_end: 0.05 s", "t_end: 0.05 s, rtol: .nan"), [], SIM_LINE,
     ["'rtol'", "finite"]),
    ("grid t_end 1e12 s output_step 1e-12 s",
     sub("t_end: 0.05 s", "t_end: 1e12 s, output_step: 1e-12 s"), [], SIM_LINE,
     ["output points", str(guard.MAX_GRID_POINTS)]),
    ("simulation []", sub("simulation: {t_end: 0.05 s}", "simulation: []"), [], SIM_LINE,
     ["'simulation' must be a mapping"]),
    # imports
    ("imports [x.yaml]", "imports: [x.yaml]\n" + TANK, [], 1, ["not a Python file"]),
    # names
    ("non-UTF-8-encodable name", sub("name: tank", 'name: "tank\\udcff"'), [], 1,
     ["U+DCFF", "not a character"]),
    ("non-UTF-8-encodable component name",
     sub("  tank:    {", '  "tank\\ud800":    {'), [], V_LINE, ["U+D800"]),
    # hangs in expressions and units
    ("billion laughs", laughs() + TANK, [], 6, ["more than", "values"]),   # lol5: 1.1e6
    ("$9**9**9", "parameters: {k: 1}\n" + sub("cd: 0.82", "cd: $9**9**9"), [], CD_LINE + 1,
     ["exponent", "too large"]),
    ("$(9**9)**(9**9)", "parameters: {k: 1}\n" + sub("cd: 0.82", "cd: $k*(9**9)**(9**9)"),
     [], CD_LINE + 1, ["exponent", "too large"]),
    ("unit '7 m^(9**9**9)'", sub("p: 8 bar", "p: '7 m^(9**9**9)'"), [], P_LINE,
     ["unit exponent must be a number"]),
    # garbage accepted
    ("supply.p: .nan", sub("p: 8 bar", "p: .nan"), [], P_LINE, ["'p'", "nan", "finite"]),
    ("m: .inf", sub("V: 1 L", "V: .inf"), [], V_LINE, ["'V'", "inf", "finite"]),
    ("r: 1e400", sub("V: 1 L", "V: 1e400"), [], V_LINE, ["'V'", "finite"]),
    ("r: 1e400 m^3", sub("V: 1 L", "V: 1e400 m^3"), [], V_LINE, ["'V'", "finite"]),
    ("huge integer", sub("V: 1 L", "V: 1" + "0" * 400), [], V_LINE, ["out of range"]),
    ("netlist parameter .nan", "parameters: {k: .nan}\n" + TANK, [], 1,
     ["netlist parameter 'k'", "finite"]),
    ("$expression overflowing to inf", "parameters: {k: 1e300}\n" + sub("V: 1 L", "V: $k * $k"),
     [], V_LINE + 1, ["'V'", "finite"]),
    ("output alias 'x,y'", TANK + "outputs: {'x,y': tank.p}\n", [], 10, ["'x,y'", "not a name"]),
    ("output alias x\\ny", TANK + 'outputs: {"x\\ny": tank.p}\n', [], 10, ["not a name"]),
    ("output alias time", TANK + "outputs: {time: tank.p}\n", [], 10, ["'time'"]),
    ("parent parameter axis__kp", "parameters: {axis__kp: 3}\n" + TANK, [], 1, ["'__'"]),
    ("component name with a comma", sub("  tank:    {", "  'ta,nk':    {"), [], V_LINE,
     ["not a name"]),
    # misplaced or mistyped sections
    ("ports []", TANK + "ports: [tank.a]\n", [], 10, ["'ports' must be a mapping"]),
    ("record of mappings", TANK + "record: [{a: 1}]\n", [], 10, ["must be a text"]),
    ("outputs target list", TANK + "outputs: {p: [tank.p]}\n", [], 10, ["must be a text"]),
    ("name list", sub("name: tank", "name: [tank]"), [], 1, ["'name' must be a text"]),
    # messages: object reprs, two lines, FILE:?
    ("type list prints Node reprs", sub("type: pneumatic.Orifice", "type: [a, b]"), [],
     CD_LINE, ["'type' must be a text"]),
    ("connection end list prints Node reprs", sub("[orifice.b, tank.a]", "[[orifice.b], tank.a]"),
     [], 8, ["not of the form component.port"]),
    ("type with a newline spans two lines", sub("type: pneumatic.Orifice",
                                                'type: "pneumatic.Ori\\nfice"'), [], CD_LINE,
     ["unknown component type"]),
]


@pytest.fixture
def alarm():
    """Fail (instead of hanging) if a case takes more than 20 s."""
    def on_alarm(*_):
        raise TimeoutError("the case hangs")
    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(20)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


def run(tmp_path, capsys, text, command, *args):
    path = tmp_path / "net.yaml"
    path.write_text(text)
    before = path.read_bytes()
    code = main([command, str(path), *args])
    cap = capsys.readouterr()
    assert path.read_bytes() == before
    return code, cap.out, cap.err, str(path)


def assert_problems(err, path, line, words):
    """Every stderr line is 'FILE:LINE: what'; the first names ``line`` and ``words``."""
    lines = err.rstrip("\n").split("\n")
    assert lines and "Traceback" not in err, err
    for ln in lines:
        assert re.match(rf"{re.escape(path)}:\d+: \S", ln), ln
    assert lines[0].startswith(f"{path}:{line}: "), err
    for w in words:
        assert w in err, err


@pytest.mark.parametrize("command", ["check", "simulate"])
@pytest.mark.parametrize("text, args, line, words",
                         [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_hostile_netlist(tmp_path, capsys, alarm, command, text, args, line, words):
    extra = ["--t-end", "0.01"] if command == "simulate" else []
    code, _, err, path = run(tmp_path, capsys, text, command, *extra, *args)
    assert code == 2, err
    assert_problems(err, path, line, words)


def test_invalid_utf8_names_its_line(tmp_path, capsys):
    """A byte that is not UTF-8 is reported at its line, not as FILE:?."""
    path = tmp_path / "net.yaml"
    path.write_bytes(TANK.encode().replace(b"8 bar", b"8 b\xffar"))
    assert main(["check", str(path)]) == 2
    assert_problems(capsys.readouterr().err, str(path), P_LINE, ["0xff", "UTF-8"])


def test_file_size_limit(tmp_path, capsys, monkeypatch):
    """A file above MAX_FILE_BYTES is refused at line 1 without being parsed."""
    monkeypatch.setattr(guard, "MAX_FILE_BYTES", 100)
    code, _, err, path = run(tmp_path, capsys, TANK, "check")
    assert code == 2
    assert_problems(err, path, 1, ["larger than"])


@pytest.mark.parametrize("setting, words", [
    (["--set", "supply.p=nan"], ["supply.p", "nan", "finite"]),
    (["--set", "supply.p=inf"], ["supply.p", "finite"]),
    (["--set", "tank.V=1e400"], ["tank.V", "finite"]),
    (["--set", "supply.p=1/0 bar"], ["divides by zero"]),
    (["--t-end", "nan"], ["--t-end", "finite"]),
    (["--t-end", "inf"], ["--t-end", "finite"]),
], ids=["--set nan", "--set inf", "--set 1e400", "--set 1/0 bar", "--t-end nan",
        "--t-end inf"])
def test_hostile_run_values_are_input_errors(tmp_path, capsys, alarm, setting, words):
    """NaN/inf run values are exit 2 naming the parameter (not exit 3 'tighter rtol')."""
    code, _, err, _ = run(tmp_path, capsys, TANK, "simulate", *setting)
    assert code == 2 and "Traceback" not in err and "rtol" not in err, err
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err, err


def test_set_value_out_of_bounds_does_not_blame_the_netlist_line(tmp_path, capsys):
    code, _, err, path = run(tmp_path, capsys, TANK, "simulate", "--set", "tank.V=-1")
    assert code == 2 and "tank.V" in err and "set for this run" in err
    assert f"{path}:{V_LINE}:" not in err


@pytest.mark.parametrize("kw, words", [
    ({"params": {"tank.V": float("nan")}}, ["tank.V", "finite"]),
    ({"params": {"supply.p": float("inf")}}, ["supply.p", "finite"]),
    ({"rtol": -1.0}, ["rtol", "positive"]),
    ({"atol": float("nan")}, ["atol", "finite"]),
    ({"t_end": 1e12, "output_step": 1e-12}, ["output points"]),
    ({"t_grid": [0.0, float("nan")]}, ["finite"]),
], ids=["params= nan", "params= inf", "rtol=-1", "atol=nan", "grid 1e24 points",
        "t_grid nan"])
def test_api_run_values_are_netlist_errors(tmp_path, kw, words):
    from sepp_net import NetlistError, compile, load
    path = tmp_path / "net.yaml"
    path.write_text(TANK)
    model = compile(load(path))
    with pytest.raises(NetlistError) as info:
        model.simulate(**kw)
    for w in words:
        assert w in str(info.value)


def test_nan_parameter_that_used_to_fail_in_the_solver_is_exit_2(tmp_path, capsys):
    """A NaN parameter of the solver-failure test stand: exit 2 before IDAS runs."""
    code, _, err, path = run(tmp_path, capsys, sub("area: 7.3 mm^2", "area: .nan"),
                             "simulate")
    assert code == 2 and "rtol" not in err
    assert_problems(err, path, CD_LINE, ["'area'", "finite"])


def test_plain_anchors_and_aliases_still_work(tmp_path, capsys):
    """Anchors and aliases within the budget are ordinary YAML: a shared value."""
    text = sub("area: 7.3 mm^2", "area: &a 7.3 mm^2").replace(
        "  tank:    {type: pneumatic.Volume, V: 1 L}",
        "  tank:    {type: pneumatic.Volume, V: 1 L}\n"
        "  orifice2: {type: pneumatic.Orifice, area: *a}\n"
        "  tank2:   {type: pneumatic.Volume, V: 1 L}").replace(
        "  - [orifice.b, tank.a]", "  - [orifice.b, tank.a, orifice2.a]\n  - [orifice2.b, tank2.a]")
    code, out, err, _ = run(tmp_path, capsys, text, "check")
    assert code == 0, err


# -- imports ------------------------------------------------------------------------------
PARTS = "import sepp_net  # noqa: F401 - a parts file; running it is the point\n"


def _write_parts(path: Path):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(PARTS)
    return path


def test_imports_inside_the_folder_are_listed(tmp_path, capsys):
    _write_parts(tmp_path / "parts.py")
    code, out, err, _ = run(tmp_path, capsys, "imports: [parts.py]\n" + TANK, "check")
    assert code == 0, err
    runs = [ln for ln in out.splitlines() if "runs code from" in ln]
    assert len(runs) == 1 and str((tmp_path / "parts.py").resolve()) in runs[0]
    assert "outside" not in runs[0]


@pytest.mark.parametrize("how", ["absolute", "dotdot"])
def test_imports_outside_the_folder_run_and_check_says_so(tmp_path, capsys, how):
    """The rule: relative to the netlist's folder; absolute and '..' paths are allowed
    (shared parts files) and 'sepp-net check' lists them as code run from outside."""
    parts = _write_parts(tmp_path / "common_parts" / "parts.py")
    net_dir = tmp_path / "project"
    net_dir.mkdir()
    ref = str(parts) if how == "absolute" else "../common_parts/parts.py"
    code, out, err, _ = run(net_dir, capsys, f"imports: ['{ref}']\n" + TANK, "check")
    assert code == 0, err
    assert f"runs code from {parts.resolve()} (outside the netlist's folder)" in out


def test_imports_of_a_subsystem_are_listed_too(tmp_path, capsys):
    parts = _write_parts(tmp_path / "elsewhere" / "sub_parts.py")
    sub_dir = tmp_path / "lib"
    sub_dir.mkdir()
    sub_net = textwrap.dedent("""\
        imports: ['../elsewhere/sub_parts.py']
        components:
          tank: {type: pneumatic.Volume, V: 1 L}
        ports: {a: tank.a}
        """)
    (sub_dir / "tankfile.yaml").write_text(sub_net)
    parent = TANK.replace("  tank:    {type: pneumatic.Volume, V: 1 L}",
                          "  tank:    {type: subsystem, file: lib/tankfile.yaml}")
    code, out, err, _ = run(tmp_path, capsys, parent, "check")
    assert code == 0, err
    assert f"runs code from {parts.resolve()} (outside the netlist's folder)" in out


def test_import_raising_system_exit_is_reported(tmp_path, capsys):
    (tmp_path / "bye.py").write_text("raise SystemExit(5)\n")
    code, _, err, path = run(tmp_path, capsys, "imports: [bye.py]\n" + TANK, "check")
    assert code == 2
    assert_problems(err, path, 1, ["SystemExit"])


def test_solver_failure_is_one_line(tmp_path, capsys):
    """Found by the fuzz suite: a spool of 8e7 Hz makes IDAS's initial-condition Newton fail,
    and SUNDIALS printed 'Newton/Linesearch algorithm failed to converge.' twice before the
    solver-failure line. Exit 3 is one line."""
    shipped = Path(__file__).resolve().parent.parent / "netlists" / "open_loop_cc_square.yaml"
    text = shipped.read_text().replace("f_n: 80 Hz", "f_n: 8e7 Hz")
    code, _, err, _ = run(tmp_path, capsys, text, "simulate", "--t-end", "0.005")
    assert code == 3
    assert len(err.strip().splitlines()) == 1 and err.startswith("sepp-net: solver failure:")
