"""bench_scaling: N independent closed-loop axes sharing one supply, N = 1, 5, 10, 25, 50.

Each axis is the closed loop of netlists/closed_loop.yaml (valve, cylinder, mass, spring,
load, sensor, transducer, P controller, step reference); all valves hang on one
PressureSource and one Atmosphere. The step height differs per axis (2..10 V) so the
axes do not move in lockstep. Every N runs in a fresh process (clean peak memory):
load, compile, IDAS call and simulate() times, peak RSS, IDAS steps, Jacobian non-zeros,
and the IDAS call with linear_solver "qr" (CasADi's default, sparse QR) against
"csparse" (sparse LU). Then log-log exponents of time vs N (target ≤ 1.3).

    python benchmarks/bench_scaling.py [--sizes 1,5,10,25,50] [--t-end 2] [--profile]

``--profile`` runs cProfile on the compile of the largest N and prints where it goes.
Asserts nothing.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from _common import ROOT, header, ms, table, verdict

AXIS = """\
  valve{i}:    {{type: pneumatic.ProportionalValve43, area: 7 mm^2, cd: 0.72, f_n: 80 Hz, zeta: 0.8, u_max: 10 V}}
  cylinder{i}: {{type: pneumatic.Cylinder, kind: asymmetric, bore: 100 mm, rod_diameter: 50 mm,
                stroke: 0.4 m, V0_A: 50 cm^3, V0_B: 50 cm^3, h: 50 W/(m^2*K), b_visc: 75 N*s/m}}
  mass{i}:     {{type: mechanical.Mass, m: 25 kg, x0: 0 m}}
  spring{i}:   {{type: mechanical.Spring, k: 1000 N/m}}
  ground{i}:   {{type: mechanical.Fixed}}
  load{i}:     {{type: mechanical.Force, F: -2000 N}}
  sensor{i}:   {{type: mechanical.PositionSensor}}
  transducer{i}: {{type: signal.Gain, k: 25 V/m}}
  ref{i}:      {{type: signal.Step, height: {height} V, t_step: 0 s}}
  error{i}:    {{type: signal.Sum, k1: 1, k2: -1}}
  ctrl{i}:     {{type: signal.PID, kp: $kp, ki: 0, kd: 0, y_min: -10 V, y_max: 10 V}}
"""
CONN = """\
  - [supply.port, valve{i}.P]
  - [exhaust.port, valve{i}.T]
  - [valve{i}.A, cylinder{i}.A]
  - [valve{i}.B, cylinder{i}.B]
  - [cylinder{i}.rod, mass{i}.flange, spring{i}.a, load{i}.flange, sensor{i}.flange]
  - [spring{i}.b, ground{i}.flange]
  - [sensor{i}.x, transducer{i}.u]
  - [ref{i}.y, error{i}.u1]
  - [transducer{i}.y, error{i}.u2]
  - [error{i}.y, ctrl{i}.u]
  - [ctrl{i}.y, valve{i}.u]
