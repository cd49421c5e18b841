"""Signal blocks of issue 11 item 7 against closed forms: transfer function, Padé delay,
limited integrator, filtered derivative, slew-rate limiter."""
import cmath
import math

import numpy as np
import pytest

import sepp_net
from sepp_net.components.signal.dynamics import pade

TIGHT = dict(rtol=1e-9, atol=1e-11)


def _driven(source, block, src=None, **params):
    net = sepp_net.Netlist(name="blk")
    net.add("src", source, **(src or {}))
    net.add("blk", block, **params)
    net.connect("src.y", "blk.u")
    return net


def _run(net, times, **kw):
    return sepp_net.compile(net).simulate(t_grid=np.asarray(times, dtype=float), **kw)


def test_transfer_function_first_order_with_a_zero_step_response():
    """(s + 2)/(s + 1) on a unit step at 0: y = 2 - exp(-t) (y(0+) = 1: direct term)."""
    t = np.linspace(0.0, 3.0, 31)
    res = _run(_driven("signal.Step", "signal.TransferFunction", num=[1, 2], den=[1, 1]),
               t, **TIGHT)
    assert np.allclose(res["blk.y"], 2 - np.exp(-t), atol=1e-8)
    assert np.allclose(res["blk.x2"], 0.0)                       # dropped above the order


def test_transfer_function_second_order_step_response():
    """ω²/(s² + 2ζωs + ω²), ζ = 0.3, ω = 5, coefficients scaled by 2 (not monic):
    y = 1 - exp(-ζωt)(cos ω_d t + ζ/sqrt(1-ζ²) sin ω_d t), ω_d = ω sqrt(1-ζ²)."""
    z, w = 0.3, 5.0
    t = np.linspace(0.0, 3.0, 61)
    res = _run(_driven("signal.Step", "signal.TransferFunction", src={"height": 2.0},
                       num=[2 * w * w], den=[2, 4 * z * w, 2 * w * w]), t, **TIGHT)
    wd = w * math.sqrt(1 - z * z)
    ref = 1 - np.exp(-z * w * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t))
    assert np.allclose(res["blk.y"], 2 * ref, atol=1e-7)


@pytest.mark.parametrize("num, den, match", [
    ([1], [0, 1, 1], "leading coefficient"),
    ([1, 0, 0], [1, 1], "proper"),
    ([1], [1] * 10, "at most 8"),
])
def test_transfer_function_bad_coefficients_are_netlist_errors(num, den, match):
    with pytest.raises(sepp_net.NetlistError, match=match):
        sepp_net.compile(_driven("signal.Step", "signal.TransferFunction", num=num, den=den))


def _steady_phase(t, u, y, w):
    """Gain and phase of y relative to u = sin(w t) by least squares on (sin, cos)."""
    basis = np.column_stack([np.sin(w * t), np.cos(w * t)])
    (a, b), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return math.hypot(a, b), math.atan2(b, a)


@pytest.mark.parametrize("order", [1, 3, 5])
def test_pade_delay_phase_at_a_frequency_matches_the_formula(order):
    """[n/n] Padé of exp(-sT): gain 1, phase -2 arg P(jωT) (P the denominator), measured
    from the steady sine response; for ωT = 1 within 1e-3 rad of the true delay -ωT at n >= 3."""
    T, f = 0.05, 1 / (2 * math.pi * 0.05)                # ωT = 1
    w = 2 * math.pi * f
    t = np.linspace(0.0, 2.0, 4001)
    res = _run(_driven("signal.Sine", "signal.TransportDelay", src={"freq": f},
                       delay=T, order=order), t, **TIGHT)
    late = t > 1.0                                        # transient (~T) gone
    gain, phase = _steady_phase(t[late], None, res["blk.y"][late], w)
    num, den = pade(order)
    P = sum(c * (1j * w * T) ** k for k, c in enumerate(den[::-1]))
    assert gain == pytest.approx(1.0, abs=1e-6)
    assert phase == pytest.approx(-2 * cmath.phase(P), abs=1e-6)
    if order >= 3:
        assert phase == pytest.approx(-w * T, abs=1e-3)


