"""Signal sources and blocks: values at chosen times, breakpoints, PID closed-form responses."""
import math

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

import sepp_net


def _run(net, times, driven="src", **kw):
    """Simulate ``net`` (plus a lag on ``driven.y``, so the model has a state) at ``times``."""
    if not any(spec.type == "signal.FirstOrder" for spec in net.components.values()):
        net.add("lag", "signal.FirstOrder", tau=1.0)
        net.connect(f"{driven}.y", "lag.u")
    model = sepp_net.compile(net)
    return model, model.simulate(t_grid=np.asarray(times, dtype=float), **kw)


def _one(type_name, **params):
    net = sepp_net.Netlist(name="one")
    net.add("src", type_name, **params)
    return net


def _breakpoints(net, t_end):
    model = sepp_net.compile(net)
    return model.breakpoints(model.param_vector(), t_end)


def test_constant_and_step():
    net = _one("signal.Step", height=2.5, offset=-1.0, t_step=0.4)
    net.add("c", "signal.Constant", k=3.25)
    _, res = _run(net, [0.0, 0.2, 0.39, 0.4, 0.41, 1.0])
    assert np.allclose(res["src.y"], [-1, -1, -1, 1.5, 1.5, 1.5])
    assert np.allclose(res["c.y"], 3.25)
    assert _breakpoints(_one("signal.Step", t_step=0.4), 1.0) == [0.4]
    assert _breakpoints(_one("signal.Step", t_step=2.0), 1.0) == []
    # the lag sees the step exactly at t_step: y = 2.5 (1 - exp(-(t - 0.4)))
    _, res = _run(_one("signal.Step", height=2.5, t_step=0.4), [0, 0.4, 1.4], rtol=1e-9,
                  atol=1e-10)
    assert np.allclose(res["lag.y"], [0, 0, 2.5 * (1 - math.exp(-1))], atol=1e-7)


def test_ramp():
    net = _one("signal.Ramp", height=4.0, duration=2.0, offset=1.0, t_start=0.5)
    _, res = _run(net, [0.0, 0.5, 1.0, 2.0, 2.5, 3.0])
    assert np.allclose(res["src.y"], [1, 1, 2, 4, 5, 5])
    assert _breakpoints(net, 3.0) == [0.5, 2.5]
    # duration 0 is a step
    _, res = _run(_one("signal.Ramp", height=4.0, duration=0.0, t_start=0.5), [0.2, 0.5, 0.7])
    assert np.allclose(res["src.y"], [0, 4, 4])


def test_sine():
    A, f, ph, off, t0 = 2.0, 1.5, 0.3, 0.5, 0.2
    net = _one("signal.Sine", amplitude=A, freq=f, phase=ph, offset=off, t_start=t0)
    times = np.array([0.0, 0.1, 0.2, 0.37, 0.9, 1.73])
    _, res = _run(net, times)
    ref = off + np.where(times >= t0, A * np.sin(2 * np.pi * f * (times - t0) + ph), 0.0)
    assert np.allclose(res["src.y"], ref, atol=1e-12)
    assert _breakpoints(net, 2.0) == [0.2]
    assert _breakpoints(_one("signal.Sine", freq=2.0), 2.0) == []


def test_square():
    net = _one("signal.Square", amplitude=2.0, freq=0.5, offset=1.0, duty=0.3, t_start=0.5)
    # period 2 s: high on [0.5, 1.1), low on [1.1, 2.5), high on [2.5, 3.1) ...
    _, res = _run(net, [0.0, 0.4, 0.5, 1.0, 1.1, 2.0, 2.5, 3.0, 3.2, 4.4, 4.6])
    assert np.allclose(res["src.y"], [1, 1, 3, 3, -1, -1, 3, 3, -1, -1, 3])
    assert np.allclose(_breakpoints(net, 5.0), [0.5, 1.1, 2.5, 3.1, 4.5])


def test_triangle():
    net = _one("signal.Triangle", amplitude=3.0, freq=0.25, offset=1.0, t_start=1.0)
    # period 4 s from t = 1: rises 0 -> +3 until t = 2, falls to -3 at t = 4, back at 5
    _, res = _run(net, [0.0, 1.0, 1.5, 2.0, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0])
    assert np.allclose(res["src.y"], 1.0 + np.array([0, 0, 1.5, 3, 0, -1.5, -3, -1.5, 0, 3]))
    assert np.allclose(_breakpoints(net, 7.0), [1.0, 2.0, 4.0, 6.0])


def test_trapezoid():
    net = _one("signal.Trapezoid", amplitude=2.0, offset=1.0, rising=1.0, width=2.0,
               falling=0.5, period=5.0, t_start=0.5)
    # low = -1, high = 3; rise 0.5..1.5, high to 3.5, fall to 4.0, low to 5.5, repeat
    times = [0.0, 0.5, 1.0, 1.5, 2.5, 3.5, 3.75, 4.0, 5.0, 5.5, 6.0, 7.0]
    _, res = _run(net, times)
    assert np.allclose(res["src.y"], [-1, -1, 1, 3, 3, 3, 1, -1, -1, -1, 1, 3])
    assert np.allclose(_breakpoints(net, 7.2), [0.5, 1.5, 3.5, 4.0, 5.5, 6.5])
    # zero rise and fall times: a pulse with jumps at the breakpoints
    net = _one("signal.Trapezoid", amplitude=1.0, width=0.4, period=1.0)
    _, res = _run(net, [0.0, 0.2, 0.4, 0.7, 1.0, 1.3, 1.5])
    assert np.allclose(res["src.y"], [1, 1, -1, -1, 1, 1, -1])
    assert np.allclose(_breakpoints(net, 2.0), [0.4, 1.0, 1.4])


