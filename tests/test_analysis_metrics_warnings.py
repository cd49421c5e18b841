"""Honest step metrics (issue 14): measured against the reference when asked, and
warnings when the record is not a step response, has not settled or misses its target."""
import math
from pathlib import Path

import numpy as np
import pytest

from sepp_net.analysis import step_metrics, step_warnings

T = np.linspace(0.0, 10.0, 100001)
NETLISTS = Path(__file__).resolve().parent.parent / "netlists"


def test_against_the_reference_a_short_response_never_reaches_90_percent():
    """y = 0.9 (1 − e^−t) commanded to 1: against the reference, T63 solves
    0.9 (1 − e^−t) = 0.632, t = −ln(1 − 0.632/0.9) = 1.2107 s; 90 % of 1 is never
    reached (T90 NaN) and y never enters the 2 % band (Ts NaN); against the reached
    value (the default) T63 is the plain time constant 1 s."""
    y = 0.9 * (1 - np.exp(-T))
    ref = step_metrics(T, y, y_ref=1.0, relative_to="ref")
    assert ref.T63 == pytest.approx(-math.log(1 - 0.632 / 0.9), rel=1e-4)
    assert math.isnan(ref.T90) and math.isnan(ref.Ts)
    assert ref.ss_error == pytest.approx(0.1, abs=1e-4)
    assert step_metrics(T, y, y_ref=1.0).T63 == pytest.approx(1.0, rel=1e-3)
    assert any(w.startswith("off target") for w in step_warnings(T, y, y_ref=1.0))


def test_relative_to_ref_needs_a_reference():
    with pytest.raises(ValueError, match="needs y_ref"):
        step_metrics(T, 1 - np.exp(-T), relative_to="ref")


def test_a_sine_is_not_a_step_response():
    """sin(2π 0.505 t) over 10 s ends at sin(0.1 π) = 0.309: against that net change the
    overshoot is (1 − 0.309)/0.309 = 224 % and meaningless; the span 2 is more than three
    times the change, and the warning says so."""
    y = np.sin(2 * np.pi * 0.505 * T)
    expected = (1 - math.sin(0.1 * math.pi)) / math.sin(0.1 * math.pi) * 100
    assert step_metrics(T, y).overshoot == pytest.approx(expected, rel=1e-3)
    assert any(w.startswith("not a step response") for w in step_warnings(T, y))


def test_a_limit_cycle_has_not_settled():
    """1 − e^−t + 0.05 sin(20 t): the last second still moves by 0.1 (10 % of the change),
    more than the 2 % band."""
    y = 1 - np.exp(-T) + 0.05 * np.sin(20 * T)
    warnings = step_warnings(T, y)
    assert any(w.startswith("not settled") for w in warnings)
    assert not any(w.startswith("not a step") for w in warnings)


def test_a_clean_step_gets_no_warning():
    """1 − e^−t over 10 τ moves by e^−9 − e^−10 ≈ 7.8e-5 in its last second: settled."""
    assert step_warnings(T, 1 - np.exp(-T), y_ref=1.0) == []


def square_pulse(tau=0.5, t_off=5.0):
    """A first-order lag's response to a pulse: up towards 1 until t_off, then back."""
    up = 1 - np.exp(-T / tau)
    y_off = 1 - math.exp(-t_off / tau)
    return np.where(T <= t_off, up, y_off * np.exp(-(T - t_off) / tau)), y_off


def test_a_square_wave_record_gets_a_huge_overshoot_and_the_reason():
    """The issue's "488 395 % overshoot": a lag (τ = 0.5 s) driven up until 5 s and back
    down, recorded to 10 s, ends at y_off e^−10 with y_off = 1 − e^−10: against that last
    sample the overshoot is 100 (y_off − final) / final = 100 (e^10 − 1) = 2.2e6 %. The
    warning says it is not a step response; against the commanded 1 the overshoot is 0."""
    y, y_off = square_pulse()
    m = step_metrics(T, y)
    assert m.overshoot == pytest.approx(100 * (math.exp(10) - 1), rel=1e-3)
    assert any(w.startswith("not a step response") for w in step_warnings(T, y))
    assert step_metrics(T, y, y_ref=1.0, relative_to="ref").overshoot == 0.0


