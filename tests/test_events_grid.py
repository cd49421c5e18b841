"""A crossing is one event however it lands on the time grid: on an output instant, on a
detection midpoint, on a sample instant, at t = 0, or on a source's jump."""
from __future__ import annotations

import collections

import numpy as np
import pytest

import sepp_net
from sepp_net import Netlist

DT = 0.01             # output step; detection midpoints at DT/2 + k DT
T_END = 0.3


def _watched(sampled: bool):
    """u = a first-order lag (tau 50 ms) of sin(2π·1.3 t), rising through the first
    0.2 s, watched by a LimitSwitch, a Counter and a Latch (set = u/(2 thr), so it
    crosses 1/2 where u crosses thr), all at one threshold; ``sampled`` adds a
    ZeroOrderHold sampling u at every output instant (a stop of the integration there)."""
    net = Netlist("grid_sweep")
    net.add("src", "signal.Sine", amplitude=1.0, freq=1.3)
    net.add("lag", "signal.FirstOrder", k=1.0, tau=0.05)
    net.add("sw", "signal.LimitSwitch", x_switch=0.3, hysteresis=1e-3)
    net.add("cnt", "signal.Counter", threshold=0.3)
    net.add("scale", "signal.Gain", k=1 / 0.6)
    net.add("latch", "signal.Latch")
    net.connect("src.y", "lag.u")
    net.connect("lag.y", "sw.x", "cnt.u", "scale.u")
    net.connect("scale.y", "latch.set")
    if sampled:
        net.add("zoh", "signal.ZeroOrderHold", Ts=DT)
        net.connect("lag.y", "zoh.u")
    return sepp_net.compile(net)


def _counts(res):
    c = collections.Counter((e.component, e.name) for e in res.events)
    return c[("sw", "on")], c[("cnt", "count")], c[("latch", "set")]


@pytest.mark.parametrize("sampled", [False, True])
def test_threshold_swept_across_grid_instants_is_one_event(sampled):
    """The threshold set to u at an output instant (k DT) and at a detection midpoint
    ((k + 1/2) DT) of a reference run, and moved by ±1e-15 … ±1e-6 around it: the rising
    u crosses it once, so the switch turns on once, the counter ends at 1 and the latch is
    set once, at one time, within 1e-6 s of the instant where the reference run has u =
    threshold (linear interpolation between the recorded points of a fine reference)."""
    model = _watched(sampled)
    fine = model.simulate(t_end=T_END, output_step=DT / 2, rtol=1e-9, atol=1e-10)
    u, t = fine["lag.y"], fine.time
    assert np.all(np.diff(u[t <= 0.2]) > 0)
    for k in (2, 3, 9, 10, 15):                 # even k: output instants; odd: midpoints
        for d in (0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6):
            thr = u[k] + d
            res = model.simulate(t_end=T_END, output_step=DT, params={
                "sw.x_switch": thr, "cnt.threshold": thr, "scale.k": 0.5 / thr})
            assert _counts(res) == (1, 1, 1), (k, d, [(e.time, e.component, e.name)
                                                      for e in res.events])
            assert res["cnt.y"][-1] == 1 and res["sw.y"][-1] == 1
            times = {e.time for e in res.events if e.component != "zoh"}
            assert len(times) == 1
            expected = np.interp(thr, u[t <= 0.2], t[t <= 0.2])
            assert abs(times.pop() - expected) < 2e-6, (k, d)


def test_crossing_at_t0_is_one_event():
    """A mass at 0.2 m/s starting exactly on the switching point x0 = 0.05 m: the switch
    and the counter fire once, at t = 0 (x rises from x_switch: Modelica's x > x_switch
    is false at t = 0 and true just after); a switch starting 1e-12 m below fires once
    too, at 5e-12 s."""
    for x0, t_on in ((0.05, 0.0), (0.05 - 1e-12, 5e-12)):
        net = Netlist("t0")
        net.add("mass", "mechanical.Mass", m=1.0, v0=0.2, x0=x0)
        net.add("pos", "mechanical.PositionSensor")
        net.add("sw", "signal.LimitSwitch", x_switch=0.05, hysteresis=1e-3)
        net.add("cnt", "signal.Counter", threshold=0.05)
        net.connect("mass.flange", "pos.flange")
        net.connect("pos.x", "sw.x", "cnt.u")
        res = sepp_net.compile(net).simulate(t_end=0.1, output_step=DT)
        assert [(e.component, e.name) for e in res.events] == [("sw", "on"), ("cnt", "count")]
        assert [e.time for e in res.events] == pytest.approx([t_on] * 2, abs=1e-9)
        assert res["cnt.y"][-1] == 1


def test_a_source_jump_is_an_event_at_the_jump():
    """A Step (breakpoint 0.1 s, on an output instant) into a Latch and a Counter
    (threshold 1/2): one set and one count, at 0.1 s exactly (the conditions are taken at
    the stop's left limit, so the jump is seen at the stop); the Counter's update sees
    the value after the jump. A Step already high at t = 0 is no event (edge-triggered)."""
    net = Netlist("jump")
    net.add("start", "signal.Step", height=1.0, t_step=0.1)
    net.add("high", "signal.Step", height=1.0, t_step=0.0)
    net.add("latch", "signal.Latch")
    net.add("cnt", "signal.Counter", threshold=0.5)
    net.add("early", "signal.Latch")
    net.connect("start.y", "latch.set", "cnt.u")
    net.connect("high.y", "early.set")
    res = sepp_net.compile(net).simulate(t_end=0.3, output_step=DT)
    assert [(e.time, e.component, e.name) for e in res.events] == \
        [(0.1, "latch", "set"), (0.1, "cnt", "count")]
    assert res["latch.q"][res.time < 0.1].max() == 0
    assert res["latch.q"][res.time >= 0.1].min() == 1
    assert res["cnt.y"][-1] == 1 and res["early.q"].max() == 0
