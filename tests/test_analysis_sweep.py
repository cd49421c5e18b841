"""Sweeps: closed-form metrics per run, process backends equal to serial, one compile per
worker at most, failures as rows, the CLI table."""
import csv
import math
import sys

import numpy as np
import pytest
from scipy.optimize import brentq

import sepp_net
from sepp_net.analysis import Table, expand_grid, sweep
from sepp_net.analysis._common import Progress
from sepp_net.cli import main

from test_analysis_parts import MSD_YAML, msd, write_yaml

GRID = {"sd.k": [25.0, 100.0, 400.0], "F0": [1.0, 3.0]}


@pytest.fixture(scope="module")
def model():
    return sepp_net.compile(msd(d=4.0, t_step=0.1))


def closed_form(k, d=4.0):
    """Step response of 1/(s² + d s + k), normalised: overshoot %, T63."""
    wn = math.sqrt(k)
    zeta = d / (2 * wn)
    wd = wn * math.sqrt(1 - zeta ** 2)
    y = lambda t: 1 - math.exp(-zeta * wn * t) * (math.cos(wd * t)  # noqa: E731
                                                  + zeta * wn / wd * math.sin(wd * t))
    t63 = brentq(lambda t: y(t) - 0.632, 1e-9, math.pi / wd)
    return 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)), t63


def test_serial_sweep_rows_match_the_closed_form(model):
    table = sweep(model, GRID, output="x", y_ref="$F0 / 100", t_end=5.0, progress=False)
    assert isinstance(table, Table) and len(table) == 6
    assert table.columns == ["sd.k", "F0", "T63", "T90", "Td", "Ts", "overshoot", "final",
                             "ss_error"]
    assert [(r["sd.k"], r["F0"]) for r in table] == [(k, f) for k in GRID["sd.k"]
                                                      for f in GRID["F0"]]
    for row in table:
        over, t63 = closed_form(row["sd.k"])
        assert row["overshoot"] == pytest.approx(over, rel=2e-3)
        assert row["T63"] == pytest.approx(t63, rel=2e-3)
        assert row["final"] == pytest.approx(row["F0"] / row["sd.k"], rel=1e-4)
        assert row["ss_error"] == pytest.approx(row["F0"] / 100 - row["F0"] / row["sd.k"],
                                                abs=1e-5)
    assert table.meta["backend"] == "serial" and not table.failures


def test_two_forked_processes_return_the_serial_numbers_without_compiling(model):
    serial = sweep(model, GRID, output="x", t_end=5.0, progress=False)
    par = sweep(model, GRID, output="x", t_end=5.0, jobs=2, progress=False)
    assert par.meta["backend"] == "processes" and par.meta["transport"] == "fork"
    assert par.to_csv() == serial.to_csv()
    assert set(par.meta["compiles"].values()) == {0}           # the model is inherited
    assert all(pid != serial.meta["pids"][0] for pid in par.meta["pids"])


@pytest.mark.slow
def test_spawned_workers_compile_once_each(model):
    grid = {"sd.k": [25.0, 100.0, 400.0, 50.0]}
    serial = sweep(model, grid, output="x", t_end=2.0, progress=False)
    par = sweep(model, grid, output="x", t_end=2.0, jobs=2, transport="pickle",
                progress=False)
    assert par.meta["transport"] == "pickle"
    assert par.to_csv() == serial.to_csv()
    assert all(n == 1 for n in par.meta["compiles"].values())
    assert 1 <= len(par.meta["compiles"]) <= 2


def test_failed_runs_are_rows_with_their_error(model):
    table = sweep(model, [{"mass.m": -1.0}, {"mass.m": 2.0}], output="x", t_end=1.0,
                  progress=False)
    bad, good = table
    assert "lower bound" in bad["error"] and math.isnan(bad["T63"])
    assert "error" not in good and good["T63"] > 0
    text = table.to_csv()
    assert text.splitlines()[0].endswith(",ss_error,error")
    assert len(table.failures) == 1


def test_unknown_parameters_and_outputs_stop_before_running(model):
    with pytest.raises(sepp_net.NetlistError, match="did you mean 'sd.k'"):
        sweep(model, {"sd.kk": [1.0]})
    with pytest.raises(sepp_net.NetlistError, match="unknown output"):
        sweep(model, {"sd.k": [1.0]}, output="xx")


