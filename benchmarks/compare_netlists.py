"""Compare `sepp-net simulate` CSVs of every shipped netlist between two installations.

Used when the library is refactored: the refactoring must not move results (1e-9
relative) except where a physics fix is deliberate, and then the report says how much.

    python benchmarks/compare_netlists.py --base /tmp/lib-base/.venv/bin/sepp-net \
        --new .venv/bin/sepp-net --out /tmp/compare [--netlists netlists/*.yaml]

For each netlist it runs both commands (``simulate NETLIST -o CSV``), then prints, per
column, the largest deviation relative to the column's largest value (max|new - base| /
max|base|) and flags columns above ``--rtol`` (default 1e-9) whose absolute deviation is
also above ``--atol`` (default 1e-12: a column that is 0 up to round-off, such as an unused
integrator state, is not a move). Exit status 1 when a netlist fails in one installation
or a column moves.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def run(cmd: str, netlist: Path, csv: Path) -> str | None:
    """Simulate ``netlist`` into ``csv``; the error text if it fails, else None."""
    proc = subprocess.run([cmd, "simulate", str(netlist), "-o", str(csv)],
                          capture_output=True, text=True)
    return None if proc.returncode == 0 else (proc.stdout + proc.stderr).strip()


def read(csv: Path) -> dict[str, np.ndarray]:
    header = csv.read_text().splitlines()[0].split(",")
    body = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    return {name: body[:, i] for i, name in enumerate(header)}


def deviations(base: dict, new: dict, atol: float = 0.0) -> dict[str, float]:
    """Per column: max |new - base| / max |base|, 0 when max |new - base| <= atol (inf
    when the shapes differ)."""
    out = {}
    for name, b in base.items():
        n = new.get(name)
        if n is None or n.shape != b.shape:
            out[name] = float("inf")
            continue
        diff = float(np.max(np.abs(n - b)))
        out[name] = 0.0 if diff <= atol else diff / max(float(np.max(np.abs(b))), 1e-300)
    for name in new.keys() - base.keys():
        out[name] = float("inf")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="sepp-net command of the baseline")
    ap.add_argument("--new", required=True, help="sepp-net command of the new version")
    ap.add_argument("--out", default="/tmp/compare_netlists", help="folder for the CSVs")
    ap.add_argument("--netlists", nargs="*", type=Path,
                    default=sorted((ROOT / "netlists").glob("*.yaml")))
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("--atol", type=float, default=1e-12)
    ap.add_argument("--reuse-base", action="store_true",
                    help="keep baseline CSVs already in --out")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    bad = 0
    for net in args.netlists:
        csv_b, csv_n = out / f"{net.stem}.base.csv", out / f"{net.stem}.new.csv"
        err_b = None if (args.reuse_base and csv_b.exists()) else run(args.base, net, csv_b)
        err_n = run(args.new, net, csv_n)
        if err_b or err_n:
            print(f"{net.name}: FAILED base={err_b!r} new={err_n!r}")
            bad += 1
            continue
        dev = deviations(read(csv_b), read(csv_n), args.atol)
        worst = max(dev, key=dev.get)
        moved = {k: v for k, v in dev.items() if v > args.rtol}
        flag = "MOVED" if moved else "same"
        print(f"{net.name}: {flag}, worst {worst} {dev[worst]:.3g}")
        for k, v in sorted(moved.items(), key=lambda kv: -kv[1]):
            print(f"    {k}: {v:.3g}")
        bad += bool(moved)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
