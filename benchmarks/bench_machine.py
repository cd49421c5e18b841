"""bench_machine: a machine of N stations, each an A+ B+ B- A- sequence of two cylinders.

Each station is the circuit of netlists/sequence_two_cylinders.yaml written as a
subsystem (``station.yaml``, generated): two double-acting cylinders (D 32 mm, stroke
100 mm) on monostable 5/2 valves with meter-out flow controls (a 2 cm³ tube between
valve and flow control), four limit switches and two latches; its start button is a
Step at ``t_start``. The parent netlist feeds all N
stations from one supply: a 7 bar gauge source, one pressure regulator (6 bar gauge,
qn 600 l/min per station), a 5 m supply line (bore 8 mm·√N) and a 1 l manifold. The stations start
``stagger`` apart (default 0: one master start, as one sequence card drives a machine's
stations; ``--stagger`` spreads them so that every station's events are separate
instants). Every N runs in a fresh process: load, compile, simulate time, states,
algebraic variables, events, steps, peak memory, the air per cycle of one station (ANR
litres, from the flow into its valves' P ports over the cycle), the IDAS linear solver
(``--solvers``: CasADi's ``qr``, the default; ``csparse``, sparse LU; ``mumps``;
``gmres``) and log-log
exponents of time vs N. Asserts nothing; ``--check`` runs one size and prints its numbers
as JSON (the test uses it).

    python benchmarks/bench_machine.py [--sizes 1,5,20,50] [--t-end 1.6] [--solvers qr,csparse]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import ROOT, header, table

STATION = """\
name: station
description: One station of bench_machine, the A+ B+ B- A- sequence of two cylinders.
parameters:
  t_start: 0.1 s
  throttle: 0.6
ports: {P: valve_a.P}
components:
  ex:      {type: pneumatic.Atmosphere}
  start:   {type: signal.Step, height: 1, t_step: $t_start}
  valve_a: {type: pneumatic.Valve52, qn: 300 l/min, qn_ex: 300 l/min, tau: 5 ms}
  fc_a1:   {type: pneumatic.FlowControl, qn: 300 l/min, qn_thr: 100 l/min, throttle: $throttle}
  fc_a2:   {type: pneumatic.FlowControl, qn: 300 l/min, qn_thr: 100 l/min, throttle: $throttle}
  cyl_a:   {type: pneumatic.Cylinder, bore: 32 mm, rod_diameter: 12 mm, stroke: 100 mm,
            V0_A: 5 cm^3, V0_B: 5 cm^3, pB0: 7.01325 bar, h: 0 W/(m^2*K)}
  mass_a:  {type: mechanical.Mass, m: 2 kg, x0: 1 mm}
  fric_a:  {type: mechanical.Friction, f_coulomb: 10 N, v_eps: 1 mm/s}
  pos_a:   {type: mechanical.PositionSensor}
  a0:      {type: signal.LimitSwitch, x_switch: 2 mm, hysteresis: 1 mm, actuated: below, y0: 1}
  a1:      {type: signal.LimitSwitch, x_switch: 98 mm, hysteresis: 1 mm}
  valve_b: {type: pneumatic.Valve52, qn: 300 l/min, qn_ex: 300 l/min, tau: 5 ms}
  fc_b1:   {type: pneumatic.FlowControl, qn: 300 l/min, qn_thr: 100 l/min, throttle: $throttle}
  fc_b2:   {type: pneumatic.FlowControl, qn: 300 l/min, qn_thr: 100 l/min, throttle: $throttle}
  cyl_b:   {type: pneumatic.Cylinder, bore: 32 mm, rod_diameter: 12 mm, stroke: 100 mm,
            V0_A: 5 cm^3, V0_B: 5 cm^3, pB0: 7.01325 bar, h: 0 W/(m^2*K)}
  mass_b:  {type: mechanical.Mass, m: 2 kg, x0: 1 mm}
  fric_b:  {type: mechanical.Friction, f_coulomb: 10 N, v_eps: 1 mm/s}
  pos_b:   {type: mechanical.PositionSensor}
  b0:      {type: signal.LimitSwitch, x_switch: 2 mm, hysteresis: 1 mm, actuated: below, y0: 1}
  b1:      {type: signal.LimitSwitch, x_switch: 98 mm, hysteresis: 1 mm}
  latch_a: {type: signal.Latch}
  latch_b: {type: signal.Latch}
  # the tubes between the valves and the flow controls (2 cm^3 each)
  t_a1:    {type: pneumatic.Volume, V: 2 cm^3, heat: isothermal}
  t_a2:    {type: pneumatic.Volume, V: 2 cm^3, heat: isothermal, p0: 7.01325 bar}
  t_b1:    {type: pneumatic.Volume, V: 2 cm^3, heat: isothermal}
  t_b2:    {type: pneumatic.Volume, V: 2 cm^3, heat: isothermal, p0: 7.01325 bar}