"""


def netlist_text(n: int, t_end: float) -> str:
    comps = "".join(AXIS.format(i=i, height=2.0 + 8.0 * i / max(n - 1, 1)) for i in range(n))
    conns = "".join(CONN.format(i=i) for i in range(n))
    return (f"name: axes_{n}\ndescription: {n} closed-loop axes on one supply (generated)\n"
            f"parameters: {{kp: 5}}\ncomponents:\n"
            f"  supply:  {{type: pneumatic.PressureSource, p: 7 bar, T: 293.15 K}}\n"
            f"  exhaust: {{type: pneumatic.Atmosphere}}\n{comps}connections:\n{conns}"
            f"simulation: {{t_end: {t_end} s, output_step: 1 ms, rtol: 1e-6}}\n")


def worker(n: int, t_end: float, solvers: list[str], profile: bool, jit: bool = False) -> dict:
    import resource

    import casadi as ca

    import sepp_net

    def rss():
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0

    rss0 = rss()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, f"axes_{n}.yaml")
        with open(path, "w") as fh:
            fh.write(netlist_text(n, t_end))
        sepp_net.load(path)            # warm the unit registry and the library import
        t0 = time.perf_counter()
        net = sepp_net.load(path)
        t_load = time.perf_counter() - t0
        prof_text = ""
        if profile:
            import cProfile
            import io
            import pstats
            pr = cProfile.Profile()
            pr.enable()
        t0 = time.perf_counter()
        model = sepp_net.compile(net)
        t_compile = time.perf_counter() - t0
        if profile:
            pr.disable()
            s = io.StringIO()
            pstats.Stats(pr, stream=s).sort_stats("cumulative").print_stats(30)
            prof_text = s.getvalue()
    rss_compile = rss()
    c = model.dae.counts
    grid = np.arange(int(round(t_end / 1e-3)) + 1) * 1e-3
    pvec = model.param_vector()
    x0 = model.initial_state(pvec)
    jac = ca.jacobian(model.dae.ode, model.dae.x)
    out = {"n": n, "states": c["states"], "algebraic": c["algebraic variables"],
           "equations": c["equations"], "instructions": model.dae_function.n_instructions(),
           "jac_nnz": int(jac.nnz()), "load": t_load, "compile": t_compile,
           "rss_before": rss0, "rss_compile": rss_compile, "profile": prof_text}
    for solver in solvers:
        opts = {"reltol": 1e-6, "abstolv": list(1e-6 * model.nominal),
                "max_num_steps": 200000, "calc_ic": True, "disable_internal_warnings": True,
                "linear_solver": solver}
        F = ca.integrator("F", "idas", model.dae_function, 0.0, list(grid[1:]), opts)
        t0 = time.perf_counter()
        X = np.array(F(x0=x0, z0=model.consistent_z(0.0, x0, pvec), p=pvec)["xf"])
        out[f"idas_{solver}"] = time.perf_counter() - t0
        out[f"steps_{solver}"] = int(F.stats()["nsteps"])
        out[f"x_end_{solver}"] = float(X[[s.name for s in model.dae.states].index("mass0.x"), -1])
    if jit:
        from sepp_net import jit as J
        with tempfile.TemporaryDirectory() as cache:
            os.environ["SEPP_NET_CACHE"] = cache
            t0 = time.perf_counter()
            fj = J.compile_function(model.dae_function)
            out["jit_compile"] = time.perf_counter() - t0
            opts = {"reltol": 1e-6, "abstolv": list(1e-6 * model.nominal),
                    "max_num_steps": 200000, "calc_ic": True, "disable_internal_warnings": True}
            F = ca.integrator("F", "idas", fj, 0.0, list(grid[1:]), opts)
            t0 = time.perf_counter()
            np.array(F(x0=x0, z0=model.consistent_z(0.0, x0, pvec), p=pvec)["xf"])
            out["idas_jit"] = time.perf_counter() - t0
            out["steps_jit"] = int(F.stats()["nsteps"])
    t0 = time.perf_counter()
    res = model.simulate()
    out["simulate"] = time.perf_counter() - t0
    out["steps"] = res.meta["steps"]
    out["rss_end"] = rss()
    return out


def fit_exponent(ns, ts):
    ns, ts = np.asarray(ns, float), np.asarray(ts, float)
    ok = ts > 0
    return float(np.polyfit(np.log(ns[ok]), np.log(ts[ok]), 1)[0])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1,5,10,25,50")
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--solvers", default="qr,csparse")
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--jit", action="store_true", help="also compile each model to C (slow)")
    ap.add_argument("--worker", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    solvers = args.solvers.split(",")
    if args.worker is not None:
        print(json.dumps(worker(args.worker, args.t_end, solvers, args.profile, args.jit)))
        return
    sizes = [int(s) for s in args.sizes.split(",")]
    header(f"bench_scaling: N closed-loop axes on one supply, {args.t_end:g} s simulated, "
           f"1 ms grid, rtol 1e-6")
    rows = []
    for n in sizes:
        cmd = [sys.executable, __file__, "--worker", str(n), "--t-end", str(args.t_end),
               "--solvers", args.solvers]
        if args.profile and n == sizes[-1]:
            cmd.append("--profile")
        if args.jit:
            cmd.append("--jit")
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        if proc.returncode:
            print(f"N = {n}: failed\n{proc.stderr[-2000:]}")
            continue
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        rows.append(r)
        print(f"  N = {n}: compile {r['compile']:.2f} s, IDAS {r['idas_' + solvers[0]]:.2f} s",
              file=sys.stderr)
    print("## Sizes and times")
    print()
    table([[r["n"], r["states"], r["algebraic"], r["equations"], r["jac_nnz"], r["instructions"],
            ms(r["load"]), ms(r["compile"])]
           + [f"{ms(r['idas_' + s])} ({r['steps_' + s]})" for s in solvers]
           + [ms(r["simulate"]), f"{r['rss_compile'] - r['rss_before']:.0f}",
              f"{r['rss_end']:.0f}"] for r in rows],
          ["N", "states", "z", "equations", "∂f/∂x nnz", "SX instr.", "load [ms]",
           "compile [ms]"] + [f"IDAS {s} [ms] (steps)" for s in solvers]
          + ["simulate() [ms]", "compile RSS [MB]", "peak RSS [MB]"])
    if len(rows) >= 2:
        ns = [r["n"] for r in rows]
        exps = [["load", fit_exponent(ns, [r["load"] for r in rows])],
                ["compile", fit_exponent(ns, [r["compile"] for r in rows])],
                ["load + compile", fit_exponent(ns, [r["load"] + r["compile"] for r in rows])]]
        for s in solvers:
            exps.append([f"IDAS call, {s}", fit_exponent(ns, [r["idas_" + s] for r in rows])])
            exps.append([f"IDAS call per step, {s}",
                         fit_exponent(ns, [r["idas_" + s] / r["steps_" + s] for r in rows])])
        exps.append(["IDAS steps", fit_exponent(ns, [r["steps_" + solvers[0]] for r in rows])])
        exps.append(["simulate()", fit_exponent(ns, [r["simulate"] for r in rows])])
        exps.append(["compile memory (RSS growth)",
                     fit_exponent(ns, [max(r["rss_compile"] - r["rss_before"], 1e-3)
                                       for r in rows])])
        print("## Log-log exponents (time ∝ N^k, least squares over the sizes)")
        print()
        table([[name, f"{k:.2f}", "≤ 1.3" if name.split(",")[0] in (
            "compile", "load + compile", "IDAS call") or name.startswith("IDAS call per") else "",
                verdict(k <= 1.3) if name.split(",")[0] in ("compile", "load + compile",
                                                            "IDAS call") else ""]
               for name, k in exps], ["quantity", "exponent k", "target", ""])
        if len(solvers) > 1:
            a, b = solvers[:2]
            print(f"## Linear solver: {b} vs {a} (IDAS call time ratio {b}/{a})")
            print()
            table([[r["n"], r["states"], f"{r['idas_' + b] / r['idas_' + a]:.2f}",
                    f"{abs(r['x_end_' + b] - r['x_end_' + a]):.1e}"] for r in rows],
                  ["N", "states", f"{b} / {a}", "|Δ x_end| axis 0 [m]"])
    if args.jit and rows:
        print("## JIT per size (sepp_net/jit.py, cold cache)")
        print()
        table([[r["n"], r["states"], ms(r["jit_compile"]), ms(r["idas_" + solvers[0]]),
                f"{ms(r['idas_jit'])} ({r['steps_jit']})",
                f"{r['idas_' + solvers[0]] / r['idas_jit']:.2f}"] for r in rows],
              ["N", "states", "JIT compile [ms]", f"IDAS {solvers[0]} [ms]",
               "IDAS JIT [ms] (steps)", "speed-up"])
        if len(rows) >= 2:
            print(f"JIT compile exponent: "
                  f"{fit_exponent([r['n'] for r in rows], [r['jit_compile'] for r in rows]):.2f}")
            print()
    for r in rows:
        if r.get("profile"):
            print(f"## cProfile of compile, N = {r['n']} (top by cumulative time)")
            print()
            print("```")
            print(r["profile"][:6000])
            print("```")


if __name__ == "__main__":
    main()
