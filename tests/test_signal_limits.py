"""Limits that hold for inputs of any magnitude, and parameters that must be ordered.

Closed forms checked:
* the smooth saturation against the hard clip: ``|smooth_sat(u) - clip(u)| <= eps·ln 2``
  (the gap is largest at a corner, where it is ``eps·ln 2``), and ``lo <= s <= hi``, for
  |u| from 1e-300 to 1e300 and ±inf (issue: a Saturation of 1e17 gave 16 and of 1e18
  gave 0, a cancellation of two softplus terms);
* a Saturation and a PID driven far past their limits give exactly ``y_max``/``y_min``;
* ordered parameters (``y_max > y_min``, ``u_on >= u_off``) and a boolean start state
  (a latch's ``q0`` in {0, 1}) are refused at their netlist line or named with the
  ``--set`` that broke them (exit 2), in the netlist and for one run's overrides.
"""
import math

import numpy as np
import pytest

import sepp_net
from sepp_net.cli import main
from sepp_net.component import Component, Param
from sepp_net.smooth import smooth_sat

MAGNITUDES = [s * 10.0 ** e for e in range(-300, 301, 20) for s in (1.0, -1.0)]


@pytest.mark.parametrize("lo, hi, eps", [(0.0, 10.0, 0.01), (-10.0, 10.0, 1e-3),
                                         (-1e6, 1e6, 1.0), (2.0, 2.5, 1e-6)])
def test_smooth_saturation_is_within_eps_ln2_of_the_clip_at_any_magnitude(lo, hi, eps):
    """|smooth_sat(u) - clip(u, lo, hi)| <= eps ln 2 and lo <= smooth_sat(u) <= hi."""
    for u in MAGNITUDES + [math.inf, -math.inf, lo, hi, 0.5 * (lo + hi)]:
        s = float(smooth_sat(u, lo, hi, eps))
        clip = min(max(u, lo), hi)
        assert lo <= s <= hi, (u, s)
        assert abs(s - clip) <= eps * math.log(2) * (1 + 1e-12) + 1e-15 * abs(clip), (u, s)


def _saturated(block, u, **params):
    net = sepp_net.Netlist(name="sat")
    net.add("src", "signal.Constant", k=u)
    net.add("blk", block, **params)
    net.connect("src.y", "blk.u")
    return sepp_net.compile(net).simulate(t_grid=np.array([0.0, 0.01]))["blk.y"]


@pytest.mark.parametrize("u", [1e17, 1e18, 1e300, -1e17, -1e300])
def test_saturation_far_outside_its_limits_gives_the_limit(u):
    """signal.Saturation(-10, 10) of a constant u: y = sign(u)·10 to rounding."""
    y = _saturated("signal.Saturation", u, y_min=-10.0, y_max=10.0)
    assert np.allclose(y, math.copysign(10.0, u), rtol=0, atol=1e-12)


def test_a_pid_with_a_huge_gain_saturates_at_its_upper_limit():
    """A P controller of gain 2.5e301 on an error of 1: y = y_max = 10 (was 0 V)."""
    y = _saturated("signal.PID", 1.0, kp=2.5e301, ki=0.0, kd=0.0, y_min=-10, y_max=10)
    assert np.allclose(y, 10.0, rtol=0, atol=1e-12)


def _net(tmp_path, block_line, port="u"):
    path = tmp_path / "ordered.yaml"
    path.write_text("name: ordered\ncomponents:\n"
                    "  src: {type: signal.Constant, k: 1}\n"
                    f"  blk: {block_line}\n"
                    f"connections:\n  - [src.y, blk.{port}]\n"
                    "simulation: {t_end: 0.01 s, output_step: 1 ms}\n")
    return path