def test_table_linear_and_pchip_through_the_points():
    ts, ys = [0.5, 1.0, 2.0, 4.0], [0.0, 2.0, 1.0, 4.0]
    times = np.array([0.0, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0])
    net = _one("signal.Table", t=ts, values=ys, offset=0.5)
    _, res = _run(net, times)
    ref = 0.5 + np.interp(times, ts, ys)           # np.interp holds the end values too
    assert np.allclose(res["src.y"], ref, atol=1e-12)
    assert np.allclose(_breakpoints(net, 3.0), [0.5, 1.0, 2.0])
    net = _one("signal.Table", t=ts, values=ys, method="pchip")
    _, res = _run(net, times)
    ref = PchipInterpolator(ts, ys)(np.clip(times, ts[0], ts[-1]))
    assert np.allclose(res["src.y"], ref, atol=1e-12)
    assert np.allclose(res["src.y"][[1, 3, 5, 7]], ys, atol=1e-12)   # through the points
    assert res["src.y"][0] == ys[0] and res["src.y"][-1] == ys[-1]  # end values held
    assert np.allclose(_breakpoints(net, 5.0), [0.5, 4.0])
    with pytest.raises(sepp_net.NetlistError, match="increasing"):
        sepp_net.compile(_one("signal.Table", t=[0, 2, 1], values=[0, 1, 2]))


def _ramp_into(block, **params):
    """A ramp u = -5 + t (t in [0, 10]) into ``block``."""
    net = sepp_net.Netlist(name="blk")
    net.add("src", "signal.Ramp", height=10.0, duration=10.0, offset=-5.0)
    net.add("blk", block, **params)
    net.connect("src.y", "blk.u")
    return net


def test_gain_and_sum():
    net = _ramp_into("signal.Gain", k=2.5)
    net.add("c", "signal.Constant", k=0.75)
    net.add("diff", "signal.Sum", k2=-1.0)           # u3 open: 0
    net.add("sum3", "signal.Sum", k1=2.0, k2=3.0, k3=-4.0)
    net.connect("src.y", "diff.u1", "sum3.u1", "sum3.u3")
    net.connect("c.y", "diff.u2", "sum3.u2")
    times = np.array([0.0, 2.0, 7.5])
    _, res = _run(net, times)
    u = -5.0 + times
    assert np.allclose(res["blk.y"], 2.5 * u)
    assert np.allclose(res["diff.y"], u - 0.75)
    assert np.allclose(res["sum3.y"], 2 * u + 3 * 0.75 - 4 * u)


def test_saturation_and_dead_zone_away_from_corners():
    net = _ramp_into("signal.Saturation", y_min=-2.0, y_max=3.0)
    net.add("dz", "signal.DeadZone", u_min=-1.0, u_max=2.0)
    net.connect("src.y", "dz.u")
    times = np.array([0.0, 1.0, 3.5, 5.0, 6.0, 8.5, 10.0])
    _, res = _run(net, times)
    u = -5.0 + times                                  # -5 -4 -1.5 0 1 3.5 5
    assert np.allclose(res["blk.y"], np.clip(u, -2.0, 3.0), atol=1e-9)
    assert np.allclose(res["dz.y"], np.where(u > 2, u - 2, np.where(u < -1, u + 1, 0.0)),
                       atol=1e-9)
    # at a corner the smooth saturation is within eps·ln 2 of the hard one
    _, res = _run(_ramp_into("signal.Saturation", y_min=-2.0, y_max=3.0, eps=0.01), [0.0, 8.0])
    assert res["blk.y"][1] == pytest.approx(3.0 - 0.01 * math.log(2), abs=1e-12)


def test_first_order_step_reaches_63_percent_at_tau():
    net = sepp_net.Netlist(name="lag")
    net.add("src", "signal.Step", height=2.0, t_step=0.5)
    net.add("blk", "signal.FirstOrder", k=1.5, tau=0.3, y0=0.25)
    net.connect("src.y", "blk.u")
    _, res = _run(net, [0.0, 0.5, 0.8, 2.0], rtol=1e-9, atol=1e-10)
    # before the step the lag decays from y0 = 0.25 towards 0
    y_step = 0.25 * math.exp(-0.5 / 0.3)
    assert res["blk.y"][1] == pytest.approx(y_step, abs=1e-7)
    target = 3.0
    assert res["blk.y"][2] == pytest.approx(target + (y_step - target) * math.exp(-1), abs=1e-7)
    frac = (res["blk.y"][2] - y_step) / (target - y_step)
    assert frac == pytest.approx(0.632, abs=5e-4)


