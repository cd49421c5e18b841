"""One CSV reader (sepp_net/csvdata.py) behind ``Result.from_csv``, for results and
measured data alike.

Invariants checked: a result written by ``to_csv`` reads back to its 10 written digits
with its SI units and events; a header unit converts to SI and names the SI unit (mm ->
m, degC -> K, barg -> Pa absolute); ``meta`` says where the data came from; the
diagnosis' view (``measured``) moves a late or negative clock to t = 0 and keeps a
result from a run as it is.
"""
import numpy as np
import pytest

import sepp_net
from sepp_net import Result
from sepp_net.diagnosis.data import Measured, measured
from sepp_net.csvdata import DataError
from sepp_net.units import P_ATM as STANDARD_ATMOSPHERE

LOOP = "netlists/closed_loop.yaml"


def test_a_result_reads_back_with_its_units(tmp_path):
    """to_csv(units=True) then from_csv: every column equal to 10 significant digits
    (the written precision), the units the model's SI units."""
    import pathlib
    root = pathlib.Path(__file__).resolve().parent.parent
    model = sepp_net.compile(sepp_net.load(root / LOOP))
    res = model.simulate(t_end=0.2)
    names = res.names[:10]
    path = tmp_path / "r.csv"
    res.to_csv(path, names=names, units=True)
    back = Result.from_csv(path)
    assert back.names == names
    for n in names:
        assert back[n] == pytest.approx(res[n], rel=1e-9, abs=1e-300)
        assert back.unit(n) == res.unit(n)
    assert back.time == pytest.approx(res.time, rel=1e-9)


def test_header_units_convert_to_si_and_name_the_si_unit(tmp_path):
    """x [mm] 10 -> 0.01 m; T [degC] 20 -> 293.15 K; pA [barg] 1 -> 1e5 + 101325 Pa;
    meta names the file, its header line and the units as written."""
    path = tmp_path / "m.csv"
    path.write_text("# a logger\ntime,x [mm],T [degC],pA [barg]\n0,10,20,1\n1,20,30,2\n")
    res = Result.from_csv(path)
    assert res["x"] == pytest.approx([0.01, 0.02]) and res.unit("x") == "m"
    assert res["T"] == pytest.approx([293.15, 303.15]) and res.unit("T") == "K"
    assert res["pA"] == pytest.approx([1e5 + STANDARD_ATMOSPHERE, 2e5 + STANDARD_ATMOSPHERE])
    assert res.unit("pA") == "Pa"
    assert res.meta["file"] == str(path) and res.meta["header_line"] == 2
    assert res.meta["written_units"] == {"x": "mm", "T": "degC", "pA": "barg"}
    assert list(res.meta["lines"]) == [3, 4]


def test_a_mistake_names_the_file_and_line(tmp_path):
    """A NaN on line 3 is a DataError at FILE:3 (the reader plot and diagnose share)."""
    path = tmp_path / "bad.csv"
    path.write_text("time,x\n0,1\nnan,2\n")
    with pytest.raises(DataError, match=r"bad\.csv:3: column 'time' is nan"):
        Result.from_csv(path)


def test_measured_moves_a_late_clock_to_zero_and_keeps_a_run(tmp_path):
    """A record from t = 100 s is shifted by 100 s (t_shift); one from 0.01 s of 1 s is
    kept; a Result of a run becomes Measured with the same arrays; a Measured passes."""
    path = tmp_path / "m.csv"
    path.write_text("time,x\n100,0\n100.5,1\n101,2\n")
    m = measured(Result.from_csv(path))
    assert list(m.time) == [0.0, 0.5, 1.0] and m.t_shift == 100.0 and m.file == str(path)
    path.write_text("time,x\n0.01,0\n0.5,1\n1,2\n")
    assert measured(Result.from_csv(path)).time[0] == 0.01
    t = np.linspace(0, 1, 11)
    run = Result(t, {"x": t ** 2}, {}, ["x"])
    m = measured(run)
    assert m.t_shift == 0.0 and np.array_equal(m["x"], t ** 2) and m.file == "<Result>"
    assert measured(m) is m and isinstance(m, Measured)


def test_measured_refuses_a_result_whose_time_goes_back():
    """A Result built by hand with time going backwards is refused as data would be."""
    run = Result(np.array([0.0, 1.0, 0.5]), {"x": np.zeros(3)}, {}, ["x"])
    with pytest.raises(DataError, match="time goes backwards"):
        measured(run)
