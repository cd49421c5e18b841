"""The §5.4 closed position loop (scenario S2) against thesis Table 5.2.

Reference: docs/thesis_reproduction.md: 10 V steps reach 63.2 % in 1.40 s ± 20 % for every
Kp (flow-limited slewing); 1 V steps follow T63·Kp ≈ 2.2 s ± 25 %.
"""
import numpy as np
import pytest

import sepp_net


@pytest.fixture(scope="module")
def model():
    return sepp_net.compile(sepp_net.load("netlists/closed_loop.yaml"))


def t63(res):
    x = res["x"]
    k = np.argmax(np.abs(x - x[0]) >= 0.632 * abs(x[-1] - x[0]))
    return res.time[k]


@pytest.mark.parametrize("kp", [2, 5, 8])
def test_full_stroke_step_is_flow_limited(model, kp):
    res = model.simulate(t_end=8.0, params={"kp": kp, "u_ref": 10.0})
    assert res["x"][-1] == pytest.approx(0.4, abs=2e-3)          # 10 V = full stroke
    assert t63(res) == pytest.approx(1.40, rel=0.20)


@pytest.mark.parametrize("kp", [2, 5, 8])
def test_small_step_time_constant_scales_with_gain(model, kp):
    res = model.simulate(t_end=6.0, params={"kp": kp, "u_ref": 1.0})
    assert t63(res) * kp == pytest.approx(2.2, rel=0.25)


def test_outputs_and_physical_ranges(model):
    res = model.simulate(t_end=3.0)
    for name in ("x", "v", "pA", "pB", "u", "ref"):
        assert name in res
    assert res["ref"][-1] == pytest.approx(10.0)
    assert np.all(res["u"] <= 10.0 + 1e-6) and np.all(res["u"] >= -10.0 - 1e-6)
    assert 1.0e5 < res["pA"].min() and res["pA"].max() < 7.0e5      # absolute, below supply
    # at rest the piston force balance holds: pA A_A - pB A_B - patm (A_A - A_B) = load + spring
    a_a, a_b = np.pi * 0.1 ** 2 / 4, np.pi * (0.1 ** 2 - 0.05 ** 2) / 4
    f = res["pA"][-1] * a_a - res["pB"][-1] * a_b - 101325 * (a_a - a_b)
    assert f == pytest.approx(2000 + 1000 * res["x"][-1], rel=0.02)
