"""Shared helpers of the benchmarks: timing, tables, machine line. Asserts nothing."""
from __future__ import annotations

import datetime
import os
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NETLISTS = ROOT / "netlists"
if str(ROOT / "benchmarks") not in sys.path:
    sys.path.insert(0, str(ROOT / "benchmarks"))


def machine() -> str:
    cpu = platform.processor() or "cpu"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import casadi
    import numpy
    import scipy
    return (f"{datetime.date.today().isoformat()}, {cpu}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}, casadi {casadi.__version__}, "
            f"numpy {numpy.__version__}, scipy {scipy.__version__}")


def header(title: str) -> None:
    print(f"# {title}")
    print(f"# {machine()}")
    try:
        print(f"# load average at start (1/5/15 min): "
              f"{' / '.join(f'{v:.2f}' for v in os.getloadavg())} (other work on the "
              f"machine inflates absolute times; the ratios are measured side by side)")
    except OSError:
        pass
    print()


def timed(fn, *args, **kw):
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    return time.perf_counter() - t0, out


def interleaved(fns: dict, rounds: int = 7) -> dict:
    """Median wall time of each callable, calling them in turn each round (noise-fair)."""
    return {k: med for k, (_, med) in interleaved_stats(fns, rounds).items()}


def interleaved_stats(fns: dict, rounds: int = 7) -> dict:
    """{name: (min, median)} wall time of each callable, called in turn each round."""
    times = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: (min(v), statistics.median(v)) for k, v in times.items()}


def ms(s: float) -> str:
    return f"{s * 1e3:,.1f}" if s < 10 else f"{s * 1e3:,.0f}"


def table(rows: list[list], head: list[str]) -> None:
    """A GitHub-markdown table (also readable in a terminal)."""
    cells = [[str(c) for c in head]] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(head))]

    def line(r):
        return "| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |"
    print(line(cells[0]))
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for r in cells[1:]:
        print(line(r))
    print()


def verdict(ok: bool) -> str:
    return "meets" if ok else "MISSES"


def rss_mb() -> float:
    """Peak resident memory of this process [MB] (ru_maxrss)."""
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
