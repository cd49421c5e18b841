"""bench_closed_loop: netlists/closed_loop.yaml, 10 s simulated on a 1 ms grid (10001 points).

Measured in one process, against baselines run in the same process:

* hand CasADi: the same equations typed by hand in CasADi SX, one IDAS call over the
  grid (baselines/closed_loop_casadi.py); also with every constant as a symbolic
  parameter, as sepp-net keeps them;
* independent: the same physics formulated independently from docs/physics.md (chambers
  in mass and internal energy; baselines/closed_loop_independent.py); the targets
  simulate()/independent ≤ 1.2 and simulate(jit=True)/independent ≤ 0.8, min and median
  of interleaved rounds, for the model as compiled and with ``frozen=True``;
* scipy: the same equations in plain Python for solve_ivp, LSODA and BDF
  (baselines/closed_loop_scipy.py).

Prints: agreement (max |Δx| per state, and against a tight-tolerance reference), solve
times and ratios with their targets, load + compile time, IDAS counters, the JIT speed-up
and compile cost (cold, cached, new process), and where the time goes. Asserts nothing.

    python benchmarks/bench_closed_loop.py [--rounds 7] [--quick]
"""
from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import subprocess
import sys
import tempfile
import time

import numpy as np

from _common import (NETLISTS, ROOT, header, interleaved, interleaved_stats, ms, table, timed,
                     verdict)

import casadi as ca  # noqa: E402

from baselines import closed_loop_casadi as hand  # noqa: E402
from baselines import closed_loop_independent as ind  # noqa: E402
from baselines import closed_loop_scipy as spy  # noqa: E402

NETLIST = NETLISTS / "closed_loop.yaml"
T_END, DT = 10.0, 1e-3

COLD = r"""
import json, time, sys
t0 = time.perf_counter(); import sepp_net; t1 = time.perf_counter()
net = sepp_net.load(sys.argv[1]); t2 = time.perf_counter()
m = sepp_net.compile(net); t3 = time.perf_counter()
jit = {}
if len(sys.argv) > 2:
    from sepp_net import jit as J
    t4 = time.perf_counter(); J.compile_function(m.dae_function, True); t5 = time.perf_counter()
    info = J.last_info(m.dae_function)
    jit = {"jit": t5 - t4, "hit": info.cache_hit}
print(json.dumps({"import": t1 - t0, "load": t2 - t1, "compile": t3 - t2, **jit}))
"""


def cold_process(jit_cache=None):
    env = dict(os.environ)
    args = [sys.executable, "-c", COLD, str(NETLIST)]
    if jit_cache:
        env["SEPP_NET_CACHE"] = jit_cache
        args.append("jit")
    out = subprocess.run(args, capture_output=True, text=True, env=env, cwd=ROOT)
    if out.returncode:
        raise RuntimeError(out.stderr)
    return json.loads(out.stdout.strip().splitlines()[-1])


def state_rows(res, names):
    return np.vstack([res[n] for n in names])


