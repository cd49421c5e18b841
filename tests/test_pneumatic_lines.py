"""pneumatic.Line (lumped hose), pneumatic.Tank and pneumatic.Compressor against closed forms:
the wave delay L/c and the quarter-wave resonance c/(4 L) with c = sqrt(k R T), the
isothermal laminar pressure drop p_a² − p_b² = 64 μ L ṁ R T/(D² A) (Hagen–Poiseuille),
and the exponential charging of a tank by a linear compressor characteristic."""
import math

import numpy as np
import pytest

import sepp_net
from sepp_net.components.pneumatic.line import friction_f_re, sound_speed

K, R, T20, ATM = 1.4, 287.0, 293.15, 101325.0
C_SOUND = math.sqrt(K * R * T20)          # 343.2 m/s


def closed_line(p_line, t_step=None, **line):
    """A line closed at a, its b end on a pressure source (a 1 → 1.3 bar ramp of 0.5 ms
    at t_step when given)."""
    net = sepp_net.Netlist(name="line")
    net.add("line", "pneumatic.Line", p0=p_line, **line)
    net.add("src", "pneumatic.PressureSource", p="1 atm")
    net.connect("src.port", "line.b")
    if t_step is not None:
        net.add("ramp", "signal.Ramp", offset=ATM, height=0.3e5, duration=5e-4, t_start=t_step)
        net.connect("ramp.y", "src.p_in")
    return sepp_net.compile(net)


def test_sound_speed_is_sqrt_k_r_t():
    """c = sqrt(1.4 × 287 × 293.15) = 343.2 m/s."""
    assert sound_speed(T20) == pytest.approx(343.2, abs=0.05)


def test_front_delay_is_length_over_sound_speed():
    """A 0.3 bar front entering at b reaches the closed end a after L/c = 5/343.2 =
    14.57 ms, where it doubles: p_a crosses p0 + 0.3 bar at t_step + 0.25 ms + L/c (±2 %)."""
    model = closed_line("1 atm", t_step=2e-3, length=5.0, diameter=0.01, N=20, h=0.0)
    res = model.simulate(t_end=0.03, output_step=2e-5, rtol=1e-7, atol=1e-6)
    t, pa = res.time, res["line.p1"]
    i = np.argmax(pa > ATM + 0.3e5)
    t_cross = np.interp(ATM + 0.3e5, pa[i - 1:i + 1], t[i - 1:i + 1])
    delay = t_cross - (2e-3 + 2.5e-4)
    assert delay == pytest.approx(5.0 / C_SOUND, rel=0.02)
    assert np.all(pa[t < 2e-3 + 0.5 * 5.0 / C_SOUND] < ATM + 0.01e5)    # nothing arrives early


def test_closed_line_resonates_at_the_quarter_wave_frequency():
    """Line at 1.05 bar released onto a 1 atm source: p_a oscillates at f1 = c/(4 L) =
    17.16 Hz for L = 5 m (N = 20 cells: (4N/π) sin(π/4N) = 0.99974; laminar damping
    shifts it < 0.1 %); measured from the zero crossings of p_a − p_atm over 3 periods."""
    model = closed_line("1.05 bar", length=5.0, diameter=0.01, N=20, h=0.0)
    res = model.simulate(t_end=0.25, output_step=5e-5, rtol=1e-7, atol=1e-6)
    t, d = res.time, res["line.p1"] - ATM
    idx = np.nonzero(np.diff(np.sign(d)) != 0)[0]
    tc = [t[i] - d[i] * (t[i + 1] - t[i]) / (d[i + 1] - d[i]) for i in idx]
    period = (tc[6] - tc[0]) / 3.0
    assert 1.0 / period == pytest.approx(C_SOUND / (4 * 5.0), rel=0.01)


