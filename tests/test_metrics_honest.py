"""Honest step metrics (issue 14): measured against the reference when asked, and
warnings when the record is not a step response, has not settled or misses its target."""
import math

import numpy as np
import pytest

from sepp_net.analysis import step_metrics, step_warnings

T = np.linspace(0.0, 10.0, 100001)


def test_against_the_reference_a_short_response_never_reaches_90_percent():
    """y = 0.9 (1 − e^−t) commanded to 1: against the reference, T63 solves
    0.9 (1 − e^−t) = 0.632, t = −ln(1 − 0.632/0.9) = 1.2107 s; 90 % of 1 is never
    reached (T90 NaN) and y never enters the 2 % band (Ts NaN); against the reached
    value (the default) T63 is the plain time constant 1 s."""
    y = 0.9 * (1 - np.exp(-T))
    ref = step_metrics(T, y, y_ref=1.0, relative_to="ref")
    assert ref["T63"] == pytest.approx(-math.log(1 - 0.632 / 0.9), rel=1e-4)
    assert math.isnan(ref["T90"]) and math.isnan(ref["Ts"])
    assert ref["ss_error"] == pytest.approx(0.1, abs=1e-4)
    assert step_metrics(T, y, y_ref=1.0)["T63"] == pytest.approx(1.0, rel=1e-3)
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
    assert step_metrics(T, y)["overshoot"] == pytest.approx(expected, rel=1e-3)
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
