"""Bistable (memory) valves: the commanded position is a discrete state, 0 or 1, set by
events; the spool follows it with τ ẋ = c − x."""
from __future__ import annotations

import math

import numpy as np
import pytest

import sepp_net

TAU = 5e-3


def _pulse(net, name, t_start, width):
    """A 0/1 rectangular pulse of ``width`` from ``t_start``."""
    net.add(name, "signal.Trapezoid", amplitude=0.5, offset=0.5, width=width, period=10.0,
            t_start=t_start)


def _valve_net(vtype, set_at=(0.02, 0.005), reset_at=(0.2, 0.005), memory="bistable"):
    """A bistable valve, P on 6 bar gauge, A (2/2: A; 3/2, 5/2: A and B) on 0.1 l volumes,
    exhausts to the atmosphere; set pulse on u, reset pulse on u12."""
    net = sepp_net.Netlist(name="bistable")
    net.add("v", vtype, memory=memory, tau=TAU)
    net.add("sP", "pneumatic.PressureSource", p="7 bar")
    net.add("vA", "pneumatic.Volume", V="0.1 L")
    net.connect("sP.port", "v.P")
    net.connect("v.A", "vA.a")
    exhausts = {"pneumatic.Valve32": ["v.R"], "pneumatic.Valve52": ["v.EA", "v.EB"]}
    if vtype == "pneumatic.Valve52":
        net.add("vB", "pneumatic.Volume", V="0.1 L")
        net.connect("v.B", "vB.a")
    if exhausts.get(vtype):
        net.add("atm", "pneumatic.Atmosphere")
        net.connect(*exhausts[vtype], "atm.port")
    _pulse(net, "set", *set_at)
    _pulse(net, "reset", *reset_at)
    net.connect("set.y", "v.u")
    net.connect("reset.y", "v.u12")
    return sepp_net.compile(net)


@pytest.mark.parametrize("vtype", ["pneumatic.Valve22", "pneumatic.Valve32",
                                   "pneumatic.Valve52"])
def test_a_5_ms_pulse_switches_all_the_way_and_the_other_pulse_back(vtype):
    """A 5 ms set pulse at 0.02 s (as long as τ: the old spool-ODE memory stopped at
    x = 1 − e⁻¹ = 0.632 for good) sets c := 1 at 0.02 s, and the spool follows
    x = 1 − exp(−(t − 0.02)/τ) to 1 (within 1e-4); a 5 ms reset pulse at 0.2 s sets c := 0
    and x = exp(−(t − 0.2)/τ) → 0. c is 0 or 1 at every recorded point; A is filled
    while set and vented (3/2, 5/2: below half) after the reset."""
    res = _valve_net(vtype).simulate(t_end=0.4, output_step=1e-3, rtol=1e-8)
    t, x, c = res.time, res["v.x"], res["v.c"]
    assert [(e.time, e.component, e.name) for e in res.events] == \
        [(0.02, "v", "set"), (0.2, "v", "reset")]
    assert set(np.unique(c)) == {0.0, 1.0}
    on = (t >= 0.02) & (t < 0.2)
    assert np.allclose(x[on], 1 - np.exp(-(t[on] - 0.02) / TAU), atol=1e-4)
    off = t >= 0.2
    assert np.allclose(x[off], np.exp(-(t[off] - 0.2) / TAU), atol=1e-4)
    assert x[np.searchsorted(t, 0.19)] > 1 - 1e-6 and x[-1] < 1e-6
    p_set = res["vA.p"][np.searchsorted(t, 0.19)]
    assert p_set > 6e5
    if vtype != "pneumatic.Valve22":
        assert res["vA.p"][-1] < 0.5 * p_set


def test_both_sides_actuated_holds_until_one_is_released():
    """Set pulse 0.02 … 0.1 s, reset pulse 0.05 … 0.3 s on a 5/2 valve: the first signal
    wins while both are on (c = 1 from 0.02 s), the reset takes over when the set is
    released at 0.1 s (c := 0 there), as on a double-solenoid valve."""
    res = _valve_net("pneumatic.Valve52", set_at=(0.02, 0.08),
                     reset_at=(0.05, 0.25)).simulate(t_end=0.4, output_step=1e-3)
    assert [(e.time, e.name) for e in res.events] == [(0.02, "set"), (0.1, "reset")]
    t, c = res.time, res["v.c"]
    assert c[(t >= 0.02) & (t < 0.1)].min() == 1 and c[t >= 0.1].max() == 0


def test_a_side_actuated_at_t0_switches_at_t0():
    """u = 1 from t = 0 on a bistable 3/2 valve starting at x0 = 0: the set fires at
    t = 0 (Modelica's when {initial(), ...}) and x = 1 − exp(−t/τ); a valve starting at
    x0 = 1 with nothing actuated stays at 1."""
    for x0, u, expected in ((0.0, 1.0, [(0.0, "set")]), (1.0, 0.0, [])):
        net = sepp_net.Netlist(name="t0")
        net.add("v", "pneumatic.Valve32", memory="bistable", tau=TAU, x0=x0)
        net.add("sP", "pneumatic.PressureSource", p="7 bar")
        net.add("vA", "pneumatic.Volume", V="0.1 L")
        net.add("atm", "pneumatic.Atmosphere")
        net.add("cmd", "signal.Constant", k=u)
        net.connect("sP.port", "v.P")
        net.connect("v.A", "vA.a")
        net.connect("v.R", "atm.port")
        net.connect("cmd.y", "v.u")
        res = sepp_net.compile(net).simulate(t_end=0.05, output_step=1e-3, rtol=1e-8)
        assert [(e.time, e.name) for e in res.events] == expected
        assert res["v.x"][-1] == pytest.approx(1.0, abs=1e-4)
        if u:
            assert res["v.x"][10] == pytest.approx(1 - math.exp(-0.01 / TAU), abs=1e-4)


def test_monostable_valves_have_no_discrete_state():
    """A spring-return valve compiles without discrete states (no event machinery; FMU
    export and output sensitivities stay available)."""
    model = _valve_net("pneumatic.Valve52", memory="monostable")
    assert model.events is None and not model.dae.discretes