def test_line_conserves_mass_and_holds_its_volume():
    """Σ p_i V_i/(R T_i) over the cells (V_1 = A ΔL/2, V_i = A ΔL, ΔL = L/(N − 1/2), total
    A L) changes by exactly what leaves through b: −∫ ṁ_b dt (the released closed line)."""
    L, D, n = 5.0, 0.01, 20
    res = closed_line("1.05 bar", length=L, diameter=D, N=n, h=50.0).simulate(
        t_end=0.1, output_step=1e-5, rtol=1e-9, atol=1e-9)
    A, dL = math.pi * D ** 2 / 4, L / (n - 0.5)
    vols = [A * dL / 2] + [A * dL] * (n - 1)
    assert sum(vols) == pytest.approx(A * L, rel=1e-12)
    mass = sum(V * res[f"line.p{i + 1}"] / (R * res[f"line.T{i + 1}"]) for i, V in enumerate(vols))
    assert mass[0] == pytest.approx(1.05e5 * A * L / (R * T20), rel=1e-12)
    out = np.concatenate([[0.0], np.cumsum(np.diff(res.time) * 0.5 * (
        res["line.m_flow_b"][1:] + res["line.m_flow_b"][:-1]))])
    assert np.max(np.abs(mass - mass[0] + out)) < 1e-4 * (mass[0] - mass[-1])


@pytest.mark.parametrize("n", [1, 10])
def test_laminar_steady_pressure_drop_is_hagen_poiseuille(n):
    """Compressor feeding ~3e-5 kg/s through 5 m of 4 mm line to the atmosphere (Re ≈ 500):
    isothermal steady state p_a² − p_b² = 64 μ L ṁ R T/(D² A), for any N (exact for the
    cells: the mean-density friction telescopes)."""
    net = sepp_net.Netlist(name="hp")
    net.add("comp", "pneumatic.Compressor", q_fad=3e-5 / 1.185, p_max="100 bar")
    net.add("line", "pneumatic.Line", length=5.0, diameter=0.004, N=n, h=50.0)
    net.add("atm", "pneumatic.Atmosphere")
    net.connect("comp.port", "line.a")
    net.connect("line.b", "atm.port")
    res = sepp_net.compile(net).simulate(t_end=3.0, output_step=1e-2, rtol=1e-9, atol=1e-10)
    m = float(res["line.m_flow_b"][-1])
    D, mu = 0.004, 1.8552e-5
    A = math.pi * D ** 2 / 4
    Re = m * D / (A * mu)
    assert 400 < Re < 600
    dp2 = 64 * mu * 5.0 * m * R * T20 / (D ** 2 * A)
    assert float(res["line.p1"][-1]) == pytest.approx(math.sqrt(ATM ** 2 + dp2), rel=1e-6)
    assert float(res["line.p1"][-1]) - ATM > 300.0


def test_friction_factor_laminar_and_turbulent_limits():
    """f·Re = 64 in laminar flow; at Re = 1e5 in a smooth pipe it is Haaland's
    1/√f = −1.8 log10(6.9/Re) (f = 0.01782) to 1e-6."""
    assert float(friction_f_re(100.0, 0.0)) == pytest.approx(64.0, rel=1e-9)
    f_h = 1.0 / (-1.8 * math.log10(6.9 / 1e5)) ** 2
    assert f_h == pytest.approx(0.01782, rel=1e-3)
    assert float(friction_f_re(1e5, 0.0)) / 1e5 == pytest.approx(f_h, rel=1e-6)


def test_compressor_charges_an_isothermal_tank_exponentially():
    """ṁ = ρ0 q (p_max − p)/(p_max − p_atm) into V at T: p(t) = p_max − (p_max − p0)
    e^(−t/τ), τ = V (p_max − p_atm)/(R T ρ0 q) = 6.01 s for 2 L, 200 l/min, 11 bar."""
    net = sepp_net.Netlist(name="comp")
    net.add("comp", "pneumatic.Compressor", q_fad="200 l/min", p_max="11 bar")
    net.add("tank", "pneumatic.Tank", V="2 L", p0="1 atm", heat="isothermal")
    net.connect("comp.port", "tank.a")
    res = sepp_net.compile(net).simulate(t_end=10.0, output_step=1e-2, rtol=1e-9)
    tau = 2e-3 * (11e5 - ATM) / (R * T20 * 1.185 * 200 / 60000)
    assert tau == pytest.approx(6.01, abs=0.01)
    p_th = 11e5 - (11e5 - ATM) * np.exp(-res.time / tau)
    assert np.max(np.abs(res["tank.p"] / p_th - 1)) < 1e-6