def test_a_limit_cycle_t63_against_the_reference():
    """1 − e^−t, with a limit cycle 0.05 sin(20 (t − 5)) from t = 5 s: against the
    commanded 1, T63 is the time constant, −ln(1 − 0.632) = 0.9997 s; against the last
    sample (a point of the cycle, final = 1 − e^−10 + 0.05 sin 100) it is
    −ln(1 − 0.632 final) = 0.927 s, 7 % short, and the record is "not settled"."""
    y = 1 - np.exp(-T) + np.where(T > 5, 0.05 * np.sin(20 * (T - 5)), 0.0)
    final = 1 - math.exp(-10) + 0.05 * math.sin(100)
    assert step_metrics(T, y, y_ref=1.0, relative_to="ref").T63 == pytest.approx(
        -math.log(1 - 0.632), rel=1e-4)
    assert step_metrics(T, y).T63 == pytest.approx(-math.log(1 - 0.632 * final),
                                                      rel=1e-4)
    assert any(w.startswith("not settled") for w in step_warnings(T, y, y_ref=1.0))


@pytest.fixture(scope="module")
def square_model():
    import sepp_net
    return sepp_net.compile(sepp_net.load(NETLISTS / "open_loop_abt_square.yaml"))


def test_a_square_wave_sweep_says_its_metrics_are_not_a_step_response(square_model):
    """sweep() of the shipped square-wave circuit (±10 V at 0.1 Hz over 20 s: the rod goes
    out and comes back): each row keeps its numbers and has a warning "not a step
    response"; the table's columns stay the metrics."""
    from sepp_net.analysis import METRIC_NAMES, sweep
    table = sweep(square_model, {"u_amp": [10.0]}, output="x", progress=False)
    assert table.columns == ["u_amp", *METRIC_NAMES]
    assert table[0]["warning"].startswith("not a step response")
    assert "warning" not in table.to_csv().splitlines()[0]


def test_sweep_prints_the_warning_and_measures_against_the_reference(capsys):
    """`sepp-net sweep ... --ref 0.4 --relative-to ref` on the square-wave circuit: the
    row is marked, the reason printed once in full; with the reference, the overshoot is
    measured against 0.4 m, the stroke the rod stops at: the end stop (k = 1e7 N/m)
    lets it less than 0.1 % past."""
    from sepp_net import cli
    assert cli.main(["sweep", str(NETLISTS / "open_loop_abt_square.yaml"), "--vary",
                     "u_amp=10", "--quiet", "--ref", "0.4", "--relative-to", "ref"]) == 0
    out = capsys.readouterr().out
    assert "  warning: not a step response" in out
    row = next(ln for ln in out.splitlines() if ln.lstrip().startswith("10 "))
    assert "warning: not a step response" in row
    overshoot = float(row.split()[5])
    assert 0.0 <= overshoot < 0.1


def test_an_ideal_step_gives_no_negative_times_and_says_why_its_times_are_nan():
    """y = H(t − 0.1) sampled every 1 ms (a coil, a switched signal). With t_step = 0.0995
    the jump lies between the samples 0.099 and 0.1, and the linear interpolation across
    it puts the 5 % level at 0.09905 s, before the step: Td is 0 (reached at the step),
    not −0.00045 s; T63 = 0.099 + 0.632 ms − 0.0995 = 0.132 ms, inside one sample. With t_step = 0.1 the sample
    at the step already holds the new value: Δ = 0, the times are NaN, and the warning
    says so and how to fix it."""
    t = np.round(np.arange(0.0, 0.5 + 1e-9, 1e-3), 9)
    y = (t >= 0.1).astype(float)
    m = step_metrics(t, y, t_step=0.0995)
    assert m.Td == 0.0 and m.overshoot == 0.0
    assert m.T63 == pytest.approx(0.099 + 0.632e-3 - 0.0995, abs=1e-12)
    assert step_warnings(t, y, t_step=0.0995) == []
    at = step_metrics(t, y, t_step=0.1)
    assert math.isnan(at.T63)
    (warning,) = step_warnings(t, y, t_step=0.1)
    assert warning.startswith("no change after the step") and "just before the jump" in warning
