"""compile(net, frozen=...): parameters folded into the equations, dead states removed.

Closed forms checked: with ki = 0 the PID's integral obeys dI/dt = 0, so I(t) = I0 = 0;
with kd = 0 its filter obeys dxd/dt = -xd from xd(0) = 0, so xd(t) = 0 — both states are
dead and the frozen model integrates the 8 physical states of the loop. Folding changes
no law, so the trajectory equals the unfrozen one to the integration tolerance."""
from pathlib import Path

import numpy as np
import pytest

import sepp_net
from sepp_net.errors import NetlistError
NETLISTS = Path(__file__).resolve().parents[1] / "netlists"


@pytest.fixture(scope="module")
def net():
    return sepp_net.load(NETLISTS / "closed_loop.yaml")


@pytest.fixture(scope="module")
def plain(net):
    return sepp_net.compile(net)


@pytest.fixture(scope="module")
def frozen(net):
    return sepp_net.compile(net, frozen=True)


def test_frozen_model_drops_the_dead_pid_states(plain, frozen):
    """10 states unfrozen, 8 frozen (ctrl.I, ctrl.xd gone); fewer SX instructions."""
    assert plain.dae.counts["states"] == 10
    assert frozen.dae.counts["states"] == 8
    assert {s.name for s in plain.dae.states} - {s.name for s in frozen.dae.states} == {
        "ctrl.I", "ctrl.xd"}
    assert frozen.dae_function.n_instructions() < 0.9 * plain.dae_function.n_instructions()
    assert frozen.param_names == plain.param_names       # the same p for every run


def test_frozen_run_matches_and_keeps_the_dead_states_at_their_start(plain, frozen):
    """x, pA, pB within 1e-4 of their range of the unfrozen run (both rtol 1e-6);
    ctrl.I and ctrl.xd are exactly 0 on the whole grid; the CSV columns are unchanged."""
    a, b = plain.simulate(), frozen.simulate()
    for name in ("x", "pA", "pB", "u"):
        assert np.abs(a[name] - b[name]).max() <= 1e-4 * np.ptp(a[name])
    assert np.all(b["ctrl.I"] == 0.0) and np.all(b["ctrl.xd"] == 0.0)
    assert frozen.recorded() == plain.recorded()


def test_netlist_parameters_stay_tunable(plain, frozen):
    """frozen=True keeps the parameters: block symbolic: kp = 3 gives the unfrozen kp = 3
    trajectory (within 1e-4 of its range)."""
    a, b = plain.simulate(params={"kp": 3}), frozen.simulate(params={"kp": 3})
    assert np.abs(a["x"] - b["x"]).max() <= 1e-4 * np.ptp(a["x"])


def test_a_run_cannot_change_a_frozen_parameter(frozen):
    """Neither by name nor through a ready vector p (as sweeps and fits pass it)."""
    with pytest.raises(NetlistError, match="ctrl.ki' was frozen"):
        frozen.simulate(params={"ctrl.ki": 1.0})
    p = frozen.param_vector()
    p[frozen.param_names.index("ctrl.ki")] = 1.0
    with pytest.raises(NetlistError, match="ctrl.ki' was frozen"):
        frozen.simulate(p=p)
    p = frozen.param_vector(params={"kp": 2})          # a tunable one through p is fine
    assert frozen.simulate(p=p, t_end=0.1).meta["params"]["ctrl.kp"] == 2.0


def test_named_freeze_keeps_a_state_whose_start_is_a_parameter(net):
    """frozen=['ctrl.ki'] folds dI/dt to 0, but I(0) = I0 is still a parameter, so I stays;
    freezing I0 too makes I dead (9 states: xd's kd is not frozen)."""
    assert sepp_net.compile(net, frozen=["ctrl.ki"]).dae.counts["states"] == 10
    assert sepp_net.compile(net, frozen=["ctrl.ki", "ctrl.I0"]).dae.counts["states"] == 9
    assert sepp_net.compile(net, frozen="ctrl.ki").dae.counts["states"] == 10   # one name


def test_unknown_frozen_name(net):
    with pytest.raises(NetlistError, match="frozen: unknown parameter 'ctrl.nope'"):
        sepp_net.compile(net, frozen=["ctrl.nope"])
