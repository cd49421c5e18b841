name: tour                             # optional; default: the file name
description: every key of the format in one netlist that runs
imports: [leaky_parts.py]              # optional: Python files with custom components
parameters:                            # optional netlist-level parameters
  kp: {value: 5, min: 0, doc: "position-loop gain [V/V]"}   # the mapping form
  u_ref: 1.25 V
  p_s: {value: 7 bar, min: 1 bar, max: 10 bar}
  half: $u_ref / 2                     # expressions of other netlist parameters
components:
  supply: {type: pneumatic.PressureSource, p: $p_s, T: 293.15 K}
  vent:   {type: pneumatic.Atmosphere}
  leak:   {type: custom.LaminarLeak, K: 1e-10 kg/(s*Pa)}       # from leaky_parts.py
  cmd:    {type: signal.Constant, k: $half}
  axis:   {type: subsystem, file: ../../netlists/axis.yaml, kp: $kp, u_ref: $u_ref}
connections:
  - [supply.port, leak.a]              # two or more ports: one node
  - [leak.b, vent.port]
  - [cmd.y, axis.ref]
outputs:                               # short, stable names, recorded first
  x: axis.x
  pA: axis.cylinder.A.p
plot: [[x], [pA]]                      # optional: the panels of simulate --plot
record: [axis.valve.s, leak.m_flow]    # optional: what the CSV holds after the outputs
inputs: {u_ext: cmd.k}                 # optional: FMU inputs (docs/fmu.md)
simulation: {t_end: 1 s, output_step: 1 ms, rtol: 1e-6, atol: 1e-6, max_step: 0}
ports: {rod: axis.rod}                 # only used when this file is a subsystem
