"""step_metrics against closed-form first- and second-order step responses."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import sepp_net
from sepp_net.analysis import METRIC_NAMES, step_metrics

from test_analysis_parts import lag_step


def first_order(t, tau, t_step=0.0, y0=0.0, dy=1.0):
    s = np.clip(t - t_step, 0.0, None)
    return y0 + dy * (1.0 - np.exp(-s / tau))


def second_order(t, zeta, wn):
    wd = wn * math.sqrt(1 - zeta ** 2)
    return 1.0 - np.exp(-zeta * wn * t) * (np.cos(wd * t)
                                           + zeta * wn / wd * np.sin(wd * t))


def test_first_order_times_are_the_closed_forms():
    tau, t_step = 0.4, 1.0
    t = np.linspace(0.0, 1.0 + 30 * tau, 200001)
    y = first_order(t, tau, t_step, y0=2.0, dy=3.0)
    m = step_metrics(t, y, t_step=t_step, y_ref=5.5)
    assert list(m.to_dict()) == list(METRIC_NAMES)
    assert m.T63 == pytest.approx(-tau * math.log(1 - 0.632), rel=1e-5)
    assert m.T90 == pytest.approx(tau * math.log(10), rel=1e-5)
    assert m.Td == pytest.approx(-tau * math.log(0.95), rel=1e-4)
    assert m.Ts == pytest.approx(tau * math.log(50), rel=1e-4)
    assert m.overshoot == 0.0
    assert m.final == pytest.approx(5.0, abs=1e-9)
    assert m.ss_error == pytest.approx(0.5, abs=1e-9)


def test_a_falling_step_gives_the_same_times():
    tau = 0.25
    t = np.linspace(0, 10, 100001)
    up = step_metrics(t, first_order(t, tau, dy=1.0))
    down = step_metrics(t, first_order(t, tau, y0=4.0, dy=-2.0))
    for k in ("T63", "T90", "Td", "Ts"):
        assert getattr(down, k) == pytest.approx(getattr(up, k), rel=1e-6)
    assert down.final == pytest.approx(2.0)


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.8])
def test_second_order_overshoot_and_crossing_times(zeta):
    wn = 3.0
    t = np.linspace(0.0, 40.0 / (zeta * wn), 400001)
    y = second_order(t, zeta, wn)
    m = step_metrics(t, y)
    assert m.overshoot == pytest.approx(100 * math.exp(-math.pi * zeta
                                                          / math.sqrt(1 - zeta ** 2)), rel=1e-4)
    t_peak = math.pi / (wn * math.sqrt(1 - zeta ** 2))
    for key, level in (("T63", 0.632), ("T90", 0.9), ("Td", 0.05)):
        exact = brentq(lambda s: second_order(np.array(s), zeta, wn) - level, 1e-9, t_peak)
        assert getattr(m, key) == pytest.approx(exact, rel=1e-5)
    # settling: |y - 1| <= 2 % from Ts on, and not just before it
    after = t >= m.Ts + 1e-3
    assert np.all(np.abs(y[after] - 1) <= 0.02 + 1e-9)
    before = (t > m.Ts - 0.05) & (t < m.Ts - 1e-3)
    assert np.any(np.abs(y[before] - 1) > 0.02 - 1e-3)
    # the 2 % envelope bound: Ts <= -ln(0.02 sqrt(1 - zeta²)) / (zeta wn)
    assert m.Ts <= -math.log(0.02 * math.sqrt(1 - zeta ** 2)) / (zeta * wn) + 1e-6


def test_no_change_and_bad_input():
    t = np.linspace(0, 1, 11)
    m = step_metrics(t, np.full(11, 3.0))
    assert math.isnan(m.T63) and m.overshoot == 0.0 and m.final == 3.0
    assert math.isnan(m.ss_error)
    with pytest.raises(ValueError):
        step_metrics(t, np.zeros(5))
    with pytest.raises(ValueError):
        step_metrics(t[::-1], np.zeros(11))


def test_simulated_lag_matches_tau():
    """The metrics of a simulated first-order lag: T63 = τ, final = k h."""
    tau, k, h, ts = 0.5, 2.0, 1.5, 0.2
    model = sepp_net.compile(lag_step(tau, k, h, ts))
    res = model.simulate()
    m = step_metrics(res.time, res["y"], t_step=ts, y_ref=k * h)
    reached = 1 - math.exp(-(4.0 - ts) / tau)            # fraction of k h at t_end
    assert m.final == pytest.approx(k * h * reached, rel=1e-6)
    assert m.T63 == pytest.approx(-tau * math.log(1 - 0.632 * reached), rel=1e-4)
    assert m.T90 == pytest.approx(-tau * math.log(1 - 0.9 * reached), rel=1e-4)
    assert m.ss_error == pytest.approx(k * h * (1 - reached), rel=1e-4)
