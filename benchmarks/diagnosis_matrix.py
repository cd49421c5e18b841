"""Confusion matrix of the model-vs-measurement diagnosis (issue 5).

For every effect of the library x several hidden values across its range x noise seeds
(plus cases with a small decoy error in a nominal parameter), make measured data from
netlists/test_stand.yaml the way a user would (effects add + simulate + sensor noise:
position 0.1 mm, pressure 2 kPa, command 5 mV), give only the CSV to the diagnosis,
and compare what it names with what was hidden.

    python benchmarks/diagnosis_matrix.py                # full matrix (77 cases, 10-30 min)
    python benchmarks/diagnosis_matrix.py --quick        # one value per effect (1-5 min)
    python benchmarks/diagnosis_matrix.py --effects valve.lag,load.mass --seeds 1

Prints the confusion matrix (rows: hidden effect, columns: top-ranked candidate), the
accuracy, how often gap_ratio <= 0.2, how often the fitted parameter is within 15 % of
the hidden value, and the time per diagnosis; ``--out FILE.json`` keeps every case.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from sepp_net.calibrate.data import read_csv          # noqa: E402
from sepp_net.calibrate.diagnose import diagnose      # noqa: E402
from sepp_net.calibrate.synth import synthesize       # noqa: E402

STAND = ROOT / "netlists" / "test_stand.yaml"

# hidden values: realistic, visible, across each effect's useful range
CASES = {
    "friction.coulomb": [{"f_c": 50.0}, {"f_c": 150.0}, {"f_c": 300.0}],
    "friction.stribeck": [{"f_c": 60.0, "df": 30.0, "v_s": 0.01},
                          {"f_c": 100.0, "df": 40.0, "v_s": 0.01},
                          {"f_c": 150.0, "df": 50.0, "v_s": 0.02}],
    "leakage.piston": [{"K": 1e-10}, {"K": 3e-10}, {"K": 1e-9}],
    "leakage.external": [{"K": 1e-10}, {"K": 3e-10}, {"K": 1e-9}],
    "valve.dead_band": [{"overlap": 0.02}, {"overlap": 0.05}, {"overlap": 0.1}],
    "valve.offset": [{"offset": -0.3}, {"offset": 0.15}, {"offset": 0.5}],
    "valve.lag": [{"tau": 0.01}, {"tau": 0.03}, {"tau": 0.06}],
    "dead_volume": [{"dV_A": 50e-6, "dV_B": 0.0}, {"dV_A": 150e-6, "dV_B": 0.0},
                    {"dV_A": 0.0, "dV_B": 100e-6}],
    "supply.restriction": [{"area": 3e-6}, {"area": 5e-6}, {"area": 8e-6}],
    "sensor.offset": [{"offset": -2e-3}, {"offset": 3e-3}, {"offset": 8e-3}],
    "load.mass": [{"dm": 5.0}, {"dm": 10.0}, {"dm": 20.0}],
}
# small errors in nominal parameters, added to some cases: load force +1 %, viscous
# friction +7 %, supply pressure -0.7 %
DECOYS = [{"load.F": -2020.0}, {"cylinder.b_visc": 80.0}, {"supply.p": 6.95e5}]

SHORT = {"friction.coulomb": "coul", "friction.stribeck": "strb", "leakage.piston": "lkP",
         "leakage.external": "lkE", "valve.dead_band": "dband", "valve.offset": "voff",
         "valve.lag": "vlag", "dead_volume": "dvol", "supply.restriction": "supR",
         "sensor.offset": "soff", "load.mass": "mass", "nominal.recalibrate": "recal",
         None: "none"}


def cases(effects, seeds, values_per_effect, decoys):
    out = []
    for eff in effects:
        vals = CASES[eff][:values_per_effect] if values_per_effect else CASES[eff]
        if values_per_effect == 1 and len(CASES[eff]) > 1:
            vals = [CASES[eff][1]]
        for vi, v in enumerate(vals):
            for seed in range(seeds):
                out.append({"effect": eff, "values": v, "seed": 100 * vi + seed, "decoy": {}})
        if decoys:     # the middle value, with a small error in a nominal parameter
            k = list(CASES).index(eff)
            out.append({"effect": eff, "values": CASES[eff][len(CASES[eff]) // 2],
                        "seed": 999, "decoy": DECOYS[k % len(DECOYS)]})
    return out


def param_errors(case, added):
    """Relative errors of the fitted parameters whose hidden value is not 0."""
    if not added or added[0]["effect"] != case["effect"]:
        return {}
    fitted = added[0]["params"]
    return {k: abs(fitted[k] - v) / abs(v) for k, v in case["values"].items() if v != 0}


def run_case(case, tmp, jobs):
    csv = Path(tmp) / "measured.csv"
    synthesize(STAND, csv, effect=case["effect"], values=case["values"], seed=case["seed"],
               decoy=case["decoy"] or None)
    t0 = time.perf_counter()
    report, _ = diagnose(STAND, read_csv(csv), jobs=jobs)
    wall = time.perf_counter() - t0
    top = report["candidates"][0]["effect"] if report["candidates"] else None
    return {**case, "top": top, "added": [a["effect"] for a in report["added"]],
            "params": report["added"][0]["params"] if report["added"] else {},
            "rel_error": param_errors(case, report["added"]),
            "gap_ratio": report["gap_ratio"], "baseline_cost": report["baseline"]["cost"],
            "final_cost": report["final"]["cost"], "time": wall,
            "ranking": [(c["effect"], c["delta_score"]) for c in report["candidates"][:4]]}


def print_matrix(results, effects):
    cols = sorted({r["top"] for r in results} | set(effects),
                  key=lambda e: (e not in effects, effects.index(e) if e in effects else 0,
                                 str(e)))
    head = "hidden \\ top".ljust(20) + "".join(f"{SHORT.get(c, c)[:6]:>7s}" for c in cols)
    print(head + "   correct")
    for eff in effects:
        rows = [r for r in results if r["effect"] == eff]
        if not rows:
            continue
        line = eff.ljust(20)
        for c in cols:
            n = sum(1 for r in rows if r["top"] == c)
            line += f"{(str(n) if n else '.'):>7s}"
        ok = sum(1 for r in rows if r["top"] == eff)
        print(line + f"   {ok}/{len(rows)}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one value, one seed, no decoys")
    ap.add_argument("--seeds", type=int, default=2, help="noise seeds per value")
    ap.add_argument("--no-decoys", action="store_true")
    ap.add_argument("--effects", help="comma-separated subset")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--out", help="write every case as JSON")
    args = ap.parse_args(argv)
    effects = args.effects.split(",") if args.effects else list(CASES)
    todo = cases(effects, 1 if args.quick else args.seeds, 1 if args.quick else 0,
                 not (args.quick or args.no_decoys))
    print(f"{len(todo)} diagnoses of {STAND.name} on {args.jobs} processes "
          f"(load average {os.getloadavg()[0]:.1f})", flush=True)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, case in enumerate(todo, 1):
            r = run_case(case, tmp, args.jobs)
            results.append(r)
            errs = ", ".join(f"{k} {100 * v:.1f} %" for k, v in r["rel_error"].items())
            mark = "ok " if r["top"] == case["effect"] else "MISS"
            print(f"[{i:3d}/{len(todo)}] {mark} {case['effect']:18s} {case['values']} "
                  f"{'decoy ' + str(case['decoy']) if case['decoy'] else ''} -> {r['top']}; "
                  f"gap {r['gap_ratio']:.3g}; {errs}; {r['time']:.1f} s", flush=True)
    print()
    print_matrix(results, effects)
    n = len(results)
    ok = [r for r in results if r["top"] == r["effect"]]
    gap = [r for r in ok if r["gap_ratio"] <= 0.2]
    perr = [v for r in ok for v in r["rel_error"].values()]
    within = sum(1 for v in perr if v <= 0.15)
    times = sorted(r["time"] for r in results)
    print()
    print(f"top-ranked = hidden: {len(ok)}/{n} ({100 * len(ok) / n:.0f} %)")
    print(f"gap_ratio <= 0.2 (when identified): {len(gap)}/{len(ok)}")
    print(f"fitted parameters within 15 %: {within}/{len(perr)}")
    for eff in effects:
        errs = [v for r in ok if r["effect"] == eff for v in r["rel_error"].values()]
        gaps = [r["gap_ratio"] for r in results if r["effect"] == eff]
        if gaps:
            print(f"  {eff:20s} max param error {100 * max(errs) if errs else float('nan'):6.1f} %"
                  f"   max gap ratio {max(gaps):.3g}")
    print(f"time per diagnosis: median {times[n // 2]:.1f} s, max {times[-1]:.1f} s "
          f"({args.jobs} processes)")
    if args.out:
        Path(args.out).write_text(json.dumps(results, indent=1))
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
