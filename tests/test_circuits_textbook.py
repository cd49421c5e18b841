"""The textbook circuits of docs/circuits.md run from the CLI and match hand computations
(benchmarks/textbook_circuits.py holds the hand formulas):

* single-acting cylinder on a 3/2 valve: extend and return times vs the quasi-static
  adiabatic energy balance d(pV) + (k−1) p dV = k R Ts dm (choked ISO 6358 inflow) and the
  isentropic blow-down ∫ −dm/ṁ_out, within 2 % (adiabatic run), 3 % / bounds with walls;
* regulator, receiver and a demand step: both steady pressures vs the balance
  ISO(C y, ps, pA) = Σ consumers with y = (p_set − pA)/band, p_set = 4 barg absolute (1e-5), the droop time vs
  the linearised regulator-tank model (5 %);
* 3/2 valve, 5 m hose, cylinder: the front delay vs L/c, c = sqrt(k R T) (5 %).
"""
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

import sepp_net
from sepp_net.cli import main

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("textbook_circuits",
                                               ROOT / "benchmarks" / "textbook_circuits.py")
tc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tc)

NETS = ["single_acting_cylinder.yaml", "regulator_tank.yaml", "hose_cylinder.yaml"]
FIGURES = {"single_acting_cylinder.yaml": "circuit_single_acting.png",
           "regulator_tank.yaml": "circuit_regulator.png",
           "hose_cylinder.yaml": "circuit_hose.png"}
_MODELS = {}


def model(name):
    if name not in _MODELS:
        _MODELS[name] = sepp_net.compile(sepp_net.load(ROOT / "netlists" / name))
    return _MODELS[name]


@pytest.mark.parametrize("name", NETS)
def test_circuit_runs_from_the_cli_and_has_its_figure(name, tmp_path):
    """`sepp-net simulate` exits 0 and writes the CSV; docs/circuits.md shows its figure."""
    out = tmp_path / "run.csv"
    assert main(["simulate", str(ROOT / "netlists" / name), "-o", str(out)]) == 0
    assert out.stat().st_size > 1000
    assert (ROOT / "docs" / "figures" / FIGURES[name]).exists()
    assert f"figures/{FIGURES[name]}" in (ROOT / "docs" / "circuits.md").read_text()


def test_single_acting_extend_and_return_times_adiabatic():
    """h = 0: t_ext (to 98 % stroke) = 0.3027 s and t_ret (to 2 %) = 1.232 s by hand;
    measured within 2 %."""
    t_ext, t_ret = tc.sac_times()
    assert t_ext == pytest.approx(0.3027, abs=5e-4)
    assert t_ret == pytest.approx(1.232, abs=2e-3)
    res = model(NETS[0]).simulate(params={"h": 0.0}, rtol=1e-8)
    assert float(np.interp(1.6, res.time, res["p"])) == pytest.approx(7.01325e5, rel=1e-3)
    ext, ret = tc.sac_measured(res, 0.1, 1.6)
    assert ext == pytest.approx(t_ext, rel=0.02)
    assert ret == pytest.approx(t_ret, rel=0.02)


def test_single_acting_times_with_wall_heat_lie_within_the_hand_bounds():
    """h = 50 W/(m² K): the extension stays within 3 % of the adiabatic hand time; the
    return lies between the adiabatic hand time (hot gas at switch-off) and the hand time
    for gas cooled back to Ts during the hold (1.391 s)."""
    res = model(NETS[0]).simulate(rtol=1e-8)
    ext, ret = tc.sac_measured(res, 0.1, 1.6)
    t_ext, t_ret_hot = tc.sac_times()
    _, t_ret_cold = tc.sac_times(T_hold=293.15)
    assert ext == pytest.approx(t_ext, rel=0.03)
    assert t_ret_hot < ret < t_ret_cold


def test_regulator_droop_and_recovery():
    """Steady 4.98346 bar (base load) and 4.81800 bar (both consumers) by the hand balance;
    the droop covers 63 % in the linearised model's time (5 %); back to the first value."""
    res = model(NETS[1]).simulate(rtol=1e-9)
    t, p = res.time, res["p"]
    p0, p1 = tc.reg_steady(False), tc.reg_steady(True)
    assert p0 == pytest.approx(4.98346e5, rel=1e-5)
    assert p1 == pytest.approx(4.81800e5, rel=1e-5)
    assert float(np.interp(1.99, t, p)) == pytest.approx(p0, rel=1e-5)
    assert float(np.interp(3.49, t, p)) == pytest.approx(p1, rel=1e-5)
    assert float(p[-1]) == pytest.approx(p0, rel=1e-5)
    t63 = tc.crossing(t, p, p0 - 0.63 * (p0 - p1), 2.0, rising=False) - 2.0
    assert t63 == pytest.approx(tc.reg_linear_step_time(), rel=0.05)
    assert float(res["y"][-1]) == pytest.approx((4e5 - (p0 - 101325.0)) / 0.5e5, rel=1e-4)


def test_hose_wave_delay_is_length_over_sound_speed():
    """A 0.1 bar front at the valve end reaches the cylinder (where it doubles to 0.2 bar)
    after L/c = 5 m/343.2 m/s = 14.57 ms, within 5 %; the rod then completes its stroke."""
    res = model(NETS[2]).simulate()
    delay = tc.hose_delay(res, 0.01)
    assert delay == pytest.approx(5.0 / math.sqrt(1.4 * 287.0 * 293.15), rel=0.05)
    assert float(res["x"][-1]) == pytest.approx(0.1, abs=1e-4)
