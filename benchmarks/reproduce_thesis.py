"""Reproduce the SEPP thesis's simulation results with the shipped netlists.

    python benchmarks/reproduce_thesis.py            # everything: report + figures
    python benchmarks/reproduce_thesis.py --no-figures

Writes ``docs/thesis_reproduction.md`` (thesis value, ours, ratio) and
``docs/figures/thesis_*.png`` (the schemes' responses in the style of the thesis's
Amesim figures). Sources: the SEPP thesis (Cococi 2023, ch. 4-5) and the
equations of docs/physics.md. No parameter is fitted: the netlists hold the stated thesis
data and this project's proposals (scenario sets S1-S5) for what the thesis leaves
unstated.

The functions below are also used by ``tests/test_thesis.py``.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
NETLISTS = ROOT / "netlists"
DOCS = ROOT / "docs"
FIGURES = DOCS / "figures"
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import sepp_net  # noqa: E402
from sepp_net.analysis.metrics import step_metrics  # noqa: E402

V_PER_M = 25.0           # transducer, thesis §5.4 / §5.5

# -- thesis numbers --------------------------------------------------------------------
# Table 5.2: Kp -> step [V] -> (T, Td, Tr, Ts) [s]
THESIS_5_2 = {
    2: {0.1: (1.979, 0.86, 3.342, 6.81), 1.0: (1.083, 0.08, 2.431, 6.5), 10.0: (1.397, 0.02, 3.0, 6.8)},
    4: {0.1: (0.974, 0.4, 1.734, 3.3), 1.0: (0.534, 0.04, 1.215, 3.5), 10.0: (1.397, 0.02, 2.21, 4.11)},
    5: {0.1: (0.769, 0.31, 1.388, 3.19), 1.0: (0.436, 0.03, 0.982, 3.02), 10.0: (1.397, 0.02, 2.13, 4.08)},
    6: {0.1: (0.631, 0.26, 1.156, 2.91), 1.0: (0.366, 0.03, 0.816, 2.49), 10.0: (1.397, 0.02, 2.08, 3.38)},
    8: {0.1: (0.471, 0.19, 0.859, 3.5), 1.0: (0.258, 0.02, 0.594, 2.03), 10.0: (1.397, 0.02, 2.04, 3.02)},
    10: {0.1: (0.375, 0.15, 0.722, 2.51), 1.0: (0.226, 0.02, 0.508, 2.51), 10.0: (1.397, 0.02, 2.04, 2.74)},
    12: {0.1: (0.316, 0.12, 0.535, 3.5), 1.0: (0.18, 0.02, 0.428, 3.51), 10.0: (1.397, 0.02, 2.04, 2.58)},
}
KPS = sorted(THESIS_5_2)
STEPS = (0.1, 1.0, 10.0)
# Table 5.3: (T, Tr, Ts) [s], error [mm]
THESIS_5_3 = {"symmetric": (1.13, 2.45, 4.8, 0.0), "asymmetric": (0.51, 1.15, 1.92, 0.0)}
# Proto numbers (an independent SciPy model of the same equations) for comparison
PROTO_5_2 = {(2, 0.1): 1.704, (5, 0.1): 0.688, (10, 0.1): 0.316, (2, 1.0): 0.916,
             (5, 1.0): 0.349, (8, 1.0): 0.211, (2, 10.0): 1.246, (5, 10.0): 1.205,
             (12, 10.0): 1.205}
PROTO_5_3 = {"symmetric": (1.127, 2.889, 5.04), "asymmetric": (0.422, 1.052, 2.22)}
THESIS_CUTOFF_HZ = 0.2
PROTO_CUTOFF = {5.0: 0.17, 2.0: 0.28, 0.5: 0.36}
BODE_FREQS = (0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.7)


def _model(name: str):
    return sepp_net.compile(sepp_net.load(NETLISTS / name))


_CACHE: dict[str, object] = {}


def model(name: str):
    """The compiled netlist ``netlists/<name>`` (compiled once per process)."""
    if name not in _CACHE:
        _CACHE[name] = _model(name)
    return _CACHE[name]


# -- Table 5.2 -------------------------------------------------------------------------
def step_response(kp: float, step: float, t_end: float = 15.0, cd: float | None = None):
    """closed_loop.yaml: a ``step`` [V] reference step from rest at x = 0 with gain kp."""
    params = {"kp": kp, "u_ref": step}
    if cd is not None:
        params["valve.cd"] = cd
    return model("closed_loop.yaml").simulate(t_end=t_end, params=params)


def step_row(res, step: float, t_tail: float = 3.0) -> dict:
    """T63 / T90 / Ts (2 %) of x for a step of ``step`` volts, and whether it oscillates
    (peak-to-peak over the last ``t_tail`` s above 2 % of the step: no settling)."""
    m = step_metrics(res.time, res["x"], t_step=0.0, y_ref=step / V_PER_M).to_dict()
    tail = res["x"][res.time >= res.time[-1] - t_tail]
    osc = float(np.ptp(tail)) / (step / V_PER_M)
    m["oscillating"] = osc > 0.02
    m["tail_pp"] = osc
    if m["oscillating"]:
        m["Ts"] = math.nan
    return m


def table_5_2(cd: float | None = None, kps=KPS, steps=STEPS) -> dict:
    """{(kp, step): metrics} for closed_loop.yaml (valve Cd from the netlist, or ``cd``)."""
    return {(kp, s): step_row(step_response(kp, s, cd=cd), s) for s in steps for kp in kps}


# -- Table 5.3 -------------------------------------------------------------------------
def table_5_3() -> dict:
    """{"symmetric"|"asymmetric": metrics} of the §5.5 1 V (40 mm) step."""
    out = {}
    for kind in ("symmetric", "asymmetric"):
        res = model(f"cylinder_{kind}.yaml").simulate()
        m = step_metrics(res.time, res["x"], t_step=0.0, y_ref=0.04).to_dict()
        m["error_mm"] = (0.04 - res["x"][-1]) * 1e3
        m["res"] = res
        out[kind] = m
    return out


# -- Bode (§5.4) -----------------------------------------------------------------------
def first_harmonic(t, y, f: float) -> complex:
    """Complex amplitude of the first harmonic of y at frequency f over whole periods."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    e = np.exp(-2j * np.pi * f * t)
    return 2.0 * np.trapezoid(y * e, t) / (t[-1] - t[0])


