"""Command-line arguments: every misuse is exit 2 with one line, ``sepp-net: --flag: what``,
before any run, never a traceback, a hang or a MemoryError; limits are stated.

No closed form here: each case is a contract (exit status, the flag named, one line).
"""
import time

import pytest

import sepp_net.simulate
from sepp_net.cli.analysis import MAX_FREQUENCIES
from sepp_net.cli.sweep import MAX_RUNS
from sepp_net.cli import main
from test_cli_errors import GOOD

TANK = "parameters: {kp: 2}\n" + GOOD + "outputs: {p: tank.p}\n"


@pytest.fixture
def net(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tank.yaml").write_text(TANK)
    return tmp_path / "tank.yaml"


def run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


BODE = ["bode", "tank.yaml", "--input", "supply.p", "--y", "p"]
STATIC = ["static", "tank.yaml", "--input", "supply.p", "--y", "p", "--range", "6e5:8e5"]
SWEEP = ["sweep", "tank.yaml", "--vary", "supply.p=7 bar,8 bar"]

CASES = [
    # (argv, words the one line must contain)
    (SWEEP + ["--jobs", "0"], ["--jobs", "0", "1..1024"]),
    (BODE + ["--method", "sweep", "--jobs", "-3"], ["--jobs", "1..1024"]),
    (["diagnose", "tank.yaml", "--data", "d.csv", "--jobs", "0"], ["--jobs"]),
    (["diagnose", "tank.yaml", "--data", "d.csv", "--max-effects", "-1"], ["--max-effects"]),
    (["sweep", "tank.yaml", "--vary", "kp=1:2:3:4"], ["--vary kp=1:2:3:4", "A:B:N"]),
    (["sweep", "tank.yaml", "--vary", "kp=1:2:100000000"], ["--vary", f"1..{MAX_RUNS}"]),
    (["sweep", "tank.yaml", "--vary", "kp=1:2:1000", "--vary", "supply.p=1:2:1000"],
     ["1000000 runs", f"limit of {MAX_RUNS}"]),
    (["sweep", "tank.yaml", "--vary", "kp=1,nan"], ["--vary kp=1,nan", "not a finite"]),
    (["sweep", "tank.yaml", "--vary", "kp=1:inf:3"], ["--vary", "inf", "not a finite"]),
    (["sweep", "tank.yaml", "--vary", "kp=1,2", "--vary", "kp=3"], ["varied twice"]),
    (["sweep", "tank.yaml", "--vary", "=1,2"], ["--vary =1,2", "NAME="]),
    (SWEEP + ["--t-end", "-1"], ["--t-end", "-1", "positive"]),
    (["simulate", "tank.yaml", "--t-end", "nan"], ["--t-end", "nan", "finite"]),
    (["simulate", "tank.yaml", "--t-end", "inf"], ["--t-end", "finite"]),
    (["simulate", "tank.yaml", "--t-end", "0"], ["--t-end", "positive"]),
    (BODE + ["--points", "1000000000"], ["--points", f"1..{MAX_FREQUENCIES}"]),
    (BODE + ["--points", "0"], ["--points"]),
    (BODE + ["--f-min", "nan"], ["--f-min", "finite"]),
    (BODE + ["--f-max", "-1"], ["--f-max", "positive"]),
    (BODE + ["--f-min", "5", "--f-max", "1"], ["--f-min 5", "below --f-max 1"]),
    (BODE + ["--method", "sweep", "--amplitude=-inf"], ["--amplitude", "finite"]),
    (STATIC[:-1] + ["0:inf"], ["--range 0:inf", "finite"]),
    (STATIC[:-1] + ["3:3"], ["--range 3:3", "differ"]),
    (STATIC + ["--period", "inf"], ["--period", "finite"]),
    (STATIC + ["--cycles", "100000000"], ["--cycles", "1..1000"]),
    (["steady", "tank.yaml", "--t", "nan"], ["--t", "finite"]),
    (["steady", "tank.yaml", "--t", "-1"], ["--t", ">= 0"]),
    (["simulate", "tank.yaml", "--set", "kp=nan"], ["--set kp=nan", "not a finite"]),
    (["simulate", "tank.yaml", "--set", "kp=inf"], ["--set kp=inf", "not a finite"]),
    (["simulate", "tank.yaml", "--set", "kp=1e400"], ["--set kp=1e400", "not a finite"]),
    (["simulate", "tank.yaml", "--set", "kp"], ["--set kp", "NAME=VALUE"]),
    (["simulate", "tank.yaml", "--set", "kp="], ["--set kp=", "NAME=VALUE"]),
    (SWEEP + ["--set", "kp=-inf"], ["--set kp=-inf"]),
    (BODE + ["--set", "supply.p=nan"], ["--set supply.p=nan"]),
    (["simulate", "tank.yaml", "--set", "supply.p=6 m"], ["--set supply.p=6 m", "dimension"]),
    (["simulate", "tank.yaml", "--set", "tank.V=-1"], ["--set tank.V=-1", "lower bound"]),
    (["steady", "tank.yaml", "--set", "supply.p=1e400 bar"], ["--set supply.p=1e400 bar"]),
    (["simulate", "tank.yaml", "--set", "tank.VV=1"], ["--set tank.VV=1", "tank.V"]),
    (["sweep", "tank.yaml", "--vary", "supply.pp=1,2"], ["--vary supply.pp=1,2",
                                                         "did you mean 'supply.p'"]),
    (["sweep", "tank.yaml", "--vary", "supply.p=6 bar,7 m"], ["--vary", "dimension"]),
    (SWEEP + ["--metric", "pp"], ["--metric pp", "did you mean 'p'"]),
    (["bode", "tank.yaml", "--input", "supply.pp", "--y", "p"], ["--input supply.pp"]),
    (["bode", "tank.yaml", "--input", "supply.p", "--y", "pp"], ["--y pp", "'p'"]),
    (["static", "tank.yaml", "--input", "kpp", "--y", "p", "--range", "1:2"],
     ["--input kpp", "did you mean 'kp'"]),
    (["bode", "tank.yaml", "--input", "supply.p"], ["required", "--y"]),
    (BODE[:-1] + ["p,p"], ["--y p,p", "one output"]),
    (["bode", "tank.yaml", "--input", "supply.p", "--y", ","], ["--y", "names separated"]),
    (["simulate", "tank.yaml", "--plot", "f.png", "--y", "p,nope"], ["--y nope"]),
    (["effects", "--json"], ["--json", "expected one argument"]),
    (["sweep", "tank.yaml", "--no-progress"], ["unrecognized", "--no-progress"]),
    (["export", "tank.yaml", "-o", "m.fmu", "--fmu", "n.fmu"], ["unrecognized", "--fmu"]),
    (["simulate", "tank.yaml", "--units"], ["unrecognized", "--units"]),
    (["simulate", "tank.yaml", "--frobnicate"], ["unrecognized", "--frobnicate"]),
]


@pytest.mark.parametrize("argv, words", CASES, ids=[" ".join(c[0][:1] + c[0][-2:])
                                                     for c in CASES])
def test_a_bad_argument_is_one_line_and_exit_2_before_any_run(net, capsys, monkeypatch,
                                                              argv, words):
    monkeypatch.setattr(sepp_net.simulate.Model, "simulate",
                        lambda *a, **k: pytest.fail("ran before refusing the arguments"))
    t0 = time.perf_counter()
    code, out, err = run(capsys, *argv)
    assert time.perf_counter() - t0 < 10          # no hang, no petabyte grid
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sepp-net: "), err
    assert "Traceback" not in err and "tank.yaml:" not in err   # not blamed on a line
    for w in words:
        assert w in lines[0], lines[0]


def test_a_set_mistake_is_not_blamed_on_the_netlist_but_a_netlist_mistake_is(net, capsys):
    """The netlist is checked without overrides first: its own mistake keeps its
    FILE:LINE, a --set mistake names the --set item."""
    net.write_text(TANK.replace("V: 1 L", "V: -1 L"))
    code, _, err = run(capsys, "simulate", "tank.yaml", "--set", "supply.p=6 bar")
    assert code == 2 and "tank.yaml:6:" in err and "--set" not in err, err


PLOT_CSVS = [
    ("time,x\n0,1\n0.1,nan\n0.2,3\n", "tank.csv:3:", "NaN"),
    ("time,x\n0,1\n0.2,2\n0.1,3\n", "tank.csv:4:", "goes backwards"),
    ("time,x\n0,1\n0.1,2\n0.1,3\n", "tank.csv:4:", "repeats"),
    ("time,x,x\n0,1,1\n0.1,2,2\n", "tank.csv:1:", "appears twice"),
    ("time,x\n0,1\n0.1,abc\n", "tank.csv:3:", "not a number"),
    ("x,y\n0,1\n1,2\n", "tank.csv:1:", "no 'time' column"),
]


@pytest.mark.parametrize("text, where, words", PLOT_CSVS)
def test_plot_rejects_what_diagnose_rejects(net, capsys, text, where, words):
    """plot reads its CSV with the measured-data reader: NaN rows, time going
    backwards or repeating, duplicate columns are exit 2 with FILE:LINE."""
    (net.parent / "tank.csv").write_text(text)
    code, _, err = run(capsys, "plot", "tank.csv", "-o", "fig.png")
    assert code == 2 and where in err and words in err and err.count("\n") == 1, err
    assert not (net.parent / "fig.png").exists()


def test_plot_accepts_a_result_csv_and_a_negative_start(net, capsys):
    """A CSV that starts before t = 0 is still plotted (only diagnose needs t >= 0)."""
    (net.parent / "r.csv").write_text("time,x,pA\n-0.1,0,1e5\n0,0.1,2e5\n0.1,0.2,3e5\n")
    code, out, err = run(capsys, "plot", "r.csv", "-o", "fig.svg")
    assert code == 0, err
    assert "wrote fig.svg" in out and (net.parent / "fig.svg").read_text().count("<svg")


def test_help_is_exit_0(capsys):
    code, out, _ = run(capsys, "sweep", "--help")
    assert code == 0 and f"at most {MAX_RUNS} runs" in out


def test_a_newline_in_a_set_value_stays_on_one_line(net, capsys):
    """`--set $'nosuch=a\\nb'` (found by the slow fuzz run): the message is one line with
    the newline escaped, not a second line 'b: unknown parameter ...' that names no file."""
    code, _, err = run(capsys, "simulate", net, "--set", "nosuch=a\nb", "-o", "out.csv")
    assert code == 2
    assert err.count("\n") == 1 and "nosuch=a\\nb" in err and "unknown parameter" in err
