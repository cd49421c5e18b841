"""Steady state, DAE-correct linearisation and both frequency-response methods against
closed forms: a mass–spring–damper, a hardening spring given implicitly (an algebraic
variable), an RC-like pneumatic tank."""
import csv
import math

import numpy as np
import pytest

import sepp_net
from sepp_net.analysis import (bode_linear, bode_sweep, find_sine_source, linearize,
                               log_frequencies, steady_state)
from sepp_net.cli import main

from test_analysis_parts import (MSD_YAML, R_AIR, T_AIR, TANK_YAML, implicit_spring, msd,
                                 msd_sine, tank, write_yaml)


def msd_G(f, m=1.0, d=2.0, k=100.0):
    s = 2j * np.pi * np.asarray(f)
    return 1.0 / (m * s ** 2 + d * s + k)


@pytest.fixture(scope="module")
def msd_model():
    return sepp_net.compile(msd(step=False))


# -- steady state -----------------------------------------------------------------------
def test_steady_state_of_a_spring_is_f_over_k(msd_model):
    op = steady_state(msd_model, params={"F0": 7.0})
    assert op["x"] == pytest.approx(0.07, rel=1e-10)
    assert op["mass.v"] == pytest.approx(0.0, abs=1e-12)
    assert op.method == "newton" and op.rate < 1e-9
    assert "mass.x" in op.table()


def test_steady_state_solves_the_algebraic_variable_too():
    model = sepp_net.compile(implicit_spring(k=100.0, c=1e-3))
    op = steady_state(model, params={"F0": 10.0})
    g = 10.0                                               # spring force = applied force
    assert op["spring.g"] == pytest.approx(g, rel=1e-9)
    assert op["x"] == pytest.approx((g + 1e-3 * g ** 3) / 100.0, rel=1e-9)


def test_a_family_of_equilibria_keeps_the_start_value():
    """A mass with a damper only: any x is an equilibrium; the start value is kept."""
    net = sepp_net.Netlist("free")
    net.add("mass", "atest.Mass", x0=0.3)
    net.add("damper", "atest.Damper")
    net.connect("mass.flange", "damper.flange")
    op = steady_state(sepp_net.compile(net))
    assert op["mass.x"] == pytest.approx(0.3, abs=1e-9)


def test_no_equilibrium_names_the_states_that_keep_moving():
    """A constant force on a mass with a damper only: v -> F/d, x grows for ever."""
    net = sepp_net.Netlist("drift")
    net.add("mass", "atest.Mass")
    net.add("damper", "atest.Damper", d=2.0)
    net.add("force", "atest.Force", F=1.0)
    net.connect("mass.flange", "damper.flange", "force.flange")
    with pytest.raises(sepp_net.SolverError, match=r"no steady state.*der\(mass\.x\)"):
        steady_state(sepp_net.compile(net), horizon=10.0)


# -- linearisation -----------------------------------------------------------------------
def test_linearised_msd_is_exact(msd_model):
    lin = linearize(msd_model, "F0", ["x", "v"], params={"F0": 7.0})
    np.testing.assert_allclose(lin.A, [[0, 1], [-100, -2]], atol=1e-12)
    np.testing.assert_allclose(lin.B, [[0], [1]], atol=1e-12)
    np.testing.assert_allclose(lin.C, np.eye(2), atol=1e-12)
    np.testing.assert_allclose(lin.D, 0, atol=1e-12)
    ev = lin.eigenvalues
    np.testing.assert_allclose(sorted(ev.imag), [-math.sqrt(99), math.sqrt(99)], rtol=1e-10)
    np.testing.assert_allclose(ev.real, -1.0, rtol=1e-10)
    f = np.logspace(-1, 1, 7)
    np.testing.assert_allclose(lin.frequency_response(f, input="F0", output="x"), msd_G(f),
                               rtol=1e-9)
    num, den = lin.transfer_function(input="F0", output="x")
    np.testing.assert_allclose(den / den[0], [1, 2, 100], rtol=1e-9)
    np.testing.assert_allclose(num[-1] / den[0], 1.0, rtol=1e-9)
    assert lin.dc_gain(input="F0", output="x") == pytest.approx(0.01, rel=1e-6)
    assert lin.y0[0] == pytest.approx(0.07)


def test_component_parameter_input_gives_the_same_model(msd_model):
    a = linearize(msd_model, "F0", "x")
    b = linearize(msd_model, "force.F", "x")
    np.testing.assert_allclose(a.B, b.B, atol=1e-12)