def sine_response(f: float, amp: float = 5.0, offset: float = 5.0, periods: int = 4,
                  measure: int = 2, ppp: int = 400, kp: float = 5.0) -> complex:
    """closed_loop_sine.yaml from rest (x = 0, chambers at 1 atm): the reference starts at
    offset − amp and swings ``periods`` times; the gain x_V/ref (first harmonic over the
    last ``measure`` periods). This is the checks of tests/test_thesis.py's method (Proto)."""
    T = 1.0 / f
    res = model("closed_loop_sine.yaml").simulate(
        t_end=periods * T, output_step=T / ppp,
        params={"ref_freq": f, "ref_amp": amp, "ref_offset": offset, "kp": kp})
    k = res.time >= (periods - measure) * T - 1e-9
    return (first_harmonic(res.time[k], res["x_V"][k], f)
            / first_harmonic(res.time[k], res["ref"][k], f))


def cutoff(freqs, gains_dB, drop: float = 3.0) -> float:
    """First frequency where the gain is ``drop`` dB below its low-frequency value
    (log-linear interpolation), NaN if it never drops that far."""
    f, g = np.asarray(freqs, float), np.asarray(gains_dB, float)
    level = g[0] - drop
    below = np.nonzero(g <= level)[0]
    if not len(below) or below[0] == 0:
        return math.nan
    k = int(below[0])
    frac = (g[k - 1] - level) / (g[k - 1] - g[k])
    return float(10 ** (np.log10(f[k - 1]) + frac * (np.log10(f[k]) - np.log10(f[k - 1]))))


def bode(amp: float = 5.0, freqs=BODE_FREQS, offset: float = 5.0) -> dict:
    G = np.array([sine_response(f, amp, offset) for f in freqs])
    gain = 20 * np.log10(np.abs(G))
    phase = np.degrees(np.unwrap(np.angle(G)))
    return {"f": np.asarray(freqs, float), "gain_dB": gain, "phase_deg": phase,
            "cutoff": cutoff(freqs, gain)}


def bode_library(amp: float = 5.0, freqs=BODE_FREQS):
    """The same sweep with sepp_net.analysis.frequency.bode_sweep (each point starts from
    the steady state at the offset that the library's steady_state finds), or None if
    the analysis is not available."""
    try:
        from sepp_net.analysis.frequency import bode_sweep
    except ImportError:
        return None
    try:
        b = bode_sweep(model("closed_loop_sine.yaml"), "ref_offset", "x_V", list(freqs),
                       params={"ref.phase": 0.0}, amplitude=amp, progress=False)
    except Exception as exc:  # report, don't crash the whole reproduction
        return {"error": f"{type(exc).__name__}: {exc}"}
    return {"f": b.f_Hz, "gain_dB": b.gain_dB, "phase_deg": b.phase_deg,
            "cutoff": b.cutoff()}


# -- static characteristic (Fig. 5.4) ---------------------------------------------------
def hysteresis(amp: float) -> dict:
    """closed_loop_triangle.yaml, 0 -> amp -> 0 V at 0.05 Hz, two periods; the second
    period's x_V against ref, and the largest gap between the branches (in % of amp)."""
    res = model("closed_loop_triangle.yaml").simulate(params={"ref_amp": amp})
    t = res.time
    k = t >= 20.0 - 1e-9
    ref, xv = res["ref"][k], res["x_V"][k]
    tt = t[k]
    up = tt < 30.0
    levels = np.linspace(0.1, 0.9, 9) * amp
    gaps = []
    for lv in levels:
        xu = np.interp(lv, ref[up], xv[up])
        order = np.argsort(ref[~up])
        xd = np.interp(lv, ref[~up][order], xv[~up][order])
        gaps.append(xd - xu)
    return {"res": res, "ref": ref, "x_V": xv, "gap_pct": 100 * max(np.abs(gaps)) / amp,
            "lag_max": float(np.max(np.abs(ref - xv)))}


# -- §5.6 ------------------------------------------------------------------------------
def butterfly(t_settled: float = 20.0) -> dict:
    """butterfly_diffusers.yaml: the supply flow and the disc after start-up."""
    m = model("butterfly_diffusers.yaml")
    res = m.simulate()
    set_point = m.parameters["m_flow_set"]
    k = res.time >= t_settled
    mf = res["m_flow"][k]
    pc = res["p_compressor"][k]
    return {"res": res, "set": set_point, "min": float(mf.min()), "max": float(mf.max()),
            "dev_pct": float(100 * np.max(np.abs(mf - set_point)) / set_point),
            "angle_deg": (float(np.degrees(res["angle"][k].min())),
                          float(np.degrees(res["angle"][k].max()))),
            "p_comp": (float(pc.min()), float(pc.max())),
            "p_swing_pct": float(100 * (pc.max() - pc.min()) / 2 / pc.mean()),
            "diffusers": [float(np.mean(res[f"m_flow_d{i}"][k])) for i in (1, 2, 3)],
            "p_manifold": (float(res["p_manifold"][k].min()),
                           float(res["p_manifold"][k].max())),
            "t_settled": t_settled}