def _pid_net(error_type="signal.Constant", error=None, **pid):
    net = sepp_net.Netlist(name="pid")
    net.add("src", error_type, **(error or {}))
    net.add("pid", "signal.PID", **pid)
    net.connect("src.y", "pid.u")
    return net


def test_pid_p_only_is_kp_times_u():
    _, res = _run(_pid_net(error={"k": 2.0}, kp=3.0), [0.0, 0.5, 1.0])
    assert np.allclose(res["pid.y"], 6.0, atol=1e-9)
    assert np.allclose(res["pid.I"], 0.0) and np.allclose(res["pid.D"], 0.0)


def test_pi_with_constant_error_ramps_at_ki_u():
    times = np.linspace(0, 2, 5)
    _, res = _run(_pid_net(error={"k": 1.5}, kp=1.0, ki=0.5, y_max=100, y_min=-100), times,
                  rtol=1e-9, atol=1e-10)
    assert np.allclose(res["pid.y"], 1.5 + 0.5 * 1.5 * times, atol=1e-7)


def test_pd_filtered_derivative_of_a_ramp():
    """u = 0.1 t: D = kd·0.1·(1 - exp(-w_f t)) with w_f = N kp / kd."""
    kp, kd, N = 1.0, 0.5, 10.0
    w_f = N * kp / kd
    times = np.array([0.0, 0.02, 0.05, 0.1, 1.0])
    _, res = _run(_pid_net("signal.Ramp", {"height": 1.0, "duration": 10.0}, kp=kp, kd=kd, N=N),
                  times, rtol=1e-10, atol=1e-12)
    ref = kp * 0.1 * times + kd * 0.1 * (1 - np.exp(-w_f * times))
    assert np.allclose(res["pid.y"], ref, atol=1e-8)


def test_pid_clamp_holds_at_y_max():
    _, res = _run(_pid_net(error={"k": 1.0}, kp=100.0, ki=1.0), np.linspace(0, 2, 5))
    # y_unsat settles ki u / k_aw = 0.1 = 5 eps above y_max: y = y_max - eps ln(1 + e^-5)
    assert np.allclose(res["pid.y"], 10.0, atol=0.02 * math.log1p(math.exp(-5)) * 1.01)
    # with the back-calculation the integral part settles at y - kp u + ki u / k_aw
    assert res["pid.I"][-1] == pytest.approx(10.0 - 100.0 + 1.0 / 10.0, abs=2e-4)
    _, res = _run(_pid_net(error={"k": -1.0}, kp=100.0, y_min=-2.5), [0.0, 1.0])
    assert np.allclose(res["pid.y"], -2.5, atol=1e-9)


def _leave_time(t, y, level, after):
    """First time after ``after`` where y drops below ``level`` (interpolated)."""
    i = np.where((t > after) & (y < level))[0][0]
    return t[i - 1] + (y[i - 1] - level) * (t[i] - t[i - 1]) / (y[i - 1] - y[i])


def test_anti_windup_leaves_the_clamp_at_the_closed_form_time():
    """Error +1 for 5 s (clamped at y_max = 1), then -1.

    In the clamp e = y_unsat - y_max obeys de/dt = ki u - k_aw e, so e settles at
    ki/k_aw; after the reversal e(0+) = ki/k_aw - 2 kp and e(t) = e_inf + (e0 - e_inf)
    exp(-k_aw t) with e_inf = -ki/k_aw: y leaves the clamp at t = ln((e0 - e_inf)/-e_inf)/k_aw,
    then falls at ki per second. Without anti-windup the integral winds up to ~ki·5.
    """
    kp, ki, k_aw, t_r = 0.1, 2.0, 2.0, 5.0
    error = {"height": -2.0, "offset": 1.0, "t_step": t_r}
    times = np.linspace(0.0, 12.0, 12001)
    level = 1.0 - 0.02
    e_inf, e0 = -ki / k_aw, ki / k_aw - 2 * kp
    t_leave = t_r + math.log((e0 - e_inf) / -e_inf) / k_aw + 0.02 / ki
    model, res = _run(_pid_net("signal.Step", error, kp=kp, ki=ki, k_aw=k_aw, y_min=-1.0,
                               y_max=1.0), times, rtol=1e-8, atol=1e-9)
    assert res["pid.y"][times.searchsorted(4.9)] == pytest.approx(1.0, abs=1e-6)
    assert _leave_time(times, res["pid.y"], level, t_r) == pytest.approx(t_leave, abs=5e-3)
    # without anti-windup: y_unsat = kp u + ki ∫u reaches 1 at (1 - kp)/ki, winds up to
    # ki t_r, and after the reversal y_unsat = -kp + ki (t_r - s) reaches the level at s
    res = model.simulate(t_grid=times, params={"pid.k_aw": 0.0}, rtol=1e-8, atol=1e-9)
    t_wound = t_r + (ki * t_r - kp - level) / ki
    assert _leave_time(times, res["pid.y"], level, t_r) == pytest.approx(t_wound, abs=5e-3)
    assert t_wound - t_r > 10 * (t_leave - t_r)
