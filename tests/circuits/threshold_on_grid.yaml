# expect:
#   final: {sw.y: [1, 1], latch.q: [1, 1]}
#   max: {cyl.x: [0.0495, 0.0502]}
name: threshold_on_grid
description: >
  A limit switch at 25.000 mm on a rod that a 1 ms output grid samples: the threshold
  lies on the output grid's values range, the latch it sets must end set.
components:
  supply: {type: pneumatic.PressureSource, p: 6.01325 bar}
  ex:     {type: pneumatic.Atmosphere}
  coil:   {type: signal.Step, height: 1, t_step: 0.1 s}
  valve:  {type: pneumatic.Valve32, qn: 60 l/min, qn_ex: 60 l/min}
  cyl:    {type: pneumatic.SingleActingCylinder, bore: 25 mm, stroke: 50 mm}
  mass:   {type: mechanical.Mass, m: 0.2 kg}
  pos:    {type: mechanical.PositionSensor}
  sw:     {type: signal.LimitSwitch, x_switch: 25 mm}
  latch:  {type: signal.Latch}
connections:
  - [supply.port, valve.P]
  - [valve.A, cyl.A]
  - [valve.R, ex.port]
  - [coil.y, valve.u]
  - [cyl.rod, mass.flange, pos.flange]
  - [pos.x, sw.x]
  - [sw.y, latch.set]
simulation: {t_end: 0.6 s, output_step: 1 ms}