# -- §4.4 / docs/physics.md §Volume -------------------------------------------------------------
def valve_chamber_checks() -> dict:
    """Full-opening charge (u = +10 V) and blow-down (8 bar, u = -10 V) of the 1 L chamber
    against the closed forms of docs/physics.md §Volume (cases A and B)."""
    m = model("valve_chamber.yaml")
    out = {}
    r = m.simulate(t_end=1.0, params={"u_cmd": 10.0, "period": 4.0})
    p, t = r["p"], r.time
    p_cr = 0.528282 * 8e5
    k = int(np.argmax(p >= p_cr))
    out["t_cr"] = float(np.interp(p_cr, p[k - 1:k + 1], t[k - 1:k + 1]))
    out["T_cr"] = float(r["T"][k])
    j0, j1 = np.searchsorted(t, 0.05), np.searchsorted(t, 0.15)
    out["dpdt"] = float((p[j1] - p[j0]) / (t[j1] - t[j0]))
    r = m.simulate(t_end=0.3, params={"u_cmd": -10.0, "period": 4.0, "p0": 8e5})
    out["blowdown"] = {tt: (float(np.interp(tt, r.time, r["p"])),
                            float(np.interp(tt, r.time, r["T"]))) for tt in (0.05, 0.1, 0.2)}
    out["res_1V"] = m.simulate(params={"u_cmd": 1.0})
    out["res_3V"] = m.simulate(params={"u_cmd": 3.0})
    return out


# -- figures ---------------------------------------------------------------------------
AMESIM_COLORS = ["#d62728", "#2ca02c", "#1f77b4", "#9467bd", "#ff7f0e", "#8c564b"]


