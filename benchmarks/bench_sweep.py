"""bench_sweep: 100 Kp values on netlists/closed_loop.yaml with one compiled model.

Runs sepp_net.analysis.sweep (step metrics of x for every Kp in 1..12) serially and on 2
processes, and compares each wall time with 100 × the time of one run (a one-point
sweep: simulate + metrics) measured in the same process next to it (target: 2 processes
≤ 0.6 × that). Also: the process pool with the
"path" transport (every worker loads and compiles the netlist once, as spawned workers
on other platforms must), and the same 100 runs with ``simulate(jit=True)`` in the
workers (the compiled library comes from the disk cache). Asserts nothing.

    python benchmarks/bench_sweep.py [--runs 100] [--jobs 2]
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from _common import NETLISTS, header, ms, table, verdict

NETLIST = NETLISTS / "closed_loop.yaml"


def _burn(_):
    s = 0
    for i in range(2_000_000):
        s += i
    return s


def available_speedup(jobs: int) -> float:
    """Serial / pool time of a pure-CPU Python task: the parallelism the machine offers
    right now (< jobs when other processes occupy cores)."""
    import multiprocessing as mp
    t0 = time.perf_counter()
    for i in range(4 * jobs):
        _burn(i)
    t_serial = time.perf_counter() - t0
    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    with ctx.Pool(jobs) as pool:
        pool.map(_burn, range(jobs))
        t0 = time.perf_counter()
        pool.map(_burn, range(4 * jobs))
        t_pool = time.perf_counter() - t0
    return t_serial / t_pool


def timed_sim(model):
    t0 = time.perf_counter()
    model.simulate(params={"kp": 5.0})
    return time.perf_counter() - t0


class JitStepTask:
    """Like the sweep's own task, with simulate(jit=True) (picklable)."""

    def __call__(self, model, kp):
        from sepp_net.analysis.metrics import step_metrics
        res = model.simulate(params={"kp": kp}, jit=True)
        return step_metrics(res.time, res["x"], t_step=0.0, y_ref=0.4).to_dict()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    n, jobs = args.runs, args.jobs
    header(f"bench_sweep: {n} Kp values on closed_loop.yaml (10 s, 1 ms grid), one compile")

    import sepp_net
    from sepp_net import jit as J
    from sepp_net.analysis import sweep
    from sepp_net.analysis.parallel import run_tasks

    t0 = time.perf_counter()
    model = sepp_net.compile(sepp_net.load(NETLIST))
    t_compile = time.perf_counter() - t0
    kps = list(np.linspace(1.0, 12.0, n))
    grid = {"kp": kps}

    kw = dict(output="x", y_ref="$u_ref / 25", progress=False)

    def single(jit=False, reps=5):
        """Median time of one run (a one-point serial sweep: simulate + step metrics),
        measured right next to each sweep."""
        ts = []
        for kp in (2.0, 5.0, 8.0, 11.0, 5.0)[:reps]:
            t0 = time.perf_counter()
            if jit:
                run_tasks(model, JitStepTask(), [kp], jobs=1, progress=False)
            else:
                sweep(model, {"kp": [kp]}, jobs=1, **kw)
            ts.append(time.perf_counter() - t0)
        return statistics.median(ts)

    model.simulate(params={"kp": 5.0})
    model.simulate(params={"kp": 5.0}, jit=True)          # compile once (or load) here
    results = {}
    t_sim = statistics.median([timed_sim(model) for _ in range(3)])
    speedup_before = available_speedup(jobs)

    def measure(label, fn, jit=False):
        before = single(jit)
        t0 = time.perf_counter()
        out = fn()
        wall = time.perf_counter() - t0
        after = single(jit)
        results[label] = (wall, statistics.median([before, after]), out)

    measure("serial", lambda: sweep(model, grid, jobs=1, **kw))
    measure("fork", lambda: sweep(model, grid, jobs=jobs, **kw))
    measure("path", lambda: sweep(model, grid, jobs=jobs, transport="path", **kw))
    measure("jit", lambda: run_tasks(model, JitStepTask(), kps, jobs=jobs, progress=False)[0],
            jit=True)

    serial, par, par_path = (results[k][2] for k in ("serial", "fork", "path"))
    same = np.allclose(serial.column("T63"), par.column("T63"), equal_nan=True) and \
        np.allclose(serial.column("T63"), par_path.column("T63"), equal_nan=True)
    dev_jit = np.nanmax(np.abs(np.array([r["T63"] for r in results["jit"][2]])
                               - serial.column("T63")))
    print(f"compile (load + compile) once: {ms(t_compile)} ms; one run (simulate + step "
          f"metrics of x): {ms(results['serial'][1])} ms (JIT: {ms(results['jit'][1])} ms; "
          f"a full model.simulate(), every variable evaluated: {ms(t_sim)} ms); failed runs: "
          f"{len(serial.failures)}; serial and parallel tables identical: {same}; JIT T63 vs "
          f"plain: max |Δ| = {dev_jit:.1e} s")
    print()
    labels = {"serial": "sweep, serial",
              "fork": f"sweep, {jobs} processes (fork: the compiled model is shared)",
              "path": f"sweep, {jobs} processes (path: one compile per worker)",
              "jit": f"{n} × simulate(jit=True), {jobs} processes"}
    rows = []
    for key, label in labels.items():
        wall, t1, _ = results[key]
        ratio = wall / (n * t1)
        target = "≤ 0.6" if key in ("fork", "path") else ""
        rows.append([label, ms(t1), ms(n * t1), ms(wall), f"{ratio:.2f}", target,
                     verdict(ratio <= 0.6) if target else ""])
    table(rows, ["runs", "one run [ms]", f"{n} × one run [ms]", "sweep wall [ms]",
                 "ratio", "target", ""])
    t_s, t_f, t_p = (results[k][0] for k in ("serial", "fork", "path"))
    avail = (available_speedup(jobs) + speedup_before) / 2
    print(f"Parallelism this machine offered during the run (a pure-CPU task, serial / "
          f"{jobs} processes, before and after): {speedup_before:.2f} and "
          f"{2 * avail - speedup_before:.2f} (ideal {jobs}); the best ratio reachable "
          f"with it is about {1 / avail:.2f}.")
    print(f"One run is timed (median of 5) just before and after each sweep, so the ratio "
          f"compares like with like on a shared machine. Parallel efficiency on {jobs} "
          f"cores: {t_s / t_f / jobs:.2f} (fork), {t_s / t_p / jobs:.2f} (path); worker "
          f"compiles (path): {sum(par_path.meta.get('compiles', {}).values())}.")
    del J


if __name__ == "__main__":
    main()