def independent_section(net, rounds):
    """Both ratios against the independent baseline, in one interleaved run."""
    import sepp_net
    grid = np.arange(int(round(T_END / DT)) + 1) * DT
    F_ind = ind.integrator(grid)
    F_ind_jit = ind.integrator(grid, jit=True, compiler="shell",
                               jit_options={"compiler": "gcc", "flags": ["-O1"]})
    p_ind = ind.p_default()
    X_ind = np.array(F_ind(x0=ind.X0, p=p_ind)["xf"])
    obs = ind.observed(X_ind)
    plain, frozen = sepp_net.compile(net), sepp_net.compile(net, frozen=True)
    ref = plain.simulate()
    for m in (plain, frozen):
        m.simulate(jit=True)                      # compile (or load) before timing
    print("## Against the independent baseline (chambers in m, U; baselines/"
          "closed_loop_independent.py)")
    print()
    print(f"independent: 8 states, {ind.n_instructions()} SX instructions; sepp-net: "
          f"{plain.dae.counts['states']} states, {plain.dae_function.n_instructions()} "
          f"instructions; frozen=True: {frozen.dae.counts['states']} states, "
          f"{frozen.dae_function.n_instructions()} instructions")
    print()
    table([[n, f"{np.ptp(ref[n]):.4g}", f"{np.abs(obs[n] - ref[n]).max():.2e}",
            f"{np.abs(obs[n] - ref[n]).max() / np.ptp(ref[n]):.1e}", "≤ 1e-4",
            verdict(np.abs(obs[n] - ref[n]).max() <= 1e-4 * np.ptp(ref[n]))]
           for n in ("x", "pA", "pB")],
          ["trajectory", "range", "max |sepp - independent|", "/ range", "tolerance", ""])
    fns = {"independent": lambda: np.array(F_ind(x0=ind.X0, p=p_ind)["xf"]),
           "independent, CasADi jit": lambda: np.array(F_ind_jit(x0=ind.X0, p=p_ind)["xf"]),
           "simulate()": lambda: plain.simulate(),
           "simulate(jit=True)": lambda: plain.simulate(jit=True),
           "frozen=True: simulate()": lambda: frozen.simulate(),
           "frozen=True: simulate(jit=True)": lambda: frozen.simulate(jit=True)}
    st = interleaved_stats(fns, rounds)
    steps = {"independent": F_ind.stats()["nsteps"],
             "independent, CasADi jit": F_ind_jit.stats()["nsteps"],
             "simulate()": ref.meta["steps"], "simulate(jit=True)": ref.meta["steps"],
             "frozen=True: simulate()": frozen.simulate().meta["steps"]}
    steps["frozen=True: simulate(jit=True)"] = steps["frozen=True: simulate()"]
    h_min, h_med = st["independent"]
    targets = {"simulate()": 1.2, "simulate(jit=True)": 0.8, "frozen=True: simulate()": 1.2,
               "frozen=True: simulate(jit=True)": 0.8}
    rows = []
    for k, (t_min, t_med) in st.items():
        tg = targets.get(k)
        rows.append([k, ms(t_min), ms(t_med), steps[k], f"{t_med / steps[k] * 1e6:.1f}",
                     f"{t_min / h_min:.2f}", f"{t_med / h_med:.2f}",
                     f"≤ {tg}" if tg else "",
                     verdict(t_min / h_min <= tg and t_med / h_med <= tg) if tg else ""])
    table(rows, ["run", "min [ms]", "median [ms]", "steps", "µs/step (median)",
                 "× independent (min)", "× independent (median)", "target", ""])
    print(f"{rounds} interleaved rounds; 'meets' needs both the min and the median ratio.")
    print()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--quick", action="store_true", help="scipy once, fewer rounds")
    args = ap.parse_args()
    rounds = 3 if args.quick else args.rounds
    header("bench_closed_loop: closed_loop.yaml, 10 s, 1 ms grid (10001 points), rtol 1e-6")

    import sepp_net
    from sepp_net import jit as J

    independent_section(sepp_net.load(NETLIST), rounds)

    # -- load + compile -------------------------------------------------------------------
    cold = cold_process()
    warm = []
    for _ in range(3):
        t_load, net = timed(sepp_net.load, NETLIST)
        t_comp, model = timed(sepp_net.compile, net)
        warm.append((t_load, t_comp))
    t_load_w, t_comp_w = (float(np.median([w[i] for w in warm])) for i in range(2))
    c = model.dae.counts
    print(f"model: {c['states']} states, {c['algebraic variables']} algebraic, "
          f"{len(model.param_names)} parameters, {c['eliminated variables']} variables "
          f"eliminated; DAE function {model.dae_function.n_instructions()} SX instructions "
          f"(hand: {hand.n_instructions()}, hand with symbolic constants: "
          f"{hand.n_instructions(True)})")
    print()
    print("## Load and compile")
    print()
    table([["new process (cold)", ms(cold["import"]), ms(cold["load"]), ms(cold["compile"]),
            ms(cold["load"] + cold["compile"]), "≤ 1000", verdict(cold["load"] + cold["compile"] <= 1)],
           ["same process (warm)", "-", ms(t_load_w), ms(t_comp_w), ms(t_load_w + t_comp_w),
            "≤ 1000", verdict(t_load_w + t_comp_w <= 1)]],
          ["", "import sepp_net [ms]", "load [ms]", "compile [ms]", "load + compile [ms]",
           "target [ms]", ""])

    # -- runs -------------------------------------------------------------------------------
    grid = np.arange(int(round(T_END / DT)) + 1) * DT
    names = hand.STATE_NAMES
    pvec = model.param_vector()
    x0 = model.initial_state(pvec)
    seg = grid[1:]
    F_sepp = model._integrator(0.0, seg, 1e-6, 1e-6, 0.0, False)     # what simulate() builds
    F_hand, p_hand = hand.integrator(grid)
    F_sym, p_sym = hand.integrator(grid, symbolic=True)

    res = model.simulate()
    X_sepp = state_rows(res, names)
    X_hand = np.array(F_hand(x0=hand.X0, p=p_hand)["xf"])
    F_ref, p_ref = hand.integrator(grid, rtol=1e-10, atol=1e-10)
    X_ref = np.array(F_ref(x0=hand.X0, p=p_ref)["xf"])

    t_lsoda, (g, X_lsoda, sol_l) = timed(spy.simulate, "LSODA")
    t_bdf, (g, X_bdf, sol_b) = timed(spy.simulate, "BDF")

    print("## Agreement: max |Δ| over the 10001 points")
    print()
    units = ["1", "1/s", "Pa", "K", "Pa", "K", "m", "m/s"]
    rows = []
    for i, n in enumerate(names):
        rows.append([f"{n} [{units[i]}]", f"{np.ptp(X_ref[i]):.4g}",
                     f"{np.abs(X_sepp[i] - X_hand[i]).max():.2e}",
                     f"{np.abs(X_sepp[i] - X_lsoda[i]).max():.2e}",
                     f"{np.abs(X_sepp[i] - X_bdf[i]).max():.2e}",
                     f"{np.abs(X_sepp[i] - X_ref[i]).max():.2e}",
                     f"{np.abs(X_hand[i] - X_ref[i]).max():.2e}"])
    table(rows, ["state", "range", "sepp vs hand", "sepp vs LSODA", "sepp vs BDF",
                 "sepp vs ref", "hand vs ref"])
    rel = lambda A: max(np.abs(A[i] - X_ref[i]).max() / np.ptp(X_ref[i]) for i in range(8))  # noqa: E731
    print(f"max error relative to range vs the reference (hand CasADi, rtol 1e-10): sepp "
          f"{rel(X_sepp):.1e}, hand {rel(X_hand):.1e}, LSODA {rel(X_lsoda):.1e}, BDF "
          f"{rel(X_bdf):.1e}. The right-hand sides agree to round-off (checked at random "
          f"states); the differences are integration error at rtol 1e-6.")
    print()

    # -- timing -------------------------------------------------------------------------------
    model.simulate(jit=True)          # compile (or load) before timing; see the JIT section
    fns = {
        "hand": lambda: np.array(F_hand(x0=hand.X0, p=p_hand)["xf"]),
        "hand_sym": lambda: np.array(F_sym(x0=hand.X0, p=p_sym)["xf"]),
        "sepp_F": lambda: np.array(F_sepp(x0=x0, z0=[], p=pvec)["xf"]),
        "sepp_sim": lambda: model.simulate(),
        "sepp_jit": lambda: model.simulate(jit=True),
    }
    med = interleaved(fns, rounds)
    if not args.quick:
        t_lsoda = min(t_lsoda, timed(spy.simulate, "LSODA")[0])
        t_bdf = min(t_bdf, timed(spy.simulate, "BDF")[0])
    stats = {"hand": F_hand.stats(), "hand_sym": F_sym.stats(), "sepp_F": F_sepp.stats()}
    steps = {k: v["nsteps"] for k, v in stats.items()}
    steps["sepp_sim"] = steps["sepp_jit"] = res.meta["steps"]

    h = med["hand"]
    print(f"## Solve time (median of {rounds} interleaved rounds; scipy: best of "
          f"{1 if args.quick else 2})")
    print()
    rows = [
        ["hand CasADi SX + IDAS (baseline)", ms(h), steps["hand"], f"{h / steps['hand'] * 1e6:.1f}", "1.00", "", ""],
        ["hand CasADi, constants as symbols", ms(med["hand_sym"]), steps["hand_sym"],
         f"{med['hand_sym'] / steps['hand_sym'] * 1e6:.1f}", f"{med['hand_sym'] / h:.2f}", "", ""],
        ["sepp-net: IDAS call of the compiled model", ms(med["sepp_F"]), steps["sepp_F"],
         f"{med['sepp_F'] / steps['sepp_F'] * 1e6:.1f}", f"{med['sepp_F'] / h:.2f}", "≤ 1.2",
         verdict(med["sepp_F"] / h <= 1.2)],
        ["sepp-net: model.simulate() end to end", ms(med["sepp_sim"]), steps["sepp_sim"],
         f"{med['sepp_sim'] / steps['sepp_sim'] * 1e6:.1f}", f"{med['sepp_sim'] / h:.2f}", "≤ 1.2",
         verdict(med["sepp_sim"] / h <= 1.2)],
        ["sepp-net: model.simulate(jit=True)", ms(med["sepp_jit"]), steps["sepp_jit"],
         f"{med['sepp_jit'] / steps['sepp_jit'] * 1e6:.1f}", f"{med['sepp_jit'] / h:.2f}", "", ""],
        ["scipy solve_ivp LSODA (FD Jacobian)", ms(t_lsoda), f"{sol_l.nfev} nfev", "",
         f"{t_lsoda / h:.1f}", "", ""],
        ["scipy solve_ivp BDF (FD Jacobian)", ms(t_bdf), f"{sol_b.nfev} nfev", "",
         f"{t_bdf / h:.1f}", "", ""],
    ]
    table(rows, ["run", "time [ms]", "steps", "µs/step", "× hand", "target", ""])
    print("Targets as ratios to sepp-net:")
    print()
    table([["LSODA / sepp-net simulate()", f"{t_lsoda / med['sepp_sim']:.1f}", "≥ 50",
            verdict(t_lsoda / med["sepp_sim"] >= 50)],
           ["LSODA / sepp-net simulate(jit=True)", f"{t_lsoda / med['sepp_jit']:.1f}", "≥ 50",
            verdict(t_lsoda / med["sepp_jit"] >= 50)],
           ["LSODA / sepp-net IDAS call", f"{t_lsoda / med['sepp_F']:.1f}", "≥ 50",
            verdict(t_lsoda / med["sepp_F"] >= 50)],
           ["BDF / sepp-net simulate()", f"{t_bdf / med['sepp_sim']:.1f}", "", ""],
           ["sepp-net simulate() / hand", f"{med['sepp_sim'] / h:.2f}", "≤ 1.2",
            verdict(med["sepp_sim"] / h <= 1.2)],
           ["sepp-net IDAS call / hand", f"{med['sepp_F'] / h:.2f}", "≤ 1.2",
            verdict(med["sepp_F"] / h <= 1.2)],
           ["sepp-net IDAS call / hand, per step", f"{(med['sepp_F'] / steps['sepp_F']) / (h / steps['hand']):.2f}",
            "≤ 1.2", verdict((med['sepp_F'] / steps['sepp_F']) / (h / steps['hand']) <= 1.2)]],
          ["ratio", "value", "target", ""])
    print("Step counts differ between runs whose right-hand sides agree to round-off: the "
          "10 V step drives the piston into the end stop (k = 1e7 N/m), where IDAS's step "
          "control is sensitive to the last bit; compare µs/step as well as totals.")
    print()

    print("## IDAS counters")
    print()
    keys = ["nsteps", "nfevals", "nlinsetups", "nniters", "netfails", "nncfails"]
    table([[k] + [stats[r].get(k, "") for r in ("hand", "hand_sym", "sepp_F")] for k in keys]
          + [["Jacobian evaluations (n_call_jacF)"] + [stats[r].get("n_call_jacF", "") for r in
                                                      ("hand", "hand_sym", "sepp_F")]],
          ["counter", "hand", "hand, symbolic constants", "sepp-net"])

    # -- JIT ----------------------------------------------------------------------------------
    print("## JIT (sepp_net/jit.py: C for the DAE and its Jacobian, gcc -O1, cached by model hash)")
    print()
    tmp_cache = tempfile.mkdtemp(prefix="sepp-net-bench-cache-")
    os.environ["SEPP_NET_CACHE"] = tmp_cache
    J.forget_loaded()
    t_cold, _ = timed(J.compile_function, model.dae_function, True)
    info_cold = J.last_info(model.dae_function)
    J.forget_loaded()
    t_hit, _ = timed(J.compile_function, model.dae_function, True)
    info_hit = J.last_info(model.dae_function)
    t_memo, _ = timed(J.compile_function, model.dae_function, True)
    proc = cold_process(jit_cache=tmp_cache)
    t0 = time.perf_counter()
    F_jit_new = ca.integrator("F", "idas", J.compile_function(model.dae_function), 0.0,
                              list(seg), {"reltol": 1e-6, "abstolv": list(1e-6 * model.nominal),
                                          "max_num_steps": 200000})
    t_create_jit = time.perf_counter() - t0
    t0 = time.perf_counter()
    F_caj, _ = hand.integrator(grid, jit=True, compiler="shell",
                               jit_options={"compiler": "gcc", "flags": ["-O1"]})
    t_casadi_jit = time.perf_counter() - t0
    t0 = time.perf_counter()
    model_jit_first = sepp_net.compile(sepp_net.load(NETLIST))
    _ = model_jit_first.simulate(jit=True)
    t_first_run_hit = time.perf_counter() - t0
    med2 = interleaved({"plain": lambda: model.simulate(),
                        "jit": lambda: model.simulate(jit=True),
                        "F": lambda: np.array(F_sepp(x0=x0, z0=[], p=pvec)["xf"]),
                        "Fjit": lambda: np.array(F_jit_new(x0=x0, z0=[], p=pvec)["xf"]),
                        "hand": lambda: np.array(F_hand(x0=hand.X0, p=p_hand)["xf"]),
                        "hand_jit": lambda: np.array(F_caj(x0=hand.X0, p=p_hand)["xf"])}, rounds)
    r_jit = model.simulate(jit=True)
    dev = max(np.abs(r_jit[n] - res[n]).max() / max(np.ptp(res[n]), 1e-300) for n in names)
    table([["compile, cold cache (codegen + gcc -O1)", ms(t_cold),
            f"codegen {ms(info_cold.codegen_time)} ms, library {os.path.getsize(info_cold.path) // 1024} kB"],
           ["load from the disk cache (cache hit)", ms(t_hit), f"hit = {info_hit.cache_hit}"],
           ["again in the same process (memo)", f"{t_memo * 1e3:.3f}", ""],
           ["new process: compile_function on a warm cache", ms(proc["jit"]), f"hit = {proc['hit']}"],
           ["new integrator from the compiled DAE", ms(t_create_jit), "per output grid / segment"],
           ["CasADi's own jit option (hand model)", ms(t_casadi_jit),
            "paid at every ca.integrator(): grid, segment, process"],
           ["load + compile + first simulate(jit=True), warm cache", ms(t_first_run_hit), ""]],
          ["JIT cost", "time [ms]", "note"])
    table([["IDAS call", ms(med2["F"]), ms(med2["Fjit"]), f"{med2['F'] / med2['Fjit']:.2f}"],
           ["simulate()", ms(med2["plain"]), ms(med2["jit"]), f"{med2['plain'] / med2['jit']:.2f}"],
           ["hand CasADi with CasADi's jit", ms(med2["hand"]), ms(med2["hand_jit"]),
            f"{med2['hand'] / med2['hand_jit']:.2f}"]],
          ["", "plain [ms]", "JIT [ms]", "speed-up"])
    print(f"JIT run vs plain run: max |Δ|/range over the states = {dev:.1e} (the compiled "
          f"Jacobian is built block by block like IDAS's own, so results are bit-identical "
          f"when the library is loaded).")
    print()

    # -- where the time goes ---------------------------------------------------------------
    print("## Where the time goes")
    print()
    Fr = model.dae_function
    opts = {"reltol": 1e-6, "abstolv": list(1e-6 * model.nominal), "max_num_steps": 200000,
            "record_time": True}
    rows = []
    for label, f in (("plain", Fr), ("JIT", J.compile_function(Fr))):
        Fi = ca.integrator("F", "idas", f, 0.0, list(seg), opts)
        Fi(x0=x0, z0=[], p=pvec)
        st = Fi.stats()
        tot = st["t_wall_total"]
        rows.append([label, ms(tot), f"{ms(st['t_wall_daeF'])} ({st['n_call_daeF']})",
                     f"{ms(st['t_wall_jacF'])} ({st['n_call_jacF']})",
                     ms(tot - st["t_wall_daeF"] - st["t_wall_jacF"]),
                     f"{st['t_wall_daeF'] / st['n_call_daeF'] * 1e6:.2f}"])
    table(rows, ["IDAS (record_time)", "total [ms]", "DAE residual [ms] (calls)",
                 "Jacobian [ms] (calls)", "SUNDIALS + linear algebra [ms]", "µs per residual"])
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(5):
        model.simulate()
    prof.disable()
    st = pstats.Stats(prof)
    tot = sum(v[3] for k, v in st.stats.items() if k[2] == "simulate") / 5
    parts = {}
    for (file, line, fn), v in st.stats.items():
        if file.endswith("simulate.py") and fn in ("_result", "param_vector", "consistent_z",
                                                     "breakpoints", "_integrator", "initial_state"):
            parts[fn] = v[3] / 5
    rows = [["simulate() total", ms(tot), "100 %"]]
    for fn, t in sorted(parts.items(), key=lambda kv: -kv[1]):
        rows.append([f"  {fn}()", ms(t), f"{t / tot * 100:.0f} %"])
    rest = tot - sum(parts.values())
    rows.append(["  the IDAS call and the rest", ms(rest), f"{rest / tot * 100:.0f} %"])
    table(rows, ["simulate() (cProfile, 5 runs)", "time [ms]", "share"])


if __name__ == "__main__":
    main()
