"""bench_startup: import sepp_net + load + compile of netlists/closed_loop.yaml in a new
process, beside the target (<= 0.5 s wall), where its CPU time goes, the `sepp-net check`
and `sepp-net simulate` commands in new processes, and what ``python -X importtime``
says the import spends its time on. Asserts nothing.

Each round is a fresh interpreter, run as a user's is: with Python's bytecode cache
(``__pycache__``; a ``pip install`` writes it, an editable install at the first import).
``PYTHONDONTWRITEBYTECODE`` is removed from the children's environment: where it is set
(some sandboxes and CI images) and no cache was ever written, every process compiles the
~70 modules of sepp-net from source, ~0.1-0.2 s of CPU more. The first process warms the
bytecode, pint-definition and disk caches and is reported on its own. The CPU time (user
+ system of the process) is printed beside the wall time: on a shared machine the wall
time includes waiting for a core, the CPU time much less so.

    python benchmarks/bench_startup.py [--rounds 7]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import NETLISTS, ROOT, header, ms, table, verdict

TARGET = 0.5
NET = str(NETLISTS / "closed_loop.yaml")
CODE = r"""
import json, sys, time
c0, t0 = time.process_time(), time.perf_counter(); import sepp_net; t1 = time.perf_counter()
net = sepp_net.load(sys.argv[1]); t2 = time.perf_counter()
sepp_net.compile(net); t3 = time.perf_counter(); c3 = time.process_time()
print(json.dumps({"import": t1 - t0, "load": t2 - t1, "compile": t3 - t2, "total": t3 - t0,
                  "cpu": c3 - c0}))
"""
# CPU time of each stage of the same span, the third-party imports first, in import order
STAGES = r"""
import json, sys, time
c = [time.process_time()]
import numpy, casadi; c.append(time.process_time())
import yaml, pint; c.append(time.process_time())
import sepp_net; c.append(time.process_time())
import sepp_net.components; c.append(time.process_time())
net = sepp_net.load(sys.argv[1]); c.append(time.process_time())
sepp_net.compile(net); c.append(time.process_time())
print(json.dumps([b - a for a, b in zip(c, c[1:])]))
"""
STAGE_NAMES = ["numpy + casadi", "yaml + pint",
               "sepp_net (its modules, the pint registry read from its cache)",
               "the component library (sepp_net.components)", "load", "compile"]
OUT = Path(tempfile.mkdtemp(prefix="bench_startup-")) / "out.csv"
COMMANDS = {"sepp-net check closed_loop.yaml": ["check", NET],
            "sepp-net simulate closed_loop.yaml -o out.csv (10 s run)":
                ["simulate", NET, "-o", str(OUT)]}


def user_env() -> dict:
    """This process's environment with Python's bytecode cache on."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def run(args: list[str], env: dict) -> tuple[str, float, float]:
    """(stdout, wall [s], CPU [s]) of one new interpreter."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=ROOT,
                         env=env, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return out.stdout, wall, cpu


def one_process(env: dict) -> dict:
    out, _, _ = run(["-c", CODE, NET], env)
    return json.loads(out.strip().splitlines()[-1])


def summary_rows(label: str, runs: list[dict]) -> list[list]:
    keys = ["import", "load", "compile", "total", "cpu"]
    rows = []
    for name, f in (("min", min), ("median", statistics.median)):
        vals = {k: f(r[k] for r in runs) for k in keys}
        rows.append([f"{label}: {name} of {len(runs)}"] + [ms(vals[k]) for k in keys]
                    + [ms(TARGET), verdict(vals["total"] <= TARGET)])
    return rows


def importtime(top: int = 8) -> list[tuple[str, float, float]]:
    """(module, self [s], cumulative [s]) of the slowest top-level imports of sepp_net."""
    out = subprocess.run([sys.executable, "-X", "importtime", "-c", "import sepp_net"],
                         capture_output=True, text=True, cwd=ROOT, env=user_env(),
                         check=True)
    rows = []
    for line in out.stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        self_us, cum_us, name = line[len("import time:"):].split("|")
        depth = (len(name) - len(name.lstrip())) // 2
        if depth <= 2:
            rows.append((name.strip(), int(self_us) / 1e6, int(cum_us) / 1e6))
    return sorted(rows, key=lambda r: -r[2])[:top]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    header("bench_startup: import + load + compile of closed_loop.yaml in a new process")
    env = user_env()
    first = one_process(env)
    runs = [one_process(env) for _ in range(args.rounds)]
    keys = ["import", "load", "compile", "total", "cpu"]
    rows = [["first process (caches as found)"] + [ms(first[k]) for k in keys] + ["", ""]]
    rows += summary_rows("new processes", runs)
    table(rows, ["", "import sepp_net [ms]", "load [ms]", "compile [ms]", "total [ms]",
                 "CPU time of the total [ms]", "target [ms]", ""])

    print("## Where the CPU time of import + load + compile goes (median of the rounds)")
    print()
    stages = [json.loads(run(["-c", STAGES, NET], env)[0]) for _ in range(args.rounds)]
    table([[n, ms(statistics.median(s[i] for s in stages))] for i, n in enumerate(STAGE_NAMES)]
          + [["total", ms(statistics.median(sum(s) for s in stages))]],
          ["stage", "CPU [ms]"])

    print("## Commands in a new process (min / median of the rounds)")
    print()
    rows = []
    for label, argv in COMMANDS.items():
        times = [run(["-m", "sepp_net.cli", *argv], env)[1:] for _ in range(args.rounds)]
        walls, cpus = [t[0] for t in times], [t[1] for t in times]
        rows.append([label, f"{ms(min(walls))} / {ms(statistics.median(walls))}",
                     f"{ms(min(cpus))} / {ms(statistics.median(cpus))}"])
    table(rows, ["command", "wall [ms]", "CPU [ms]"])

    print("## python -X importtime -c 'import sepp_net' (top-level and first two levels)")
    print()
    table([[n, ms(s), ms(c)] for n, s, c in importtime()],
          ["module", "self [ms]", "cumulative [ms]"])
    OUT.unlink(missing_ok=True)
    OUT.parent.rmdir()
    try:
        print(f"load average at the end (1/5/15 min): "
              f"{' / '.join(f'{v:.2f}' for v in os.getloadavg())}")
    except OSError:
        pass


if __name__ == "__main__":
    main()
