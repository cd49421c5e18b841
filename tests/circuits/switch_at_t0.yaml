# expect:
#   node_volumes: 1            # valve.A - qe.P
#   max: {cyl.x: [0.0495, 0.0502]}
#   min: {cyl.x: [-0.0001, 0.0001]}
name: switch_at_t0
description: >
  The coil is on from t = 0 (a Step at t_step: 0), the valve feeds a quick exhaust: the
  run starts with the valve switching and the node filling.
components:
  supply: {type: pneumatic.PressureSource, p: 6.01325 bar}
  ex:     {type: pneumatic.Atmosphere}
  coil:   {type: signal.Step, height: 1, t_step: 0 s}
  valve:  {type: pneumatic.Valve32, qn: 100 l/min, qn_ex: 100 l/min}
  qe:     {type: pneumatic.QuickExhaust, qn: 200 l/min}
  cyl:    {type: pneumatic.SingleActingCylinder, bore: 25 mm, stroke: 50 mm}
  mass:   {type: mechanical.Mass, m: 0.2 kg}
connections:
  - [supply.port, valve.P]
  - [valve.A, qe.P]
  - [qe.A, cyl.A]
  - [valve.R, qe.R, ex.port]
  - [coil.y, valve.u]
  - [cyl.rod, mass.flange]
simulation: {t_end: 0.5 s, output_step: 1 ms}