def test_dae_linearisation_eliminates_the_algebraic_variable():
    """g + c g³ = k x: the reduced stiffness at the operating point is k / (1 + 3 c g0²)."""
    k, c, m, d, F0 = 100.0, 1e-3, 1.0, 2.0, 10.0
    model = sepp_net.compile(implicit_spring(m=m, k=k, c=c, d=d))
    assert model.nz >= 1
    lin = linearize(model, "F0", ["x", "spring.g"], params={"F0": F0})
    k_eff = k / (1 + 3 * c * F0 ** 2)
    np.testing.assert_allclose(lin.A, [[0, 1], [-k_eff / m, -d / m]], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(lin.C[1], [k_eff, 0], rtol=1e-9, atol=1e-12)    # dg/dx
    assert lin.dc_gain(input="F0", output="x") == pytest.approx(1 / k_eff, rel=1e-6)


def test_rc_tank_linearised_about_a_pressure():
    """Isothermal tank charged through G: p' = R T G (p_s − p) / V, τ = V / (R T G);
    with a vent G_v to ambient: τ = V / (R T (G + G_v)), gain G / (G + G_v)."""
    V, G, Gv = 1e-3, 1e-8, 2e-9
    model = sepp_net.compile(tank(V=V, G=G, vent=Gv))
    op = steady_state(model, params={"supply.p": 5e5})
    assert op["p"] == pytest.approx((G * 5e5 + Gv * 1e5) / (G + Gv), rel=1e-9)
    lin = linearize(model, "supply.p", "p", op=op)
    tau = V / (R_AIR * T_AIR * (G + Gv))
    assert lin.eigenvalues[0].real == pytest.approx(-1 / tau, rel=1e-9)
    f = np.array([0.0, 1 / (2 * np.pi * tau), 10.0])
    G_exact = G / (G + Gv) / (1 + 2j * np.pi * f * tau)
    np.testing.assert_allclose(lin.frequency_response(f), G_exact, rtol=1e-9)


def test_library_pneumatic_tank_time_constant():
    """The library's source, orifice and isothermal volume, linearised at a pressure with
    flow: the eigenvalue equals −R T (∂ṁ/∂p) / V with ∂ṁ/∂p from the linearisation."""
    net = sepp_net.Netlist("lib_tank")
    net.add("supply", "pneumatic.PressureSource", p="6 bar")
    net.add("inlet", "pneumatic.Orifice", area="1 mm^2")
    net.add("tank", "pneumatic.Volume", V="1 L", heat="isothermal")
    net.add("outlet", "pneumatic.Orifice", area="1 mm^2")
    net.add("exhaust", "pneumatic.Atmosphere")
    net.connect("supply.port", "inlet.a")
    net.connect("inlet.b", "tank.a", "outlet.a")
    net.connect("outlet.b", "exhaust.port")
    model = sepp_net.compile(net)
    op = steady_state(model)
    assert 1.5e5 < op["tank.p"] < 6e5
    lin = linearize(model, "supply.p", ["tank.p", "inlet.m_flow", "outlet.m_flow"], op=op)
    A = lin.A
    ip = lin.state_names.index("tank.p")
    # dṁ_in/dp and dṁ_out/dp from C (rows 1, 2) give the RC time constant
    g_in, g_out = lin.C[1, ip], lin.C[2, ip]
    assert A[ip, ip] == pytest.approx(R_AIR * T_AIR * (g_in - g_out) / 1e-3, rel=1e-3)
    slow = max(ev.real for ev in lin.eigenvalues if abs(ev.imag) < 1e-9)
    assert slow == pytest.approx(A[ip, ip], rel=1e-3)


# -- frequency response: linear and sine sweep --------------------------------------------
def test_sine_sweep_by_injection_equals_the_linear_bode(msd_model):
    f = np.array([0.3, 1.59, 5.0])
    lin = bode_linear(msd_model, "F0", "x", f)
    sw = bode_sweep(msd_model, "F0", "x", f, amplitude=0.5, settle_periods=4,
                    measure_periods=1, points_per_period=64, progress=False)
    np.testing.assert_allclose(lin.response, msd_G(f), rtol=1e-9)
    np.testing.assert_allclose(sw.gain_dB, lin.gain_dB, atol=0.01)
    np.testing.assert_allclose(sw.phase_deg, lin.phase_deg, atol=0.2)
    assert sw.meta["source"] is None


def test_sine_sweep_sets_the_netlists_sine_source():
    model = sepp_net.compile(msd_sine())
    comp, ds, out = find_sine_source(model, "F_off")
    assert (comp, out) == ("src", "src.y") and ds == pytest.approx(1.0, rel=1e-9)
    assert find_sine_source(model, "src.offset")[0] == "src"
    assert find_sine_source(model, "sd.k") is None
    f = np.array([0.5, 1.59, 4.0])
    sw = bode_sweep(model, "F_off", "x", f, settle_periods=4, measure_periods=1,
                    points_per_period=64, progress=False)
    assert sw.meta["source"] == "src" and sw.meta["amplitude"] == 1.0
    np.testing.assert_allclose(np.abs(sw.response), np.abs(msd_G(f)), rtol=2e-3)
    np.testing.assert_allclose(np.angle(sw.response), np.angle(msd_G(f)), atol=4e-3)
    lin = bode_linear(model, "F_off", "x", f)            # the source's amplitude is zeroed
    np.testing.assert_allclose(lin.response, msd_G(f), rtol=1e-9)


def test_cutoff_of_a_first_order_response():
    model = sepp_net.compile(tank(V=1e-3, G=1e-8))
    tau = 1e-3 / (R_AIR * T_AIR * 1e-8)
    res = bode_linear(model, "supply.p", "p", log_frequencies(0.01, 10.0, 40),
                      params={"supply.p": 5e5})
    assert res.cutoff() == pytest.approx(1 / (2 * np.pi * tau), rel=1e-2)
    assert res.phase_deg[0] == pytest.approx(-np.degrees(np.arctan(2 * np.pi * 0.01 * tau)),
                                             abs=1e-6)
    head = res.to_csv().splitlines()[0]
    assert head == "f_Hz,gain_dB,phase_deg"


def test_cli_bode_both_methods(tmp_path, capsys):
    net = write_yaml(tmp_path, MSD_YAML)
    out, fig = tmp_path / "bode.csv", tmp_path / "bode.png"
    assert main(["bode", str(net), "--input", "F0", "--y", "x", "--f-min", "0.5",
                 "--f-max", "5", "--points", "5", "-o", str(out), "--plot", str(fig)]) == 0
    rows = list(csv.reader(out.open()))
    assert rows[0] == ["f_Hz", "gain_dB", "phase_deg"] and len(rows) == 6
    f = np.array([float(r[0]) for r in rows[1:]])
    g = np.array([float(r[1]) for r in rows[1:]])
    np.testing.assert_allclose(g, 20 * np.log10(np.abs(msd_G(f, d=4.0))), atol=1e-6)
    assert fig.stat().st_size > 10_000
    assert main(["bode", str(net), "--input", "src.offset", "--y", "x", "--method",
                 "sweep", "--f-min", "1", "--f-max", "2", "--points", "2",
                 "--amplitude", "0.5", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "via source 'src'" in text
    rows = list(csv.reader(out.open()))
    g = np.array([float(r[1]) for r in rows[1:]])
    np.testing.assert_allclose(g, 20 * np.log10(np.abs(msd_G([1.0, 2.0], d=4.0))), atol=0.02)
    assert main(["bode", str(net), "--input", "nope", "--y", "x"]) == 2
    assert main(["bode", str(net), "--input", "F0", "--y", "x", "--f-min", "2",
                 "--f-max", "1"]) == 2


def test_cli_steady_prints_states_and_eigenvalues(tmp_path, capsys):
    net = write_yaml(tmp_path, TANK_YAML)
    out, fig = tmp_path / "steady.csv", tmp_path / "poles.png"
    assert main(["steady", str(net), "--set", "supply.p=5 bar", "-o", str(out),
                 "--plot", str(fig)]) == 0
    text = capsys.readouterr().out
    p = (1e-8 * 5e5 + 1e-9 * 1e5) / 1.1e-8
    assert "tank.p" in text and "eigenvalues" in text and "tau" in text
    rows = {r[0]: r for r in csv.reader(out.open())}
    assert float(rows["p"][1]) == pytest.approx(p, rel=1e-9) and rows["p"][2] == "Pa"
    assert fig.stat().st_size > 5_000


def test_injected_sine_on_a_dae_matches_its_linearisation():
    """The sine is substituted into the algebraic equation too (g + c g³ = k x)."""
    model = sepp_net.compile(implicit_spring(k=100.0, c=1e-3, d=20.0))
    f = np.array([0.5, 2.0])
    lin = bode_linear(model, "F0", "x", f, params={"F0": 10.0})
    sw = bode_sweep(model, "F0", "x", f, params={"F0": 10.0}, amplitude=0.01,
                    points_per_period=64, measure_periods=1, progress=False)
    np.testing.assert_allclose(sw.gain_dB, lin.gain_dB, atol=0.01)
    np.testing.assert_allclose(sw.phase_deg, lin.phase_deg, atol=0.1)