def _figure(nrows, ncols, size, title=None, sharex=False):
    """``sharex``: the panels of a column share their x axis (time), labelled once."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    fig = Figure(figsize=size, layout="constrained")
    axes = np.atleast_2d(fig.subplots(nrows, ncols, squeeze=False,
                                      sharex="col" if sharex else False))
    for k, ax in enumerate(axes.flat):
        ax.grid(True, linestyle=":", color="0.6", linewidth=0.7)
        ax.set_prop_cycle(color=AMESIM_COLORS)
        ax.tick_params(labelsize=8)
        ax.set_title(f"{chr(ord('a') + k)})", loc="left", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig, axes


def _plain_log_ticks(ax, xticks=None):
    """Plain numbers (0.2, 5) instead of 2×10⁻¹ on logarithmic axes."""
    from matplotlib.ticker import NullFormatter, ScalarFormatter
    for axis in (ax.xaxis, ax.yaxis):
        if axis.get_scale() == "log":
            fmt = ScalarFormatter()
            fmt.set_scientific(False)
            axis.set_major_formatter(fmt)
            axis.set_minor_formatter(NullFormatter())
    if xticks is not None:
        ax.set_xticks(list(xticks))


def _save(fig, name):
    FIGURES.mkdir(parents=True, exist_ok=True)
    path = FIGURES / name
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    tmp.replace(path)
    return path


def _accel(res):
    return np.gradient(res["v"], res.time)


def fig_valve_chamber(vc):
    fig, ax = _figure(3, 2, (9, 7.5), "Thesis §4.4 (Figs 4.11-4.16): MPYE-type valve and a 1 L "
                      "chamber, square command ±1 V and ±3 V, 8 barA", sharex=True)
    for key, lab in (("res_1V", "u = ±1 V"), ("res_3V", "u = ±3 V")):
        r = vc[key]
        t = r.time
        ax[0, 0].plot(t, r["p"] / 1e5, label=lab)
        ax[0, 1].plot(t, r["T"], label=lab)
        ax[1, 0].plot(t, r["H_flow"], label=lab)
        ax[1, 1].plot(t, r["m_flow"] * 1e3, label=lab)
        ax[2, 0].plot(t, r["m"] * 1e3, label=lab)
        ax[2, 1].plot(t, r["u"], label=lab)
    labels = [("pressure at port 1 [barA]", 0, 0), ("temperature at port 1 [K]", 0, 1),
              ("enthalpy flow rate at port 1 [J/s]", 1, 0), ("mass flow rate at port 1 [g/s]", 1, 1),
              ("mass of gas in chamber [g]", 2, 0), ("command signal [V]", 2, 1)]
    for text, i, j in labels:
        ax[i, j].set_ylabel(text, fontsize=8)
        ax[i, j].legend(fontsize=7)
    for a in ax[-1]:
        a.set_xlabel("Time [s]")
    return _save(fig, "thesis_valve_chamber.png")


def fig_open_loop(centre):
    names = {"cc": "closed centre (PA-CC-PV)", "abt": "semi-open ABT centre (PA-ABT-PV)"}
    fig, ax = _figure(4, 3, (11, 9), f"Thesis §5.4 Table 5.1, Figs 5.1-5.2: open-loop actuator, "
                      f"{names[centre]}; ±10 V commands", sharex=True)
    for j, sig in enumerate(("sine", "square", "trapezoid")):
        r = model(f"open_loop_{centre}_{sig}.yaml").simulate()
        t = r.time
        ax[0, j].plot(t, r["x"] * 1e3)
        ax[0, j].plot(t, r["u"] * 40, "--", color="0.4", linewidth=0.8, label="u × 40 mm/V")
        ax[0, j].legend(fontsize=7, loc="lower right")
        ax[0, j].set_title(f"{'abc'[j]}) {sig}: displacement [mm]", loc="left", fontsize=9)
        ax[0, j].set_ylabel("x [mm]", fontsize=8)
        ax[1, j].plot(t, r["v"])
        ax[1, j].set_title(f"speed [m/s]", loc="left", fontsize=9)
        ax[1, j].set_ylabel("v [m/s]", fontsize=8)
        ax[2, j].plot(t, _accel(r))
        ax[2, j].set_title("acceleration [m/s²]", loc="left", fontsize=9)
        ax[2, j].set_ylabel("a [m/s²]", fontsize=8)
        ax[3, j].plot(t, r["pA"] / 1e5, label="pA (cap)")
        ax[3, j].plot(t, r["pB"] / 1e5, label="pB (rod)")
        ax[3, j].legend(fontsize=7)
        ax[3, j].set_title("pressure in the chambers [barA]", loc="left", fontsize=9)
        ax[3, j].set_ylabel("p [barA]", fontsize=8)
        ax[3, j].set_xlabel("Time [s]")
    return _save(fig, f"thesis_open_loop_{centre}.png")


def fig_hysteresis(hy):
    fig, ax = _figure(1, 3, (11, 3.8), "Thesis Fig. 5.4: static (hysteresis) characteristic, "
                      "triangular reference 0.05 Hz, Kp = 5 (second period)")
    for a, amp in zip(ax[0], (0.1, 1.0, 10.0)):
        h = hy[amp]
        a.plot(h["ref"], h["x_V"], label="transducer signal")
        a.plot([0, amp], [0, amp], ":", color="0.3", label="ideal")
        a.set_xlabel("reference [V]")
        a.set_ylabel("displacement signal [V] (25 V/m)")
        a.set_title(f"{'abc'[list(hy).index(amp)]}) amplitude {amp:g} V", loc="left", fontsize=9)
        a.legend(fontsize=7)
    return _save(fig, "thesis_static_hysteresis.png")


def fig_bode(bodes, lib):
    fig, ax = _figure(2, 1, (7, 6), "Thesis Fig. 5.6a: Bode diagram of the SEPP "
                      "(sine reference about 5 V, Kp = 5, first harmonic)", sharex=True)
    for amp, b in bodes.items():
        ax[0, 0].semilogx(b["f"], b["gain_dB"], "o-", markersize=3,
                          label=f"±{amp:g} V: −3 dB at {b['cutoff']:.3f} Hz")
        ax[1, 0].semilogx(b["f"], b["phase_deg"], "o-", markersize=3, label=f"±{amp:g} V")
    if lib and "gain_dB" in lib:
        ax[0, 0].semilogx(lib["f"], lib["gain_dB"], "x", color="k",
                          label=f"±5 V, analysis.bode_sweep: {lib['cutoff']:.3f} Hz")
    ax[0, 0].axhline(-3, color="0.3", linestyle="--", linewidth=0.8)
    ax[0, 0].axvline(THESIS_CUTOFF_HZ, color="0.3", linestyle=":", linewidth=0.8)
    ax[0, 0].annotate("thesis 0.2 Hz", (THESIS_CUTOFF_HZ, -1), fontsize=7)
    ax[0, 0].set_ylabel("gain [dB]")
    ax[0, 0].legend(fontsize=7)
    ax[1, 0].set_ylabel("phase [deg]")
    ax[1, 0].set_xlabel("frequency [Hz]")
    for a in ax[:, 0]:
        _plain_log_ticks(a, xticks=(0.02, 0.05, 0.1, 0.2, 0.5))
    ax[1, 0].legend(fontsize=7)
    return _save(fig, "thesis_bode.png")


def fig_step_10V():
    r = step_response(5, 10.0, t_end=8.0)
    m = step_metrics(r.time, r["x"], t_step=0.0, y_ref=0.4).to_dict()
    fig, ax = _figure(1, 1, (7, 4), "Thesis Fig. 5.7: SEPP response to a 10 V reference step, Kp = 5")
    a = ax[0, 0]
    a.plot(r.time, r["ref"], label="reference [V]")
    a.plot(r.time, r["x"] * V_PER_M, label="transducer signal [V]")
    for key, frac in (("T63", 0.632), ("T90", 0.9)):
        a.plot([m[key]], [10 * frac], "ko", markersize=4)
        a.annotate(f"{key} = {m[key]:.3f} s", (m[key], 10 * frac), xytext=(8, -10),
                   textcoords="offset points", fontsize=8)
    a.axvline(m["Ts"], color="0.4", linestyle=":")
    a.annotate(f"Ts (2 %) = {m['Ts']:.2f} s", (m["Ts"], 5), xytext=(5, 0),
               textcoords="offset points", fontsize=8)
    a.set_xlabel("Time [s]")
    a.set_ylabel("[V]")
    a.legend(fontsize=8, loc="lower right")
    return _save(fig, "thesis_step_10V.png")


def fig_sine_response():
    r = model("closed_loop_sine.yaml").simulate()
    fig, ax = _figure(2, 2, (10, 6), "Thesis Fig. 5.8: SEPP response to a sinusoidal reference "
                      "5 V ± 5 V, 0.05 Hz (the caption's \"50 Hz\" is a typo), Kp = 5",
                      sharex=True)
    ax[0, 0].plot(r.time, r["x"] * 1e3, label="x")
    ax[0, 0].plot(r.time, r["ref"] / V_PER_M * 1e3, "--", label="reference / 25 V/m")
    ax[0, 0].set_ylabel("displacement of the piston [mm]")
    ax[0, 0].legend(fontsize=7)
    ax[0, 1].plot(r.time, r["v"])
    ax[0, 1].set_ylabel("speed [m/s]")
    ax[1, 0].plot(r.time, r["pA"] / 1e5, label="pA (cap)")
    ax[1, 0].plot(r.time, r["pB"] / 1e5, label="pB (rod)")
    ax[1, 0].set_ylabel("pressure [barA]")
    ax[1, 0].legend(fontsize=7)
    ax[1, 1].plot(r.time, r["F_rod"])
    ax[1, 1].set_ylabel("pressure force on the piston rod [N]")
    for a in ax[-1]:
        a.set_xlabel("Time [s]")
    return _save(fig, "thesis_sine_response.png")


def fig_table_5_2(t52, t52_cd):
    fig, ax = _figure(1, 3, (12, 4), "Thesis Table 5.2: time constant T (63.2 %) against Kp")
    for a, s in zip(ax[0], STEPS):
        a.semilogx(KPS, [THESIS_5_2[k][s][0] for k in KPS], "ks-", label="thesis (Amesim)")
        a.semilogx(KPS, [t52[(k, s)]["T63"] for k in KPS], "o-", label="sepp-net, Cd 0.72")
        a.semilogx(KPS, [t52_cd[(k, s)]["T63"] for k in KPS], "^--",
                 label="sepp-net, Cd 0.62 (sensitivity)")
        a.set_title(f"{'abc'[STEPS.index(s)]}) step {s:g} V", loc="left", fontsize=9)
        _plain_log_ticks(a, xticks=KPS)
        a.set_xlabel("Kp [-]")
        a.set_ylabel("T [s]")
        a.legend(fontsize=7)
    return _save(fig, "thesis_table_5_2.png")


def fig_cylinder(kind, m):
    r = m["res"]
    t = r.time
    fig, ax = _figure(3, 2, (10, 8), f"Thesis Fig. {'5.11' if kind == 'symmetric' else '5.12'}: "
                      f"SEPP with a{'' if kind == 'symmetric' else 'n'} {kind} piston, 1 V step",
                      sharex=True)
    ax[0, 0].plot(t, r["x"] * 1e3)
    ax[0, 0].set_ylabel("rod displacement [mm]")
    ax[0, 1].plot(t, r["x_V"])
    ax[0, 1].set_ylabel("displacement sensor signal [V]")
    ax[1, 0].plot(t, r["v"])
    ax[1, 0].set_ylabel("rod speed [m/s]")
    ax[1, 1].plot(t, _accel(r))
    ax[1, 1].set_ylabel("rod acceleration [m/s²]")
    ax[2, 0].plot(t, r["pA"] / 1e5, label="pA")
    ax[2, 0].plot(t, r["pB"] / 1e5, label="pB")
    ax[2, 0].set_ylabel("pressures in the chambers [barA]")
    ax[2, 0].legend(fontsize=7)
    ax[2, 1].plot(t, (0.04 - r["x"]) * 1e3)
    ax[2, 1].set_ylabel("positioning error [mm]")
    for a in ax[-1]:
        a.set_xlabel("Time [s]")
    ax[0, 0].annotate(f"T = {m['T63']:.3f} s, Tr = {m['T90']:.3f} s, Ts = {m['Ts']:.2f} s",
                      (0.35, 0.2), xycoords="axes fraction", fontsize=8)
    return _save(fig, f"thesis_cylinder_{kind}.png")


def fig_butterfly(bf):
    r = bf["res"]
    t = r.time
    fig, ax = _figure(3, 1, (8, 8), "Thesis Fig. 5.14: air flow on the supply line and on each "
                      "diffuser, PI flow loop, sinusoidal compressor pressure", sharex=True)
    ax[0, 0].plot(t, r["m_flow"], label="supply line (flow meter)")
    ax[0, 0].plot(t, r["m_flow_d1"], label="orifice_1 (325 mm²)")
    ax[0, 0].plot(t, r["m_flow_d2"], label="orifice_2 (375 mm²)")
    ax[0, 0].plot(t, r["m_flow_d3"], label="orifice_3 (200 mm²)")
    ax[0, 0].axhline(bf["set"], color="0.3", linestyle=":", linewidth=0.8)
    ax[0, 0].set_ylabel("mass flow [kg/s]")
    ax[0, 0].legend(fontsize=7, ncol=2)
    ax[1, 0].plot(t, r["p_compressor"] / 1e5, label="compressor")
    ax[1, 0].plot(t, r["p_manifold"] / 1e5, label="manifold")
    ax[1, 0].set_ylabel("pressure [barA]")
    ax[1, 0].legend(fontsize=7)
    ax[2, 0].plot(t, np.degrees(r["angle"]))
    ax[2, 0].set_ylabel("disc angle [deg]")
    ax[2, 0].set_xlabel("Time [s]")
    return _save(fig, "thesis_butterfly.png")


# -- report ----------------------------------------------------------------------------
def _f(v, nd=3):
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{nd}f}"


def _ratio(ours, thesis):
    if ours is None or not math.isfinite(ours) or not thesis:
        return "—"
    return f"{ours / thesis:.2f}"


def report(t52, t52_cd, t53, bodes, lib, hy, bf, vc, wall) -> str:
    L = []
    w = L.append
    w("# Thesis reproduction")
    w("")
    w("Generated by `python benchmarks/reproduce_thesis.py` "
      f"(sepp-net {sepp_net.__version__}, {_dt.date.today().isoformat()}, {wall:.0f} s). "
      "Do not edit by hand: change the script and run it again.")
    w("")
    w("Every number below comes from the shipped netlists in `netlists/`, run unchanged or "
      "with the parameter overrides stated. The model uses the thesis's stated data and, "
      "where the thesis says nothing, the proposals of this project "
      "(dead volumes 50 cm³, chambers at 1 atm initially, h = 50 W/(m²·K), ζ = 0.8, ...). "
      "Nothing is fitted. \"Proto\" is an independent SciPy model of the same "
      "equations (§8).")
    w("")
    # summary
    t10 = [t52[(k, 10.0)]["T63"] for k in KPS if k <= 8]
    k1 = [t52[(k, 1.0)]["T63"] * k for k in KPS if k <= 8]
    sym, asym = t53["symmetric"], t53["asymmetric"]
    b5 = bodes[5.0]
    w("## Summary against the targets of tests/test_thesis.py")
    w("")
    w("| check | thesis | target | ours | verdict |")
    w("|---|---|---|---|---|")
    ok = all(abs(v / 1.397 - 1) <= 0.2 for v in t10)
    w(f"| Table 5.2, 10 V steps, T63 for Kp 2–8 | 1.397 s | ± 20 % | {min(t10):.3f}–{max(t10):.3f} s "
      f"| {'pass' if ok else 'FAIL'} |")
    ok = all(abs(v / 2.2 - 1) <= 0.25 for v in k1)
    w(f"| Table 5.2, 1 V steps, T63·Kp for Kp 2–8 | ≈ 2.2 s | ± 25 % | {min(k1):.2f}–{max(k1):.2f} s "
      f"| {'pass' if ok else 'FAIL'} |")
    ok = abs(sym["T63"] / 1.13 - 1) <= 0.25
    w(f"| Table 5.3, symmetric T63 | 1.13 s | ± 25 % | {sym['T63']:.3f} s | {'pass' if ok else 'FAIL'} |")
    ok = abs(asym["T63"] / 0.51 - 1) <= 0.25
    w(f"| Table 5.3, asymmetric T63 | 0.51 s | ± 25 % | {asym['T63']:.3f} s | {'pass' if ok else 'FAIL'} |")
    ok = asym["T63"] < sym["T63"]
    w(f"| Table 5.3, asymmetric faster | yes | — | ratio {asym['T63'] / sym['T63']:.2f} (thesis 0.45) "
      f"| {'pass' if ok else 'FAIL'} |")
    ok = abs(b5["cutoff"] / THESIS_CUTOFF_HZ - 1) <= 0.3
    w(f"| §5.4 Bode −3 dB (5 V ± 5 V) | 0.2 Hz | ± 30 % | {b5['cutoff']:.3f} Hz | {'pass' if ok else 'FAIL'} |")
    ok = bf["dev_pct"] <= 2.0
    w(f"| §5.6 supply flow after start-up | constant | ± 2 % | ± {bf['dev_pct']:.2f} % | {'pass' if ok else 'FAIL'} |")
    w("")

    # §4.4
    w("## §4.4 Valve and one chamber (scenario S4, `valve_chamber.yaml`)")
    w("")
    w("The thesis's Figs 4.11–4.20 are curves without tabulated numbers. At full opening the "
      "netlist must match the closed forms of docs/physics.md §Volume (charging through P→A, "
      "0.82 × 7.30 mm², and blow-down through A→T, 0.82 × 11.71 mm², 1 L, 8 barA, "
      "adiabatic); ours include the 100 Hz spool's few-millisecond opening delay.")
    w("")
    w("| quantity | docs/physics.md §Volume | ours | ratio |")
    w("|---|---|---|---|")
    w(f"| charge: dp/dt in the choked phase | 13.32 bar/s | {vc['dpdt'] / 1e5:.2f} bar/s | {vc['dpdt'] / 1e5 / 13.32:.3f} |")
    w(f"| charge: time to 0.5283·p_s | 0.2413 s | {vc['t_cr']:.4f} s | {vc['t_cr'] / 0.2413:.3f} |")
    w(f"| charge: T at 0.5283·p_s | 374.5 K | {vc['T_cr']:.1f} K | {vc['T_cr'] / 374.5:.3f} |")
    for tt, ref in ((0.05, 7.009), (0.1, 6.156), (0.2, 4.782)):
        p = vc["blowdown"][tt][0] / 1e5
        w(f"| blow-down: p({tt:g} s) | {ref} bar | {p:.3f} bar | {p / ref:.3f} |")
    w(f"| blow-down: T(0.1 s) | 272.0 K | {vc['blowdown'][0.1][1]:.1f} K | {vc['blowdown'][0.1][1] / 272.0:.3f} |")
    w("")
    w("![valve and chamber](figures/thesis_valve_chamber.png)")
    w("")

    # S1
    w("## §5.4 Open-loop actuator (Table 5.1, scenario S1, `open_loop_{cc,abt}_{sine,square,trapezoid}.yaml`)")
    w("")
    w("Qualitative only: the thesis gives neither the signals' amplitude and frequency nor "
      "numbers (this project's S1 proposal; ±10 V, 0.1 Hz and a 10 s trapezoid are proposals). With "
      "±10 V the rod travels the whole stroke and rests on the end stops, at speeds of "
      "0.1–0.4 m/s, the order of Figs 5.1–5.2 (0.1–0.5 m/s). At full command the ABT centre "
      "changes little; it differs while the command crosses zero (both chambers vent).")
    w("")
    w("![open loop, closed centre](figures/thesis_open_loop_cc.png)")
    w("")
    w("![open loop, ABT centre](figures/thesis_open_loop_abt.png)")
    w("")

    # Table 5.2
    w("## §5.4 Table 5.2: step responses against Kp (`closed_loop.yaml`)")
    w("")
    w("T is the time to 63.2 % of the final value, Tr the time to 90 %, Ts the 2 % settling "
      "time (the thesis's \"100 % of the response\" is not measurable; its Ts are of the "
      "order of our 2 % time). \"osc.\" marks a response that never settles (it still "
      "swings by more than 2 % of the step at the end of a 15 s run). Runs start from rest "
      "at x = 0 with both chambers at 1 atm. The last column repeats T with the valve's "
      "Cd lowered to 0.62 (the checks of tests/test_thesis.py: 14 % less conductance, a presumed Amesim valve "
      "convention), a sensitivity, not our model.")
    w("")
    for s in STEPS:
        w(f"**Step {s:g} V** ({s / V_PER_M * 1e3:g} mm)")
        w("")
        w("| Kp | T thesis | T ours | ratio | Tr thesis | Tr ours | ratio | Ts thesis | Ts ours | ratio | T Proto | T ours, Cd 0.62 | ratio |")
        w("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for k in KPS:
            T, Td, Tr, Ts = THESIS_5_2[k][s]
            m, mc = t52[(k, s)], t52_cd[(k, s)]
            ts = "osc." if m["oscillating"] else _f(m["Ts"], 2)
            w(f"| {k} | {T} | {_f(m['T63'])} | {_ratio(m['T63'], T)} | {Tr} | {_f(m['T90'])} | "
              f"{_ratio(m['T90'], Tr)} | {Ts} | {ts} | {_ratio(m['Ts'], Ts)} | "
              f"{PROTO_5_2.get((k, s), '—')} | {_f(mc['T63'])} | {_ratio(mc['T63'], T)} |")
        w("")
    w("The thesis's T_d column (\"delay time\") is not reproduced: its definition is not "
      "given and its values (0.86 s for 0.1 V at Kp 2, 0.02 s for every 10 V step) fit no "
      "single fraction of the response.")
    w("")
    w("![Table 5.2](figures/thesis_table_5_2.png)")
    w("")
    w("![10 V step](figures/thesis_step_10V.png)")
    w("")

    # hysteresis
    w("## §5.4 Static characteristic, Fig. 5.4 (`closed_loop_triangle.yaml`)")
    w("")
    w("Triangle 0 → A → 0 V at 0.05 Hz, Kp = 5; the second period plotted as transducer "
      "signal against reference. The loop's width is the tracking lag of a type-1 loop "
      "(slope × T), not friction: the model has none.")
    w("")
    w("| amplitude | widest gap between branches (% of amplitude) | largest tracking error [V] |")
    w("|---|---|---|")
    for amp, h in hy.items():
        w(f"| {amp:g} V | {h['gap_pct']:.1f} % | {h['lag_max']:.3f} |")
    w("")
    w("![static characteristic](figures/thesis_static_hysteresis.png)")
    w("")

    # Bode
    w("## §5.4 Bode cutoff (`closed_loop_sine.yaml`)")
    w("")
    w("Sine reference about 5 V (the offset is unstated; this project's S2 proposal), Kp = 5. Each "
      "frequency is a run from rest (x = 0, chambers at 1 atm, the reference starting at "
      "5 V − A) over four periods; the gain is the first harmonic of the transducer signal "
      "over the reference's, on the last two periods.")
    w("")
    w("| f [Hz] | " + " | ".join(f"gain ±{a:g} V [dB] | phase ±{a:g} V [deg]" for a in bodes) + " |")
    w("|---|" + "---|---|" * len(bodes))
    for i, f in enumerate(b5["f"]):
        w(f"| {f:g} | " + " | ".join(f"{b['gain_dB'][i]:.2f} | {b['phase_deg'][i]:.0f}"
                                      for b in bodes.values()) + " |")
    w("")
    w("| amplitude | −3 dB thesis | ours | ratio | Proto (§8.3) |")
    w("|---|---|---|---|---|")
    for amp, b in bodes.items():
        w(f"| ±{amp:g} V | {'0.2 Hz' if amp == 5.0 else '—'} | {b['cutoff']:.3f} Hz | "
          f"{_ratio(b['cutoff'], THESIS_CUTOFF_HZ) if amp == 5.0 else '—'} | ≈ {PROTO_CUTOFF[amp]} Hz |")
    w("")
    if lib and "cutoff" in lib:
        w(f"Cross-check with `sepp_net.analysis.frequency.bode_sweep` (input `ref_offset`, "
          f"output `x_V`, ±5 V; each point starts from the library's steady state at 5 V): "
          f"−3 dB at {lib['cutoff']:.3f} Hz. At this amplitude the operating point does not "
          f"matter; at small amplitudes it does, because a closed-centre valve holds any "
          f"pair of chamber pressures that balances the load (see \"Where and why we "
          f"differ\").")
    elif lib:
        w(f"`sepp_net.analysis.frequency.bode_sweep` failed: {lib['error']}")
    w("")
    w("![Bode](figures/thesis_bode.png)")
    w("")
    w("![sine response](figures/thesis_sine_response.png)")
    w("")

    # Table 5.3
    w("## §5.5 Table 5.3: symmetric and asymmetric cylinder (`cylinder_symmetric.yaml`, `cylinder_asymmetric.yaml`)")
    w("")
    w("1 V (40 mm) step, Kp = 1; the symmetric cylinder starts at mid-stroke, the asymmetric "
      "one at the cap end (as stated). Ts is the 2 % settling time; the error is 40 mm − x "
      "at the end of the 8 s run. It is still shrinking there (the closed-centre valve makes "
      "the P loop integrating, so it tends to 0; the last tenth of a millimetre is slowed by "
      "the wall-heat relaxation and the valve's smooth edge corner).")
    w("")
    w("| cylinder | T thesis | T ours | ratio | Tr thesis | Tr ours | ratio | Ts thesis | Ts ours | ratio | error thesis | error ours | T Proto |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for kind in ("symmetric", "asymmetric"):
        T, Tr, Ts, e = THESIS_5_3[kind]
        m = t53[kind]
        w(f"| {kind} | {T} | {m['T63']:.3f} | {_ratio(m['T63'], T)} | {Tr} | {m['T90']:.3f} | "
          f"{_ratio(m['T90'], Tr)} | {Ts} | {m['Ts']:.2f} | {_ratio(m['Ts'], Ts)} | {e:g} mm | "
          f"{m['error_mm']:.3f} mm | {PROTO_5_3[kind][0]} |")
    w(f"| asym / sym | {0.51 / 1.13:.2f} | {asym['T63'] / sym['T63']:.2f} | | | | | | | | | | 0.37 |")
    w("")
    w("![symmetric](figures/thesis_cylinder_symmetric.png)")
    w("")
    w("![asymmetric](figures/thesis_cylinder_asymmetric.png)")
    w("")

    # §5.6
    w("## §5.6 Butterfly valve flow loop, Fig. 5.14 (`butterfly_diffusers.yaml`, `axis.yaml`)")
    w("")
    w("The positioning axis is `netlists/axis.yaml`, included as a subsystem "
      "(`type: subsystem, file: axis.yaml`). The thesis gives no numbers, only that the flow "
      "stays constant on the supply line and at each diffuser while the compressor pressure "
      "swings; every line, controller and compressor value is a proposal of this project.")
    w("")
    w("| quantity | thesis | ours | Proto (§8.4) |")
    w("|---|---|---|---|")
    w(f"| supply flow after {bf['t_settled']:g} s | constant | {bf['min']:.4f}–{bf['max']:.4f} kg/s "
      f"(set point {bf['set']:g}, ± {bf['dev_pct']:.2f} %) | 0.1485–0.1516 kg/s (± 1 %) |")
    w(f"| compressor pressure | sinusoidal | {bf['p_comp'][0] / 1e5:.3f}–{bf['p_comp'][1] / 1e5:.3f} barA "
      f"(± {bf['p_swing_pct']:.1f} %) | ± 6 % |")
    w(f"| disc angle | — | {bf['angle_deg'][0]:.1f}–{bf['angle_deg'][1]:.1f}° | 11.4–12.0° |")
    w(f"| diffuser flows (mean) | constant | {', '.join(f'{v:.4f}' for v in bf['diffusers'])} kg/s | — |")
    w(f"| manifold pressure | — | {bf['p_manifold'][0] / 1e5:.3f}–{bf['p_manifold'][1] / 1e5:.3f} barA | — |")
    w("")
    w("![butterfly](figures/thesis_butterfly.png)")
    w("")

    # differences
    w("## Where and why we differ")
    w("")
    ratios10 = [t52[(k, 10.0)]["T63"] / 1.397 for k in KPS]
    w(f"* **We are faster than Amesim by 10–20 %** (10 V steps: T/T_thesis = "
      f"{min(ratios10):.2f}–{max(ratios10):.2f}), exactly as the independent Proto model of "
      "the same equations (§8.1). With the stated Cd 0.72 and 7 mm² the valve passes more air "
      "than Amesim's valve does; with Cd 0.62 (14 % less conductance) the 10 V and 1 V "
      "rows match to a few per cent (last column of Table 5.2). The likely cause is an Amesim "
      "valve-flow convention we cannot see (an open item); we keep the stated 0.72 and "
      "report the sensitivity instead of fitting.")
    w("* **Small steps depend on unstated data.** The 0.1 V and 1 V rows scale as 1/Kp as in "
      "the thesis, but their level depends on the dead volumes (50 cm³ proposed) and on the "
      "initial chamber pressures (1 atm proposed): an independent prototype model gives T63 = 0.46 / 0.69 / "
      "1.02 s at Kp 5, 0.1 V, for 20 / 50 / 100 cm³.")
    osc = [f"Kp {k} at {s:g} V" for s in STEPS for k in KPS if t52[(k, s)]["oscillating"]]
    w("* **High gains.** " + (f"For {', '.join(osc)} our small-step responses end in a "
      "sustained oscillation (\"osc.\"), where the thesis still reports settling times" if osc
      else "None of our responses oscillates at the end of the run") +
      "; the thesis itself says quality is \"compromised for Kp > 6\" (Proto oscillates from "
      "Kp 8 at 1 V and Kp 10 at 0.1 V). The model has no Coulomb friction and no valve "
      "dead band, which would damp such a limit cycle.")
    ts_r = [t52[(k, s)]["Ts"] / THESIS_5_2[k][s][3] for s in STEPS for k in KPS
            if math.isfinite(t52[(k, s)]["Ts"])]
    w(f"* **Settling times** compare only roughly: ours (2 % band) are {min(ts_r):.2f}–"
      f"{max(ts_r):.2f} × the thesis's, mostly shorter; the thesis's \"100 % of the "
      "response\" has no stated band (the checks of tests/test_thesis.py: Tr/Ts ± 25 % at best). Proto's "
      "T99.9 tracks the thesis's Ts for the 10 V steps.")
    w(f"* **Table 5.3**: the symmetric T63 matches (ratio {sym['T63'] / 1.13:.2f}), the "
      f"asymmetric one is {100 * (1 - asym['T63'] / 0.51):.0f} % faster than the thesis "
      "(Proto: 0.422 s); both depend strongly on the unstated initial pressures "
      "(symmetric T63 1.13 / 1.68 / 2.67 s for 1 / 4 / 7 barA, the checks of tests/test_thesis.py).")
    w(f"* **Bode**: −3 dB at {b5['cutoff']:.3f} Hz for ±5 V against the thesis's 0.2 Hz; the "
      "cutoff rises as the amplitude falls (velocity saturation), so the thesis's unstated "
      "offset and amplitude matter. A sweep that starts each frequency from a computed steady "
      "state instead of from rest gives different small-amplitude results: with a "
      "closed-centre valve the trapped chamber pressures, hence the pneumatic stiffness, are "
      "set by the history (and, over hours, by the leakage floor), not by the operating "
      "position.")
    w("* **§5.6** has no thesis numbers; the netlist meets the ±2 % flow band, and the disc "
      "sits near 15° rather than Proto's 11–12° because the default butterfly law is IEC "
      "60534 (Y expansion factor, x_T) where Proto used the orifice law (docs/physics.md §Butterfly valve and linkage).")
    w("* **Open loop (S1) and §4.4**: qualitative only in the thesis; the §4.4 netlist "
      "reproduces the closed-form charge and blow-down of docs/physics.md §Volume to within the "
      "spool's opening delay.")
    w("")
    return "\n".join(L) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-figures", action="store_true", help="tables only")
    ap.add_argument("-o", "--output", default=str(DOCS / "thesis_reproduction.md"))
    args = ap.parse_args(argv)
    start = time.perf_counter()

    def say(msg):
        print(f"[{time.perf_counter() - start:5.1f} s] {msg}", flush=True)

    say("Table 5.2 (Cd 0.72)")
    t52 = table_5_2()
    say("Table 5.2 (Cd 0.62 sensitivity)")
    t52_cd = table_5_2(cd=0.62)
    say("Table 5.3")
    t53 = table_5_3()
    say("Bode sweeps")
    bodes = {amp: bode(amp) for amp in (5.0, 2.0, 0.5)}
    lib = bode_library(5.0)
    say("static characteristic")
    hy = {amp: hysteresis(amp) for amp in (0.1, 1.0, 10.0)}
    say("butterfly flow loop")
    bf = butterfly()
    say("valve and chamber")
    vc = valve_chamber_checks()
    if not args.no_figures:
        say("figures")
        fig_valve_chamber(vc)
        fig_open_loop("cc")
        fig_open_loop("abt")
        fig_hysteresis(hy)
        fig_bode(bodes, lib)
        fig_step_10V()
        fig_sine_response()
        fig_table_5_2(t52, t52_cd)
        for kind in ("symmetric", "asymmetric"):
            fig_cylinder(kind, t53[kind])
        fig_butterfly(bf)
    text = report(t52, t52_cd, t53, bodes, lib, hy, bf, vc, time.perf_counter() - start)
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(text)
    tmp.replace(out)
    say(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
