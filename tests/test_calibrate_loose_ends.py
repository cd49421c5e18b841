"""Loose ends of the diagnosis: round-off residuals are white, offset units in the data,
the structure a verdict leaves shown in the summary, markdown and figures, units of the
quantisation steps, the backend named, clean errors of the CLI.

Closed forms checked: a residual of float round-off (RMS ~1e-17, below 1e-6 noise sigma)
has lag-1 autocorrelation 0 by definition of the verdict; SI = written * factor + offset
with (factor, offset) = (1, 273.15) for degC, (5/9, 459.67 * 5/9) for degF (0 degF =
255.372 K), (1, 0) for K, (1e-3, 0) for mm, (1e5, 101325) for bar(g), (6894.757,
101325) for psig.
"""
from pathlib import Path

import numpy as np
import pytest

from sepp_net.calibrate.data import read_csv, si_conversion
from sepp_net.calibrate.diagnose import diagnose
from sepp_net.calibrate.synth import synthesize
from sepp_net.calibrate.verdict import NEGLIGIBLE, assess, lag1

ROOT = Path(__file__).parent.parent
STAND = ROOT / "netlists" / "test_stand.yaml"
ATM = 101325.0
ENCODER = 1e-4


class _Exp:
    """The part of an Experiment the verdict reads: signals, data (time, columns), the
    noise sigma per signal."""

    def __init__(self, meas, t, sigma):
        self.signals = list(meas)
        self.data = type("D", (), {"columns": meas, "time": t})()
        self.sigma = sigma


def _staircase_roundoff():
    """A slow position read by a 1 mm encoder: the model's reading q * k, the data the
    same values written with 9 significant digits and read back (differing from it by
    one ulp on some levels, constant along each level)."""
    t = np.arange(0, 28.5, 0.01)
    k = np.round((0.1 * np.sin(0.2 * t) + 0.003 * t) / 1e-3)
    model = 1e-3 * k
    data = np.array([float(f"{v:.9g}") for v in model])
    return t, data, model


# -- 1. round-off is white ------------------------------------------------------------------
def test_roundoff_residual_is_white_and_the_exact_match_explained():
    """Data equal to the model's quantised reading up to float formatting: the residual's
    RMS is ~1e-18 (< NEGLIGIBLE = 1e-6 sigma, sigma = q / sqrt(12)), its raw lag-1
    autocorrelation is ~0.93 (constant along each level: meaningless), with the noise
    sigma it is 0, and the verdict is explained at cost ~0. A residual of 1e-3 sigma RMS
    with the same correlation is not round-off: its lag-1 stays (a smooth error)."""
    t, data, model = _staircase_roundoff()
    sigma = 1e-3 / np.sqrt(12)
    e = data - model
    assert 0 < np.sqrt(np.mean(e ** 2)) < NEGLIGIBLE * sigma
    assert lag1(e) > 0.8                        # the meaningless correlation of round-off
    assert lag1(e, sigma) == 0.0
    exp = _Exp({"x": data}, t, {"x": sigma})
    a = assess(exp, {"cost": 50.0}, {"cost": float(np.mean((e / sigma) ** 2))},
               {"x": model}, [], [{"e": 1}], [], "not significant", {"x": model})
    assert a["verdict"] == "explained" and a["lag1"]["x"] == 0.0, a["message"]
    smooth = 1e-3 * sigma * np.sin(0.5 * t)
    assert lag1(smooth, sigma) > 0.99


def test_diagnosis_of_an_exactly_quantised_reading_is_explained(tmp_path):
    """The nominal stand read through a 0.1 mm encoder without analogue noise on x
    (pressures and u noisy): after the readings stage rounds the model's x to the step,
    x's residual is float round-off (RMS ~6e-17 m); the verdict is explained (before:
    unexplained, by the round-off's lag-1 of 0.88)."""
    csv = tmp_path / "m.csv"
    synthesize(STAND, csv, seed=11, noise={"m": 0.0}, steps={"x": ENCODER})
    rep, _ = diagnose(STAND, read_csv(csv), jobs=1, max_effects=0, jit=False,
                      effects=["sensor.quantisation"])
    assert [(a["effect"], a["at"]) for a in rep["added"]] == [("sensor.quantisation", "x")]
    assert rep["final"]["rmse"]["x"] < NEGLIGIBLE * rep["sigma"]["x"]
    assert rep["verdict"] == "explained", rep["assessment"]["message"]
    assert rep["assessment"]["lag1"]["x"] == 0.0


# -- 3. offset units ------------------------------------------------------------------------
@pytest.mark.parametrize("unit, factor, offset", [
    ("degC", 1.0, 273.15), ("°C", 1.0, 273.15), ("degF", 5 / 9, 459.67 * 5 / 9),
    ("K", 1.0, 0.0), ("mm", 1e-3, 0.0), ("bar(g)", 1e5, ATM), ("barg", 1e5, ATM),
    ("psig", 6894.757293168361, ATM), ("kPa", 1e3, 0.0)])
def test_si_conversion_of_scale_and_offset_units(unit, factor, offset):
    """SI = written * factor + offset: an offset unit (degC, degF) is an affine map, its
    factor the size of one degree (1 K, 5/9 K), its offset the SI value of 0 (273.15 K,
    255.372 K); scale units have offset 0; gauge pressures add one standard atmosphere."""
    f, o = si_conversion(unit)
    assert f == pytest.approx(factor, rel=1e-12)
    assert o == pytest.approx(offset, rel=1e-12, abs=1e-12)


def test_a_temperature_column_in_degc_is_read_in_kelvin(tmp_path):
    """'T [degC]' with 20 and 100: 293.15 K and 373.15 K (to 1e-12); --units T=degF
    with 32 and 212: the same 273.15 K and 373.15 K."""
    csv = tmp_path / "m.csv"
    csv.write_text("time,T [degC]\n0,20\n1,100\n")
    assert read_csv(csv).columns["T"] == pytest.approx([293.15, 373.15], rel=1e-12)
    csv.write_text("time,T\n0,32\n1,212\n")
    assert read_csv(csv, units={"T": "degF"}).columns["T"] == pytest.approx(
        [273.15, 373.15], rel=1e-12)
