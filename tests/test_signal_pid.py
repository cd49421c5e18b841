"""signal.LimPID: structural P/I/D parts and both anti-windups against hand-computed
saturation recoveries."""
import math

import numpy as np
import pytest

import sepp_net

TIGHT = dict(rtol=1e-8, atol=1e-9)


def _pid(error_type="signal.Constant", error=None, **pid):
    net = sepp_net.Netlist(name="pid")
    net.add("src", error_type, **(error or {}))
    net.add("pid", "signal.LimPID", **pid)
    net.connect("src.y", "pid.u")
    return sepp_net.compile(net)


def _states(model):
    return [s.name for s in model.dae.states]


def test_mode_makes_the_i_and_d_states_structural():
    """P: no state; PI: only I; PD: only xd; PID: both. P with u = 2: y = kp u; the
    dropped I is I0."""
    assert _states(_pid(mode="P")) == []
    assert _states(_pid(mode="PI")) == ["pid.I"]
    assert _states(_pid(mode="PD")) == ["pid.xd"]
    assert _states(_pid(mode="PID")) == ["pid.I", "pid.xd"]
    res = _pid(error={"k": 2.0}, mode="P", kp=3.0, I0=0.5).simulate(t_end=1.0)
    assert np.allclose(res["pid.y"], 6.5, atol=1e-9) and np.allclose(res["pid.D"], 0.0)


def test_pid_on_a_ramp_matches_the_closed_form():
    """u = 0.1 t, PID without clamping: y = kp u + ki 0.05 t² + kd 0.1 (1 - exp(-t/T_f))."""
    kp, ki, kd, tf = 1.0, 0.5, 0.2, 0.05
    t = np.array([0.0, 0.05, 0.2, 1.0, 2.0])
    res = _pid("signal.Ramp", {"height": 1.0, "duration": 10.0}, kp=kp, ki=ki, kd=kd, T_f=tf,
               y_min=-100, y_max=100).simulate(t_grid=t, **TIGHT)
    ref = kp * 0.1 * t + ki * 0.05 * t ** 2 + kd * 0.1 * (1 - np.exp(-t / tf))
    assert np.allclose(res["pid.y"], ref, atol=1e-7)


def _leave_time(t, y, level, after):
    i = np.where((t > after) & (y < level))[0][0]
    return t[i - 1] + (y[i - 1] - level) * (t[i] - t[i - 1]) / (y[i - 1] - y[i])


KP, KI, T_R = 0.1, 2.0, 5.0
ERROR = {"height": -2.0, "offset": 1.0, "t_step": T_R}        # +1, then -1 from t_r


def test_back_calculation_leaves_the_clamp_at_the_closed_form_time():
    """PI, limits ±1, error +1 for 5 s then -1. In the clamp e = y_unsat - y_max obeys
    de/dt = ki u - k_aw e and settles at ki/k_aw; after the reversal e(0+) = ki/k_aw -
    2 kp, e(t) = e_inf + (e0 - e_inf) exp(-k_aw t), e_inf = -ki/k_aw: y leaves at
    t = ln((e0 - e_inf)/-e_inf)/k_aw, then falls at ki per second (Åström & Hägglund ch. 3)."""
    k_aw = 2.0
    times = np.linspace(0.0, 8.0, 8001)
    res = _pid("signal.Step", ERROR, mode="PI", kp=KP, ki=KI, k_aw=k_aw, y_min=-1.0,
               y_max=1.0).simulate(t_grid=times, **TIGHT)
    e_inf, e0 = -KI / k_aw, KI / k_aw - 2 * KP
    level = 1.0 - 0.02
    t_leave = T_R + math.log((e0 - e_inf) / -e_inf) / k_aw + 0.02 / KI
    assert res["pid.y"][times.searchsorted(4.9)] == pytest.approx(1.0, abs=1e-6)
    assert _leave_time(times, res["pid.y"], level, T_R) == pytest.approx(t_leave, abs=5e-3)


def test_clamping_freezes_the_integral_and_recovers_at_once():
    """Conditional integration, same error: y_unsat = kp + ki t reaches y_max = 1 at
    t = (1 - kp)/ki = 0.45 s, then I freezes at 1 - kp = 0.9 (to within eps = 2e-3).
    After the reversal y = -kp + 0.9 - ki (t - t_r) = 0.8 - 2 (t - t_r) at once, down to
    -1 at t_r + 0.9; without anti-windup I would have wound up to ki t_r = 10."""
    times = np.array([0.2, 4.9, 5.1, 5.3, 5.6, 7.0])
    model = _pid("signal.Step", ERROR, mode="PI", kp=KP, ki=KI, anti_windup="clamping",
                 y_min=-1.0, y_max=1.0)
    res = model.simulate(t_grid=times, **TIGHT)
    assert res["pid.y"][0] == pytest.approx(KP + KI * 0.2, abs=1e-9)
    assert 0.9 - 2e-3 <= res["pid.I"][1] <= 0.9
    s = times[2:5] - T_R
    assert np.allclose(res["pid.y"][2:5], 0.8 - KI * s, atol=2.5e-3)
    assert res["pid.y"][-1] == pytest.approx(-1.0, abs=2e-3)
    wound = _pid("signal.Step", ERROR, mode="PI", kp=KP, ki=KI, anti_windup="none",
                 y_min=-1.0, y_max=1.0).simulate(t_grid=times, **TIGHT)
    assert wound["pid.I"][1] == pytest.approx(KI * 4.9, rel=1e-6)
    assert wound["pid.y"][4] == pytest.approx(1.0, abs=1e-3)       # still clamped at 5.6 s