def test_pade_delay_of_a_slow_ramp_lags_by_T():
    """A ramp a·t through any Padé delay: y = a (t - T) once the transient is over."""
    t = np.array([0.0, 1.0, 2.0])
    res = _run(_driven("signal.Ramp", "signal.TransportDelay", src={"duration": 10.0},
                       delay=0.2, order=4), t, **TIGHT)
    assert res["blk.y"][1:] == pytest.approx(0.1 * (t[1:] - 0.2), abs=1e-8)


def test_lim_integrator_clamps_and_leaves_at_the_reversal():
    """u = +2 for t < 1, -2 after; k = 1.5, limits [-1, 1.2], y0 = 0.3: y = 0.3 + 3 t up
    to the limit 1.2 (t = 0.3), held there (never above), then from t = 1
    y = 1.2 - 3 (t - 1) down to -1 at t = 1.7333, held there."""
    t = np.array([0.0, 0.2, 0.5, 0.99, 1.1, 1.5, 2.0, 3.0])
    res = _run(_driven("signal.Step", "signal.LimIntegrator",
                       src={"height": -4.0, "offset": 2.0, "t_step": 1.0},
                       k=1.5, y_min=-1.0, y_max=1.2, y0=0.3), t, **TIGHT)
    y = res["blk.y"]
    ref = np.where(t < 1.0, np.minimum(0.3 + 3 * t, 1.2), np.maximum(1.2 - 3 * (t - 1), -1.0))
    assert np.allclose(y, ref, atol=3e-6)                 # y_eps = 1e-6·2.2
    assert y.max() <= 1.2 and y.min() >= -1.0


def test_derivative_of_a_ramp():
    """k s/(T s + 1) on u = a t: y = k a (1 - exp(-t/T)); k = 2, T = 0.1, a = 0.5."""
    t = np.linspace(0.0, 1.0, 11)
    res = _run(_driven("signal.Ramp", "signal.Derivative", src={"height": 5.0, "duration": 10.0},
                       k=2.0, T=0.1), t, **TIGHT)
    assert np.allclose(res["blk.y"], 2 * 0.5 * (1 - np.exp(-t / 0.1)), atol=1e-8)


def test_slew_rate_limiter_slopes():
    """Step 0 -> 1 at t = 0.5 (rising 2/s): y = 2 (t - 0.5) while 1 - y > 2 Td; step down
    to -1 at t = 2 (falling 4/s): y = 1 - 4 (t - 2); settles on the targets."""
    t = np.array([0.5, 0.6, 0.8, 0.99, 2.0, 2.1, 2.4, 3.0])
    src = {"height": 1.0, "t_step": 0.5}
    net = sepp_net.Netlist(name="slew")
    net.add("s1", "signal.Step", **src)
    net.add("s2", "signal.Step", height=-2.0, t_step=2.0)
    net.add("sum", "signal.Sum")
    net.add("blk", "signal.SlewRateLimiter", rising=2.0, falling=4.0, Td=1e-3)
    net.connect("s1.y", "sum.u1")
    net.connect("s2.y", "sum.u2")
    net.connect("sum.y", "blk.u")
    y = _run(net, t, **TIGHT)["blk.y"]
    assert np.allclose(y[:4], 2 * (t[:4] - 0.5), atol=1e-9)
    assert y[4] == pytest.approx(1.0, abs=1e-9)
    assert np.allclose(y[5:7], 1 - 4 * (t[5:7] - 2), atol=1e-9)
    assert y[7] == pytest.approx(-1.0, abs=1e-9)