connections:
  - [valve_a.P, valve_b.P]
  - [valve_a.EA, valve_a.EB, valve_b.EA, valve_b.EB, ex.port]
  - [valve_a.A, fc_a1.a, t_a1.a]
  - [fc_a1.b, cyl_a.A]
  - [valve_a.B, fc_a2.a, t_a2.a]
  - [fc_a2.b, cyl_a.B]
  - [cyl_a.rod, mass_a.flange, fric_a.flange, pos_a.flange]
  - [pos_a.x, a0.x, a1.x]
  - [valve_b.A, fc_b1.a, t_b1.a]
  - [fc_b1.b, cyl_b.A]
  - [valve_b.B, fc_b2.a, t_b2.a]
  - [fc_b2.b, cyl_b.B]
  - [cyl_b.rod, mass_b.flange, fric_b.flange, pos_b.flange]
  - [pos_b.x, b0.x, b1.x]
  - [start.y, latch_a.set]
  - [b0.y, latch_a.reset]
  - [a1.y, latch_b.set]
  - [b1.y, latch_b.reset]
  - [latch_a.q, valve_a.u]
  - [latch_b.q, valve_b.u]
"""

MACHINE = """\
name: machine_{n}
description: bench_machine, {n} stations on one supply line and regulator.
components:
  supply:   {{type: pneumatic.PressureSource, p: 8.01325 bar, T: 293.15 K}}
  reg:      {{type: pneumatic.PressureRegulator, qn: {qn} l/min, p_set: 6 barg,
              dp_band: 0.5 bar}}
  hose:     {{type: pneumatic.Line, length: 5 m, diameter: {d} mm, N: 2, p0: 7.01325 bar}}
  manifold: {{type: pneumatic.Volume, V: 1 L, p0: 7.01325 bar}}
{stations}connections:
  - [supply.port, reg.P]
  - [reg.A, hose.a]
  - [hose.b, manifold.a]
  - [manifold.b, {ports}]
simulation: {{t_end: {t_end} s, output_step: 1 ms, rtol: 1e-6}}
"""
SOLVERS = {                                 # name -> IDAS options (CasADi 3.8 idas plugin)
    "qr": {"linear_solver": "qr"},          # CasADi's default: its sparse QR
    "csparse": {"linear_solver": "csparse"},     # CSparse sparse LU
    "mumps": {"linear_solver": "mumps"},         # MUMPS multifrontal sparse LU
    "gmres": {"newton_scheme": "gmres"},         # iterative, no preconditioner
}
RHO_ANR = 101325.0 / (287.058 * 293.15)     # kg/m^3 of air at 1 atm, 20 degC (ISO 8778)


def write_machine(folder: Path, n: int, t_end: float, stagger: float) -> Path:
    """The station subsystem and the machine of n stations in ``folder``."""
    (folder / "station.yaml").write_text(STATION)
    stations = "".join(f"  st{i}: {{type: subsystem, file: station.yaml, "
                       f"t_start: {0.1 + stagger * i:.6g} s}}\n" for i in range(n))
    ports = ", ".join(f"st{i}.P" for i in range(n))
    path = folder / f"machine_{n}.yaml"
    qn, d = 600 * n, min(50, round(8 * n ** 0.5))       # sized for the machine's demand
    path.write_text(MACHINE.format(n=n, stations=stations, ports=ports, t_end=t_end,
                                   qn=qn, d=d))
    return path


def air_per_cycle(res, station="st0") -> float:
    """ANR litres one station draws over the run (one cycle): the integral of the mass
    flow into its valves' P ports."""
    m = res[f"{station}.valve_a.P.m_flow"] + res[f"{station}.valve_b.P.m_flow"]
    return float(np.trapezoid(m, res.time) / RHO_ANR * 1e3)