def test_custom_metrics_lists_of_dicts_and_units(model):
    def peak(res):
        return {"peak": float(np.max(res["x"]))}
    peak.names = ("peak",)
    table = sweep(model, [{"sd.k": "100 N/m"}, {"sd.k": 400.0, "F0": 2.0}], metrics=peak,
                  t_end=2.0, progress=False)
    assert table.columns == ["sd.k", "F0", "peak"]
    assert table[0]["peak"] == pytest.approx(0.01 * (1 + closed_form(100)[0] / 100), rel=1e-3)
    assert table.column("peak").shape == (2,)


def test_grid_expansion_order():
    assert expand_grid({"a": [1, 2], "b": [3, 4]}) == [
        {"a": 1, "b": 3}, {"a": 1, "b": 4}, {"a": 2, "b": 3}, {"a": 2, "b": 4}]
    assert expand_grid({"a": 5}) == [{"a": 5}]
    with pytest.raises(TypeError):
        expand_grid([1, 2])


def test_dask_backend_without_dask_says_how_to_install(model, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(ImportError, match=r"sepp-net\[dask\]"):
        sweep(model, {"sd.k": [100.0]}, backend="dask", progress=False)


@pytest.mark.slow
def test_dask_local_cluster_equals_serial(model):
    pytest.importorskip("dask.distributed")
    serial = sweep(model, GRID, output="x", t_end=2.0, progress=False)
    par = sweep(model, GRID, output="x", t_end=2.0, jobs=2, backend="dask", progress=False)
    assert par.to_csv() == serial.to_csv()
    assert all(n == 1 for n in par.meta["compiles"].values())


def test_progress_without_tqdm_writes_a_counter(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    bar = Progress(3, "sweep", enabled=True)
    for _ in range(3):
        bar.update()
    bar.close()
    assert "3/3 runs" in capsys.readouterr().err
    quiet = Progress(3, "sweep")              # stderr is not a terminal under pytest
    assert not quiet.enabled


def test_cli_sweep_writes_the_table_and_figure(tmp_path, capsys):
    net = write_yaml(tmp_path, MSD_YAML)
    out, fig = tmp_path / "table.csv", tmp_path / "sweep.png"
    code = main(["sweep", str(net), "--vary", "sd.k=25,100", "--vary", "F0=1:2:2",
                 "--metric", "x", "--ref", "$F0/100", "--jobs", "2", "-o", str(out),
                 "--plot", str(fig)])
    assert code == 0, capsys.readouterr().err
    rows = list(csv.reader(out.open()))
    assert rows[0] == ["sd.k", "F0", "T63", "T90", "Td", "Ts", "overshoot", "final",
                       "ss_error"]
    assert len(rows) == 5
    assert float(rows[3][0]) == 100 and float(rows[3][1]) == 1.0
    assert float(rows[3][8]) == pytest.approx(0.0, abs=1e-5)      # k = 100: no error
    assert fig.stat().st_size > 10_000
    assert "4 runs" in capsys.readouterr().out


def test_cli_sweep_mistakes_exit_2(tmp_path, capsys):
    net = write_yaml(tmp_path, MSD_YAML)
    assert main(["sweep", str(net), "--vary", "sd.kk=1,2"]) == 2
    assert "did you mean 'sd.k'" in capsys.readouterr().err
    assert main(["sweep", str(net)]) == 2
    assert main(["sweep", str(net), "--vary", "kp"]) == 2
    assert main(["sweep", str(net), "--vary", "F0=1", "--metric", "nope"]) == 2


def test_workers_that_cannot_build_the_model_fail_fast(model):
    """A metric that spawned processes cannot unpickle: a clear error, no hang."""
    with pytest.raises(ValueError, match="cannot be sent"):
        sweep(model, {"sd.k": [1.0, 2.0]}, metrics=lambda res: {"a": 1.0}, jobs=2,
              transport="pickle", progress=False)


def test_spawned_workers_from_the_netlist_file(tmp_path):
    net = write_yaml(tmp_path, MSD_YAML)
    m = sepp_net.compile(sepp_net.load(net))
    grid = {"sd.k": [25.0, 100.0]}
    serial = sweep(m, grid, t_end=1.0, progress=False)
    par = sweep(m, grid, t_end=1.0, jobs=2, transport="path", progress=False)
    assert par.meta["transport"] == "path" and par.to_csv() == serial.to_csv()
    assert all(n == 1 for n in par.meta["compiles"].values())


def test_table_as_a_dataframe(model):
    pd = pytest.importorskip("pandas")
    table = sweep(model, {"sd.k": [100.0, 400.0]}, t_end=1.0, progress=False)
    df = table.to_dataframe()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == table.columns
