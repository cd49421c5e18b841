"""The worked example of docs/custom_components.md runs, and agrees with a hand balance."""
from pathlib import Path

import casadi as ca
import pytest
from scipy.optimize import brentq

import sepp_net
from sepp_net.components.pneumatic.flow import mdot_eq44

EXAMPLE = Path(__file__).parent.parent / "docs" / "examples" / "leaky_tank.yaml"


def test_custom_leak_reaches_the_hand_computed_balance():
    model = sepp_net.compile(sepp_net.load(EXAMPLE))
    res = model.simulate()
    T = 293.15      # steady state: inflow at the supply temperature, wall at 293.15 K

    def balance(p):
        inflow = float(ca.DM(mdot_eq44(0.8e-6, 6e5, T, p, T)))
        return inflow - 2e-9 * (p - 101325.0)

    p_ss = brentq(balance, 1.1e5, 5.99e5)
    assert res["p"][-1] == pytest.approx(p_ss, rel=1e-4)
    assert res["leak"][-1] == pytest.approx(2e-9 * (p_ss - 101325.0), rel=1e-4)
    assert res["T"][-1] == pytest.approx(T, abs=0.05)


def test_the_custom_type_is_listed_with_its_parameters():
    sepp_net.load(EXAMPLE)
    d = sepp_net.lookup("custom.LaminarLeak").describe()
    assert d["params"]["K"]["unit"] == "kg/(s*Pa)" and "m_flow" in d["outputs"]