def one_size(n: int, t_end: float, stagger: float, solver: str) -> dict:
    """Load, compile and simulate one machine; the numbers (run in a fresh process)."""
    import sepp_net
    with tempfile.TemporaryDirectory() as tmp:
        path = write_machine(Path(tmp), n, t_end, stagger)
        t0 = time.perf_counter()
        net = sepp_net.load(path)
        t1 = time.perf_counter()
        model = sepp_net.compile(net)
        t2 = time.perf_counter()
    model.idas_options = dict(SOLVERS[solver])
    res = model.simulate(t_end=t_end)
    t3 = time.perf_counter()
    x = [res[f"st{i}.cyl_{c}.x"] for i in range(n) for c in "ab"]
    return {"n": n, "solver": solver, "states": model.nx, "algebraic": model.nz,
            "events": len(res.events), "steps": res.meta.get("steps"),
            "load_s": t1 - t0, "compile_s": t2 - t1, "simulate_s": t3 - t2,
            "t_reached": float(res.time[-1]), "air_l": air_per_cycle(res),
            "stroke_max_mm": 1e3 * min(float(v.max()) for v in x),
            "home_mm": 1e3 * max(float(v[-1]) for v in x),
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def _fresh(n, t_end, stagger, solver) -> dict:
    out = subprocess.run([sys.executable, __file__, "--check", str(n), "--t-end", str(t_end),
                          "--stagger", str(stagger), "--solvers", solver],
                         capture_output=True, text=True, cwd=ROOT, timeout=3600)
    if out.returncode:
        return {"n": n, "solver": solver, "error": (out.stderr or out.stdout).strip()[-300:]}
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]  # MUMPS prints too
    return json.loads(lines[-1])


def exponent(rows, key) -> float:
    n = np.array([r["n"] for r in rows], float)
    v = np.array([r[key] for r in rows], float)
    return float(np.polyfit(np.log(n), np.log(v), 1)[0]) if len(rows) > 1 else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1,5,20,50")
    ap.add_argument("--t-end", type=float, default=1.6)
    ap.add_argument("--stagger", type=float, default=0.0)
    ap.add_argument("--solvers", default="qr")
    ap.add_argument("--check", type=int, default=None)
    a = ap.parse_args()
    if a.check is not None:
        print(json.dumps(one_size(a.check, a.t_end, a.stagger, a.solvers.split(",")[0])))
        return
    header(f"bench_machine: N stations of an A+ B+ B- A- sequence, {a.t_end:g} s, "
           f"stagger {a.stagger:g} s")
    for solver in a.solvers.split(","):
        rows = [_fresh(int(n), a.t_end, a.stagger, solver) for n in a.sizes.split(",")]
        bad = [r for r in rows if "error" in r]
        for r in bad:
            print(f"N = {r['n']} ({solver}) failed: {r['error']}")
        rows = [r for r in rows if "error" not in r]
        table([[r["n"], 2 * r["n"], r["states"], r["algebraic"], r["events"], r["steps"],
                f"{r['load_s']:.2f}", f"{r['compile_s']:.2f}", f"{r['simulate_s']:.2f}",
                f"{r['t_reached']:g}", f"{r['air_l']:.3f}", f"{r['peak_rss_mb']:.0f}"]
               for r in rows],
              ["N", "actuators", "states", "algebraic", "events", "steps", "load [s]",
               "compile [s]", "simulate [s]", "t reached [s]", "air/cycle [l ANR]",
               "peak RSS [MB]"])
        print()
        table([["simulate", f"{exponent(rows, 'simulate_s'):.2f}", "<= 1.3"],
               ["compile", f"{exponent(rows, 'compile_s'):.2f}", ""],
               ["steps", f"{exponent(rows, 'steps'):.2f}", ""],
               ["events", f"{exponent(rows, 'events'):.2f}", ""]],
              ["quantity", f"exponent k ({solver})", "target"])
        print()


if __name__ == "__main__":
    sys.exit(main())
