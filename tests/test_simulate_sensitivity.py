"""Trajectory sensitivities from IDAS forward sensitivities (Model.output_sensitivity).

Closed forms: a step of height h at t_s into k/(tau s + 1) gives
y = k h (1 - e^{-(t - t_s)/tau}) for t > t_s, so dy/dk = y / k, dy/dh = y / h and
dy/dtau = -k h (t - t_s) / tau² e^{-(t - t_s)/tau}.
"""
import numpy as np
import pytest

import sepp_net
import test_analysis_parts as tp
from sepp_net import NetlistError


def lag():
    return sepp_net.compile(tp.lag_step(tau=0.5, k=2.0, height=1.0, t_step=0.2))


def test_lag_sensitivities_match_the_closed_form():
    model = lag()
    S = model.output_sensitivity(["y"], ["lag.k", "h", "lag.tau"], t_end=2.0,
                                 output_step=0.01)
    t = S.time
    after = np.clip(t - 0.2, 0, None)
    y = 2.0 * (1 - np.exp(-after / 0.5))
    assert np.max(np.abs(S.values["y"] - y)) < 1e-6
    d = S.jacobian["y"]
    assert d.shape == (len(t), 3)
    assert np.max(np.abs(d[:, 0] - y / 2.0)) < 1e-6
    assert np.max(np.abs(d[:, 1] - y / 1.0)) < 1e-6        # h: a netlist parameter
    dtau = -2.0 * after / 0.25 * np.exp(-after / 0.5)
    assert np.max(np.abs(d[:, 2] - dtau)) < 1e-5


def test_algebraic_variables_are_differentiated_too():
    """An implicit spring (g + c g³ = k x, g torn): against central differences, whose
    error is O(h²) ≈ 1e-8 relative for h = 1e-4 k."""
    model = sepp_net.compile(tp.implicit_spring())
    S = model.output_sensitivity(["spring.g"], ["spring.k"], t_end=1.0, output_step=0.01,
                                 rtol=1e-10, atol=1e-12)
    k = model.parameters["spring.k"]
    h = 1e-4 * k
    run = lambda v: model.simulate(t_end=1.0, output_step=0.01, params={"spring.k": v},  # noqa
                                   rtol=1e-12, atol=1e-14)["spring.g"]
    fd = (run(k + h) - run(k - h)) / (2 * h)
    assert np.max(np.abs(S.jacobian["spring.g"][:, 0] - fd)) < 1e-5 * np.max(np.abs(fd))


def test_a_parameter_that_moves_a_breakpoint_has_no_derivative():
    with pytest.raises(NetlistError, match="moves a discontinuity"):
        lag().output_sensitivity(["y"], ["st.t_step"], t_end=1.0)
    with pytest.raises(NetlistError, match="unknown output"):
        lag().output_sensitivity(["yy"], ["h"], t_end=1.0)
