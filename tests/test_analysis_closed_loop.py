"""The analyses on the thesis's closed position loop (§5.4) with the component library:
Table 5.2 by one sweep command, the large-signal Bode target, steady state, air use."""
import csv
from pathlib import Path

import numpy as np
import pytest

import sepp_net
from sepp_net.analysis import bode_sweep, report, steady_state
from sepp_net.cli import main

NETLISTS = Path(__file__).resolve().parents[1] / "netlists"


def _model(name):
    return sepp_net.compile(sepp_net.load(NETLISTS / name))


@pytest.fixture(scope="module")
def sine_model():
    return _model("closed_loop_sine.yaml")


def test_table_5_2_from_one_sweep_command(tmp_path, capsys):
    """10 V rows: T63 = 1.40 s ± 20 % for every Kp; 1 V rows: T63·Kp ≈ 2.2 s ± 25 %."""
    _model("closed_loop.yaml")
    out = tmp_path / "t52.csv"
    code = main(["sweep", str(NETLISTS / "closed_loop.yaml"), "--vary", "kp=2,5,8",
                 "--vary", "u_ref=1,10", "--metric", "x", "--ref", "$u_ref / 25",
                 "--t-end", "8", "--jobs", "2", "-o", str(out)])
    assert code == 0, capsys.readouterr().err
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 6
    for r in rows:
        kp, u, t63 = float(r["kp"]), float(r["u_ref"]), float(r["T63"])
        if u == 10:
            assert t63 == pytest.approx(1.397, rel=0.20)
            assert float(r["final"]) == pytest.approx(0.4, abs=2e-3)
        else:
            assert t63 * kp == pytest.approx(2.2, rel=0.25)
        assert abs(float(r["ss_error"])) < 5e-3          # m, after 8 s


def test_bode_of_the_5_plus_minus_5_V_sine_cuts_off_near_0_2_Hz(sine_model):
    f = [0.02, 0.1, 0.14, 0.2, 0.28]
    b = bode_sweep(sine_model, "ref_offset", "x", f, jobs=2, progress=False)
    assert b.meta["source"] == "ref" and b.meta["amplitude"] == pytest.approx(5.0)
    assert b.gain_dB[0] == pytest.approx(20 * np.log10(1 / 25), abs=0.2)   # 25 V/m
    assert b.cutoff() == pytest.approx(0.2, rel=0.30)


def test_steady_state_holds_the_reference(sine_model):
    op = steady_state(sine_model, params={"ref_amp": 0.0})
    assert op["x"] == pytest.approx(0.2, abs=1e-3)
    assert abs(op["v"]) < 1e-9 and op.rate < 1e-7


def test_air_consumption_of_the_step_closes():
    model = _model("closed_loop.yaml")
    res = model.simulate(t_end=4.0)
    rep = report(res, "air")
    assert [s.name for s in rep.sources] == ["supply"]
    assert rep.sources[0].drawn_kg > 1e-3
    assert "exhaust" in rep.sinks and "cylinder" in rep.storages
    assert abs(rep.closure_rel) < 1e-3
    assert rep.work_J["cylinder"] > 0