def test_compare_is_the_closed_form_smooth_step():
    """y = (1 + tanh((u - threshold)/width))/2 for greater, mirrored for less; a second
    signal as the reference."""
    t = np.array([0.0, 0.9, 0.99, 1.0, 1.01, 1.1, 2.0])          # u = t, threshold 1
    net = _driven("signal.Ramp", "signal.Compare", src={"height": 10.0, "duration": 10.0},
                  threshold=1.0, width=0.01)
    net.add("lt", "signal.Compare", operator="less", threshold=1.0, width=0.01)
    net.add("ref", "signal.Constant", k=1.5)
    net.add("vs", "signal.Compare", width=0.01)
    net.connect("src.y", "lt.u", "vs.u")
    net.connect("ref.y", "vs.ref")
    res = _run(net, t)
    step = 0.5 * (1 + np.tanh((t - 1.0) / 0.01))
    assert np.allclose(res["blk.y"], step, atol=1e-14)
    assert np.allclose(res["lt.y"], 1 - step, atol=1e-14)
    assert res["blk.y"][3] == 0.5 and res["blk.y"][-1] == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(res["vs.y"], 0.5 * (1 + np.tanh((t - 1.5) / 0.01)), atol=1e-14)


def test_logic_truth_tables_and_a_mid_value():
    """AND = u1 u2 u3, OR = 1 - (1-u1)(1-u2)(1-u3), NOT = 1 - u: exact on 0/1."""
    net = sepp_net.Netlist(name="logic")
    for a in (0, 1):
        for b in (0, 1):
            net.add(f"a{a}{b}", "signal.Constant", k=a)
            net.add(f"b{a}{b}", "signal.Constant", k=b)
            for op in ("And", "Or"):
                net.add(f"{op}{a}{b}", f"signal.{op}")
                net.connect(f"a{a}{b}.y", f"{op}{a}{b}.u1")
                net.connect(f"b{a}{b}.y", f"{op}{a}{b}.u2")
    net.add("half", "signal.Constant", k=0.5)
    net.add("not", "signal.Not")
    net.add("and3", "signal.And")
    net.connect("half.y", "not.u", "and3.u1", "and3.u2", "and3.u3")
    res = _run(net, [0.0, 1.0])
    for a in (0, 1):
        for b in (0, 1):
            assert np.all(res[f"And{a}{b}.y"] == (a and b))
            assert np.all(res[f"Or{a}{b}.y"] == (a or b))
    assert np.all(res["not.y"] == 0.5) and np.all(res["and3.y"] == 0.125)


def _noise(seed, t, **kw):
    net = sepp_net.Netlist(name="noise")
    net.add("src", "signal.BandLimitedNoise", seed=seed, **kw)
    return np.asarray(_run(net, t)["src.y"])


def test_band_limited_noise_spectrum_rms_and_seed():
    """rms 0.5, f_max 5 Hz, 64 cosines over 200 s at 50 Hz: (Hann-windowed) power above
    1.2 f_max is < 1e-5 of the total, about half of it is below f_max/2 (flat), the rms is 0.5 within 5 %, the same seed repeats the
    signal exactly and another seed does not."""
    t = np.arange(0.0, 200.0, 0.02)
    raw = _noise(7, t, rms=0.5, f_max=5.0, offset=1.0)
    y = raw - 1.0
    power = np.abs(np.fft.rfft(y * np.hanning(len(y)))) ** 2
    f = np.fft.rfftfreq(len(y), 0.02)
    assert power[f > 6.0].sum() < 1e-5 * power.sum()
    low = power[f <= 2.5].sum() / power.sum()                 # flat: half below f_max/2
    assert 0.4 < low < 0.6
    assert np.sqrt(np.mean(y ** 2)) == pytest.approx(0.5, rel=0.05)
    assert np.array_equal(_noise(7, t[:500], rms=0.5, f_max=5.0, offset=1.0), raw[:500])
    assert not np.allclose(_noise(8, t[:500], rms=0.5, f_max=5.0, offset=1.0), raw[:500])