@pytest.mark.parametrize("line, words", [
    ("{type: signal.Relay, u_on: -1, u_off: 1}", "'u_on' = -1 must be >= 'u_off' = 1"),
    ("{type: signal.Saturation, y_min: 5, y_max: 1}", "'y_max' = 1 must be > 'y_min' = 5"),
    ("{type: signal.PID, y_min: 3, y_max: 3}", "'y_max' = 3 must be > 'y_min' = 3"),
    ("{type: signal.DeadZone, u_min: 2, u_max: 1}", "'u_max' = 1 must be >= 'u_min' = 2"),
])
def test_ordered_parameters_out_of_order_are_refused_at_their_line(tmp_path, capsys, line,
                                                                   words):
    """check and simulate: exit 2, the message names both parameters and the line (4)."""
    path = _net(tmp_path, line)
    for cmd in (["check", str(path)], ["simulate", str(path), "-o", str(tmp_path / "o.csv")]):
        assert main(cmd) == 2
        err = capsys.readouterr().err
        assert f"{path}:4:" in err and words in err, err
    assert not (tmp_path / "o.csv").exists()


def test_a_latch_start_state_is_zero_or_one(tmp_path, capsys):
    """q0: 0.5 is no state of a latch: refused at its line; --set blk.q0=0.5 too."""
    bad = _net(tmp_path, "{type: signal.Latch, q0: 0.5}", "set")
    assert main(["check", str(bad)]) == 2
    assert f"{bad}:4:" in capsys.readouterr().err
    good = _net(tmp_path, "{type: signal.Latch, q0: 1}", "set")
    assert main(["check", str(good)]) == 0
    capsys.readouterr()
    out = tmp_path / "o.csv"
    assert main(["simulate", str(good), "--set", "blk.q0=0.5", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "'blk.q0' (set for this run) is 0.5: must be one of 0, 1" in err, err
    assert not out.exists()


def test_an_override_that_breaks_the_order_names_the_run_not_the_line(tmp_path):
    """params={'blk.u_on': -5} on a relay with u_off = -1: NetlistError naming blk.u_on."""
    model = sepp_net.compile(sepp_net.load(_net(tmp_path, "{type: signal.Relay}")))
    with pytest.raises(sepp_net.NetlistError, match=r"'blk.u_on' \(set for this run\)"):
        model.simulate(params={"blk.u_on": -5.0})
    assert model.simulate(params={"blk.u_on": 2.0}).time[-1] == pytest.approx(0.01)


def test_a_custom_component_orders_its_parameters_the_same_way():
    """above= must name a numeric sibling: a TypeError for the component's author."""
    with pytest.raises(TypeError, match="above=/at_least= must name another numeric"):
        class Bad(Component):                                           # noqa: F841
            hi = Param("1", default=1.0, above="nothing")


@pytest.mark.parametrize("line, words", [
    ("{type: signal.ZeroOrderHold, Ts: 5e-324 s}", "'Ts' 4.94066e-324 is below its lower "
                                                   "bound >= 1e-06"),
    ("{type: signal.SampledPI, Ts: 1e-9 s}", "'Ts' 1e-09 is below its lower bound"),
])
def test_a_denormal_or_sub_microsecond_sample_period_is_refused_at_its_line(tmp_path,
                                                                           capsys, line,
                                                                           words):
    """Ts: 5e-324 s raised OverflowError (a traceback) turning 1/Ts into a sample count."""
    path = _net(tmp_path, line)
    assert main(["simulate", str(path), "-o", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert f"{path}:4:" in err and words in err, err


def test_a_square_wave_above_a_megahertz_is_refused(tmp_path, capsys):
    """A breakpoint at every edge: 1 GHz over 10 ms would be 2e7 restarts."""
    path = _net(tmp_path, "{type: signal.Gain}").with_name("sq.yaml")
    path.write_text(_net(tmp_path, "{type: signal.Gain}").read_text().replace(
        "signal.Constant, k: 1", "signal.Square, freq: 1 GHz"))
    assert main(["check", str(path)]) == 2
    assert "above its upper bound 1e+06" in capsys.readouterr().err
