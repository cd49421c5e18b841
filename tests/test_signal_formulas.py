"""The formulas the event blocks' docstrings state, checked against simulation."""
from __future__ import annotations

import numpy as np

import sepp_net
from sepp_net import Netlist


def test_relay_integrator_period_is_the_stated_formula():
    """Relay (u_on = 0.2, u_off = -0.1, y_on = 1, y_off = -3) feeding an integrator
    k = -1 whose output is the relay's input: off, the output rises at a = 3 from u_off to
    u_on; on, it falls at b = 1 back: period (u_on - u_off)(1/a + 1/b) = 0.3·(1/3 + 1) =
    0.4 s (the docstring's formula; twice that is what it used to say), to 1e-6, with
    the output between u_off and u_on."""
    u_on, u_off, a, b = 0.2, -0.1, 3.0, 1.0
    net = Netlist("relay_period")
    net.add("relay", "signal.Relay", u_on=u_on, u_off=u_off, y_on=b, y_off=-a)
    net.add("integ", "signal.LimIntegrator", k=-1.0, y_min=-10, y_max=10)
    net.connect("relay.y", "integ.u")
    net.connect("integ.y", "relay.u")
    res = sepp_net.compile(net).simulate(t_end=3.0, output_step=0.01, rtol=1e-9, atol=1e-11)
    on = np.array([e.time for e in res.events if e.name == "on"])
    assert len(on) >= 6
    assert np.allclose(np.diff(on), (u_on - u_off) * (1 / a + 1 / b), rtol=1e-6)
    y = res["integ.y"]
    assert y.max() <= u_on + 1e-6 and y.min() >= u_off - 1e-6
    assert y.max() - y.min() > 0.9 * (u_on - u_off)


def test_sampled_pi_is_the_backward_rectangle_rule():
    """SampledPI (kp = 0.5, ki = 2 1/s, Ts = 0.1 s) on the ramp error e = t: at t = k Ts,
    y[k] = kp e[k] + ki Ts (e[0] + ... + e[k]) = kp k Ts + ki Ts² k (k + 1)/2 (backward
    rectangle: the current error counts; the forward rule, which sums to e[k-1], is off
    by ki Ts e[k] and is rejected)."""
    kp, ki, Ts = 0.5, 2.0, 0.1
    net = Netlist("spi_rule")
    net.add("e", "signal.Ramp", height=1.0, duration=1.0)
    net.add("pi", "signal.SampledPI", kp=kp, ki=ki, Ts=Ts)
    net.connect("e.y", "pi.u")
    res = sepp_net.compile(net).simulate(t_end=1.0, output_step=Ts)
    k = np.round(res.time / Ts)
    backward = kp * k * Ts + ki * Ts ** 2 * k * (k + 1) / 2
    forward = kp * k * Ts + ki * Ts ** 2 * k * (k - 1) / 2
    assert np.allclose(res["pi.y"], backward, atol=1e-9)
    assert not np.allclose(res["pi.y"], forward, atol=1e-3)
