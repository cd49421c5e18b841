# expect:
# runs: true
# node_volumes: 1            # hose.b - qe.P
# max: {cyl.x: [0.098, 0.1005]}
# final: {cyl.x: [-0.0001, 0.002]}
name: hose_into_quick_exhaust
description: >
  A 5 m hose from a 3/2 valve whose far end b ends on a quick exhaust valve (a
  restriction, not a storage) at the cylinder. Before the node rule: IDA_CONV_FAIL at
  t = 1 s, nothing written.
components:
  supply:  {type: pneumatic.PressureSource, p: 7.01325 bar}
  exhaust: {type: pneumatic.Atmosphere}
  coil:    {type: signal.Trapezoid, amplitude: 0.5, offset: 0.5, width: 1 s, period: 100 s,
            t_start: 0.1 s}
  valve:   {type: pneumatic.Valve32, qn: 100 l/min, qn_ex: 100 l/min}
  hose:    {type: pneumatic.Line, length: 5 m, diameter: 4 mm, N: 5}
  qe:      {type: pneumatic.QuickExhaust, qn: 300 l/min}
  cyl:     {type: pneumatic.SingleActingCylinder, bore: 40 mm, stroke: 100 mm, V0: 10 cm^3,
            k_spring: 600 N/m, F_spring0: 60 N}
  mass:    {type: mechanical.Mass, m: 1 kg}
connections:
  - [supply.port, valve.P]
  - [valve.A, hose.a]
  - [hose.b, qe.P]
  - [qe.A, cyl.A]
  - [valve.R, qe.R, exhaust.port]
  - [coil.y, valve.u]
  - [cyl.rod, mass.flange]
simulation: {t_end: 2.5 s, output_step: 1 ms}
