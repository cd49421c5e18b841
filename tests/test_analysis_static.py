"""Static characteristic: a slow triangle of a parameter against an output."""
import csv

import numpy as np
import pytest

import sepp_net
from sepp_net.analysis import static_characteristic
from sepp_net.cli import main

from test_analysis_parts import MSD_YAML, msd, write_yaml


def test_spring_characteristic_and_its_dynamic_lag():
    """x = F/k quasi-statically; a ramp of rate r lags by r d / k², so the branches are
    2 r d / k² apart."""
    k, d = 100.0, 20.0                        # well damped: the corners ring little
    model = sepp_net.compile(msd(k=k, d=d, step=False))
    sr = static_characteristic(model, "F0", "x", 0.0, 10.0, period=20.0,
                               points_per_period=4000)
    rate = 2 * 10.0 / 20.0
    (ur, yr), (uf, yf) = sr.branches()
    mid = 5.0
    y_up = np.interp(mid, ur, yr)
    y_down = np.interp(mid, uf[::-1], yf[::-1])
    assert 0.5 * (y_up + y_down) == pytest.approx(mid / k, rel=1e-3)
    assert y_down - y_up == pytest.approx(2 * rate * d / k ** 2, rel=2e-2)
    assert sr.u.max() == pytest.approx(10.0) and sr.u.min() == pytest.approx(0.0)
    assert sr.rising[1] and not sr.rising[-1]


def test_coulomb_friction_makes_a_hysteresis_of_2_fc_over_k():
    net = sepp_net.Netlist("friction")
    net.parameter("F0", 0.0)
    net.add("mass", "atest.Mass")
    net.add("spring", "atest.SpringDamper", k=100.0, d=0.0)
    net.add("fric", "atest.Friction", Fc=1.0, vs=1e-4)
    net.add("damp", "atest.Damper", d=5.0)
    net.add("force", "atest.Force", F="$F0")
    net.connect("mass.flange", "spring.flange", "fric.flange", "damp.flange",
                "force.flange")
    model = sepp_net.compile(net)
    sr = static_characteristic(model, "F0", "mass.x", -10.0, 10.0, period=40.0, cycles=2,
                               points_per_period=4000)
    # friction opposes the motion: x = (F - Fc)/k rising, (F + Fc)/k falling, plus the
    # damper's lag r d / k² on each branch (r = 1 N/s)
    (ur, yr), (uf, yf) = sr.branches()
    gap = np.interp(0.0, uf[::-1], yf[::-1]) - np.interp(0.0, ur, yr)
    assert gap == pytest.approx(2 * 1.0 / 100.0 + 2 * 1.0 * 5.0 / 100.0 ** 2, rel=1e-2)
    assert sr.hysteresis() >= gap - 1e-9


def test_cli_static_writes_table_and_figure(tmp_path, capsys):
    net = write_yaml(tmp_path, MSD_YAML)
    out, fig = tmp_path / "static.csv", tmp_path / "static.png"
    assert main(["static", str(net), "--input", "F0", "--y", "x", "--range", "0:2",
                 "--period", "10", "-o", str(out), "--plot", str(fig)]) == 0
    rows = list(csv.reader(out.open()))
    assert rows[0] == ["time", "F0", "x", "direction"]
    body = np.array(rows[1:], dtype=float)
    assert body[:, 1].max() == pytest.approx(2.0)
    np.testing.assert_allclose(body[-1, 2], 0.0, atol=2e-3)
    assert fig.stat().st_size > 10_000
    assert "hysteresis" in capsys.readouterr().out
    assert main(["static", str(net), "--input", "F0", "--y", "x", "--range", "1"]) == 2
    assert main(["static", str(net), "--input", "F9", "--y", "x", "--range", "0:1"]) == 2
