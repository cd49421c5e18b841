"""bench_startup: import sepp_net + load + compile of netlists/closed_loop.yaml in a new
process, beside the target (≤ 0.5 s), and what ``python -X importtime`` says the import
spends its time on. Each round is a fresh interpreter; the pint definition cache and the
disk caches are warm after the first round (the first is reported on its own). Asserts
nothing. The CPU time of the same span (user + system of the process) is printed too: on a
shared machine the wall time includes waiting for a core, the CPU time much less so.

    python benchmarks/bench_startup.py [--rounds 7]
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

from _common import NETLISTS, ROOT, header, ms, table, verdict

TARGET = 0.5
CODE = r"""
import json, sys, time
c0, t0 = time.process_time(), time.perf_counter(); import sepp_net; t1 = time.perf_counter()
net = sepp_net.load(sys.argv[1]); t2 = time.perf_counter()
sepp_net.compile(net); t3 = time.perf_counter(); c3 = time.process_time()
print(json.dumps({"import": t1 - t0, "load": t2 - t1, "compile": t3 - t2, "total": t3 - t0,
                  "cpu": c3 - c0}))
"""


def one_process() -> dict:
    out = subprocess.run([sys.executable, "-c", CODE, str(NETLISTS / "closed_loop.yaml")],
                         capture_output=True, text=True, cwd=ROOT, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def importtime(top: int = 8) -> list[tuple[str, float, float]]:
    """(module, self [s], cumulative [s]) of the slowest top-level imports of sepp_net."""
    out = subprocess.run([sys.executable, "-X", "importtime", "-c", "import sepp_net"],
                         capture_output=True, text=True, cwd=ROOT, check=True)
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
    first = one_process()
    runs = [one_process() for _ in range(args.rounds)]
    keys = ["import", "load", "compile", "total", "cpu"]
    rows = [["first process (caches as found)"] + [ms(first[k]) for k in keys] + ["", ""]]
    for label, f in (("min", min), ("median", statistics.median)):
        vals = {k: f(r[k] for r in runs) for k in keys}
        rows.append([f"{label} of {args.rounds} new processes"] + [ms(vals[k]) for k in keys]
                    + [ms(TARGET), verdict(vals["total"] <= TARGET)])
    table(rows, ["", "import sepp_net [ms]", "load [ms]", "compile [ms]", "total [ms]",
                 "CPU time of the total [ms]", "target [ms]", ""])
    print("## python -X importtime -c 'import sepp_net' (top-level and first two levels)")
    print()
    table([[n, ms(s), ms(c)] for n, s, c in importtime()],
          ["module", "self [ms]", "cumulative [ms]"])


if __name__ == "__main__":
    main()
