"""Textbook circuits: hand computations and figures for docs/circuits.md.

    python benchmarks/textbook_circuits.py          # writes docs/figures/circuit_*.png

The hand computations below are also used by ``tests/test_circuits_textbook.py``:

* single-acting cylinder on a 3/2 valve: quasi-static extension and return of an
  adiabatic chamber (energy balance d(pV) + (k−1) p dV = k R Ts dm with a choked ISO 6358
  inflow; isentropic blow-down through the exhaust path);
* regulator, tank and consumers: the steady balance of the proportional regulator;
* valve, 5 m hose and cylinder: the wave delay L/c, c = sqrt(k R T).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

ROOT = Path(__file__).resolve().parents[1]
NETLISTS = ROOT / "netlists"
FIGURES = ROOT / "docs" / "figures"
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import sepp_net  # noqa: E402

K, R, TS, ATM, RHO0, T0 = 1.4, 287.0, 293.15, 101325.0, 1.185, 293.15
P1_QN, P2_QN = 6e5 + ATM, 5e5 + ATM


def c_of_qn(qn, b):
    """ISO 6358 C from the standard nominal flow (6 → 5 bar gauge)."""
    return qn / (P1_QN * math.sqrt(1.0 - ((P2_QN / P1_QN - b) / (1.0 - b)) ** 2))


def iso_flow(C, p1, p2, T1, b):
    """ISO 6358 mass flow p1 → p2 at upstream temperature T1."""
    r = p2 / p1
    f = 1.0 if r <= b else math.sqrt(max(0.0, 1.0 - ((r - b) / (1.0 - b)) ** 2))
    return C * RHO0 * p1 * math.sqrt(T0 / T1) * f


def first_order_valve_delay(tau, overlap):
    """∫(1 − y) dt of an edge opening y = (x − o)/(1 − o) behind a first-order spool
    x = 1 − e^(−t/τ): τ (1 + ln(1/(1 − o))) (the lag a full opening would need)."""
    return tau * (1.0 + math.log(1.0 / (1.0 - overlap)))


# -- single-acting cylinder ------------------------------------------------------------------
SAC = dict(ps=7.01325e5, qn=30 / 60000, qn_ex=60 / 60000, b=0.3, tau=5e-3, overlap=0.1,
           D=0.04, L=0.1, V0=10e-6, F0=60.0, k=600.0, Fc=5.0)


def sac_times(x_ext=0.98, x_ret=0.02, T_hold=None, **over):
    """(t_extend, t_return) [s] of the adiabatic single-acting cylinder, by hand.

    Extension, quasi-static (p(x) = p_atm + (F0 + k x + Fc)/A) with the choked inflow
    ṁ = C ρ0 ps (the chamber stays below b ps): from d(pV) + (k−1) p dV = k R Ts dm,
    t = [p V |_x − p_atm V0 + (k−1) ∫ p A dx]/(k R Ts ṁ), to x = x_ext L.
    Hold: the chamber fills at constant V_L to ps, m_f = m_L + V_L (ps − p_L)/(k R Ts).
    Return: isentropic outflow from (ps, T_f = ps V_L/(m_f R)), m = V ps^(1−1/k) p^(1/k)/(R T_f),
    ṁ_out = ISO(C_ex, p, p_atm, T(p)); first at V_L down to p = p_atm + (F0 + k L − Fc)/A,
    then quasi-statically along p(x) = p_atm + (F0 + k x − Fc)/A to x = x_ret L;
    ``T_hold`` replaces T_f (e.g. Ts: a hold long enough for the walls to cool the gas);
    t = ∫ −dm/ṁ_out. Both times add the valve's opening lag τ (1 + ln 1/(1 − o)).
    """
    s = {**SAC, **over}
    A = math.pi * s["D"] ** 2 / 4
    C, C_ex = c_of_qn(s["qn"], s["b"]), c_of_qn(s["qn_ex"], s["b"])
    lag = first_order_valve_delay(s["tau"], s["overlap"])
    p_ext = lambda x: ATM + (s["F0"] + s["k"] * x + s["Fc"]) / A
    V = lambda x: s["V0"] + A * x
    m_in = C * RHO0 * s["ps"]
    assert p_ext(s["L"]) < s["b"] * s["ps"], "the hand formula needs a choked inflow"

    def energy(x):       # k R Ts × (mass taken in) to reach x
        return p_ext(x) * V(x) - ATM * s["V0"] + (K - 1) * quad(lambda u: p_ext(u) * A, 0, x)[0]
    t_ext = energy(x_ext * s["L"]) / (K * R * TS * m_in) + lag

    L = s["L"]
    m_L = ATM * s["V0"] / (R * TS) + energy(L) / (K * R * TS)
    m_f = m_L + V(L) * (s["ps"] - p_ext(L)) / (K * R * TS)
    T_f = s["ps"] * V(L) / (m_f * R) if T_hold is None else T_hold
    T_of = lambda p: T_f * (p / s["ps"]) ** ((K - 1) / K)
    mass = lambda p, vol: vol * s["ps"] ** (1 - 1 / K) * p ** (1 / K) / (R * T_f)
    out = lambda p: iso_flow(C_ex, p, ATM, T_of(p), s["b"])
    p_ret = lambda x: ATM + (s["F0"] + s["k"] * x - s["Fc"]) / A
    # phase 1: blow-down at V_L; dm/dp = m/(k p)
    t1 = quad(lambda p: mass(p, V(L)) / (K * p) / out(p), p_ret(L), s["ps"])[0]

    def dm_dx(x, h=1e-7):
        return (mass(p_ret(x + h), V(x + h)) - mass(p_ret(x - h), V(x - h))) / (2 * h)
    t2 = quad(lambda x: dm_dx(x) / out(p_ret(x)), x_ret * L, L)[0]
    return t_ext, t1 + t2 + lag


def crossing(t, y, level, after=0.0, rising=True):
    """First time after ``after`` at which y crosses ``level`` (linear interpolation)."""
    ok = (t >= after) & ((y >= level) if rising else (y <= level))
    i = int(np.argmax(ok))
    if not ok[i]:
        raise ValueError(f"never crosses {level}")
    return float(np.interp(level, *(([y[i - 1], y[i]], [t[i - 1], t[i]]) if rising
                                     else ([y[i], y[i - 1]], [t[i], t[i - 1]]))))


def sac_measured(res, t_on, t_off, L=SAC["L"]):
    """(t_extend, t_return) of a run: command edges to x = 0.98 L and back to 0.02 L."""
    t, x = res.time, res["x"]
    return (crossing(t, x, 0.98 * L, t_on) - t_on,
            crossing(t, x, 0.02 * L, t_off, rising=False) - t_off)


# -- regulator, tank and consumers ------------------------------------------------------------
REG = dict(ps=8e5, qn=300 / 60000, b=0.3, p_set=4e5, band=0.5e5, tau=0.02, V=2e-3,
           C_use1=1e-9, qn_use2=150 / 60000, tau_use2=5e-3, overlap=0.1)


def reg_flows(pA, y, s, demand):
    """(regulator, consumer) mass flows at tank pressure pA, diaphragm y (all at Ts)."""
    m_reg = iso_flow(c_of_qn(s["qn"], s["b"]) * y, s["ps"], pA, TS, s["b"])
    m_use = iso_flow(s["C_use1"], pA, ATM, TS, s["b"])
    if demand:
        m_use += iso_flow(c_of_qn(s["qn_use2"], s["b"]), pA, ATM, TS, s["b"])
    return m_reg, m_use


def reg_steady(demand, **over):
    """Steady tank pressure: ISO(C y, ps, pA) = consumers, y = (p_set − (pA − p_atm))/band."""
    s = {**REG, **over}
    y_of = lambda pA: (s["p_set"] - (pA - ATM)) / s["band"]

    def balance(pA):
        m_reg, m_use = reg_flows(pA, y_of(pA), s, demand)
        return m_reg - m_use
    return brentq(balance, ATM + s["p_set"] - s["band"] + 1.0, ATM + s["p_set"] - 1e-3)


def reg_linear_step_time(fraction=0.63, **over):
    """Time for the tank pressure to cover ``fraction`` of the droop after the demand
    opens, from the model linearised at the new steady state (states δp, δy):
    (V/(R T)) δṗ = K_y δy − G δp − δṁ_demand, τ δẏ = −δp/band − δy, with K_y = ∂ṁ_reg/∂y
    and G = ∂(ṁ_use − ṁ_reg)/∂p by central differences of the ISO formulas; plus the
    opening lag of the demand valve, τ (1 + ln 1/(1 − o))."""
    from scipy.linalg import expm
    s = {**REG, **over}
    p1 = reg_steady(True, **s)
    y1 = (s["p_set"] - (p1 - ATM)) / s["band"]
    h, hy = 1.0, 1e-6
    K_y = (reg_flows(p1, y1 + hy, s, True)[0] - reg_flows(p1, y1 - hy, s, True)[0]) / (2 * hy)
    net = lambda pA: reg_flows(pA, y1, s, True)[1] - reg_flows(pA, y1, s, True)[0]
    G = (net(p1 + h) - net(p1 - h)) / (2 * h)
    Ct = s["V"] / (R * TS)
    A = np.array([[-G / Ct, K_y / Ct], [-1.0 / (s["band"] * s["tau"]), -1.0 / s["tau"]]])
    p0 = reg_steady(False, **s)
    x0 = np.array([p0 - p1, -(p0 - ATM - s["p_set"]) / s["band"] - y1])
    dt, n = 1e-4, 20000
    step = expm(A * dt)
    dev = np.empty(n)
    x = x0
    for i in range(n):
        dev[i] = x[0]
        x = step @ x
    ts = dt * np.arange(n)
    t_lin = float(np.interp(1.0 - fraction, dev[::-1] / dev[0], ts[::-1]))
    return t_lin + first_order_valve_delay(s["tau_use2"], s["overlap"])


# -- figures (the style of sepp_net/plot.py: the model's name in the title, units on every
# axis and curve) ---------------------------------------------------------------------------
def _axes(n):
    from sepp_net.plot import figure
    fig = figure()
    return fig, fig.subplots(n, 1, sharex=True)


def _coil_axis(ax, res, name="coil"):
    """The valve coil (0/1) on a right-hand axis of ``ax``, dotted."""
    from sepp_net.plot import labelled
    twin = ax.twinx()
    line, = twin.step(res.time, res[name], ":", where="post", color="0.4", lw=1,
                      label=labelled(name, res.unit(name)))
    twin.set_ylabel(labelled(f"{name} (0 off, 1 on)", res.unit(name)))
    twin.set_ylim(-0.05, 1.6)
    return line


def figure_single_acting(path):
    from sepp_net.plot import finish, labelled, saved, titled
    model = sepp_net.compile(sepp_net.load(NETLISTS / "single_acting_cylinder.yaml"))
    res = model.simulate()
    res0 = model.simulate(params={"h": 0.0})
    t_ext, t_ret = sac_times()
    fig, (ax1, ax2) = _axes(2)
    ax1.plot(res.time, res["x"] * 1e3, label="x [mm], h = 50 W/(m² K)")
    ax1.plot(res0.time, res0["x"] * 1e3, "--", label="x [mm], adiabatic")
    for t_mark, lab in ((0.1 + t_ext, "hand: extended"), (1.6 + t_ret, "hand: returned")):
        ax1.axvline(t_mark, color="k", lw=0.8, ls=":")
        ax1.text(t_mark, 50, " " + lab, fontsize=8)
    finish(ax1, ylabel="rod x [mm]")
    ax2.plot(res.time, res["p"] / 1e5, label=labelled("chamber p", "Pa"))
    coil = _coil_axis(ax2, res)
    finish(ax2, "time [s]", "p (absolute) [bar]")
    ax2.legend(handles=ax2.get_lines() + [coil], loc="upper right", fontsize="small")
    fig.suptitle(titled(model.netlist.name, "3/2 valve, extend and return"))
    return saved(fig, path)


def figure_regulator(path):
    from sepp_net.plot import finish, saved, titled
    model = sepp_net.compile(sepp_net.load(NETLISTS / "regulator_tank.yaml"))
    res = model.simulate()
    p0, p1 = reg_steady(False), reg_steady(True)
    fig, (ax1, ax2) = _axes(2)
    ax1.plot(res.time, res["p"] / 1e5, label="receiver p [bar]")
    ax1.axhline(p0 / 1e5, color="k", lw=0.8, ls=":", label="hand: steady, base load [bar]")
    ax1.axhline(p1 / 1e5, color="k", lw=0.8, ls="--",
                label="hand: steady, both consumers [bar]")
    ax1.axhline((ATM + REG["p_set"]) / 1e5, color="r", lw=0.8, label="set pressure [bar]")
    ax1.set_ylim(4.7, 5.1)
    finish(ax1, ylabel="p (absolute) [bar]")
    for n, lab in (("m_flow_reg", "regulator"), ("m_flow_use1", "base consumer"),
                   ("m_flow_use2", "switched consumer")):
        ax2.plot(res.time, res[n] * 1e3, label=f"{lab} [g/s]")
    finish(ax2, "time [s]", "mass flow [g/s]")
    fig.suptitle(titled(model.netlist.name, "2 L receiver, a demand step: droop and "
                        "recovery"))
    return saved(fig, path)


def hose_delay(res, t_on, delta=0.1e5):
    """Front delay along the hose: p rises by δ at the valve end, by 2δ at the cylinder
    (a nearly closed end, where the front doubles)."""
    t = res.time
    return (crossing(t, res["p_cyl"], ATM + 2 * delta, t_on)
            - crossing(t, res["p_valve"], ATM + delta, t_on))


def figure_hose(path):
    from sepp_net.plot import finish, saved, titled
    model = sepp_net.compile(sepp_net.load(NETLISTS / "hose_cylinder.yaml"))
    res = model.simulate()
    lc = 5.0 / math.sqrt(K * R * TS)
    fig, (ax1, ax2) = _axes(2)
    ax1.plot(res.time * 1e3, res["p_valve"] / 1e5, label="hose inlet (valve) p [bar]")
    ax1.plot(res.time * 1e3, res["p_cyl"] / 1e5, label="cylinder chamber p [bar]")
    t_a = crossing(res.time, res["p_valve"], ATM + 0.1e5, 0.01)
    ax1.axvline(t_a * 1e3, color="k", lw=0.8, ls=":")
    ax1.axvline((t_a + lc) * 1e3, color="k", lw=0.8, ls="--",
                label=f"inlet front + L/c = {lc * 1e3:.1f} ms")
    ax1.set_xlim(0, 120)
    finish(ax1, ylabel="p (absolute) [bar]")
    ax2.plot(res.time * 1e3, res["x"] * 1e3, label="rod x [mm]")
    finish(ax2, "time [ms]", "x [mm]")
    fig.suptitle(titled(model.netlist.name, "3/2 valve, 5 m hose (6 mm, 20 cells), "
                        "single-acting cylinder"))
    return saved(fig, path)


def main():
    FIGURES.mkdir(parents=True, exist_ok=True)
    figure_single_acting(FIGURES / "circuit_single_acting.png")
    figure_regulator(FIGURES / "circuit_regulator.png")
    figure_hose(FIGURES / "circuit_hose.png")


if __name__ == "__main__":
    main()
