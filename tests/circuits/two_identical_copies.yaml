# expect:
#   node_volumes: 2            # one per copy: valve_i.A - fc_i.a
#   equal: [[cyl_1.x, cyl_2.x], [cyl_1.p, cyl_2.p]]
#   max: {cyl_1.x: [0.0495, 0.0502]}
name: two_identical_copies
description: >
  One circuit copied twice into one netlist: a single-acting cylinder behind a flow
  control on a 3/2 valve (valve A straight into the flow control). The copies must move
  identically.
components:
  supply:  {type: pneumatic.PressureSource, p: 6.01325 bar}
  exhaust: {type: pneumatic.Atmosphere}
  coil:    {type: signal.Trapezoid, amplitude: 0.5, offset: 0.5, width: 0.6 s, period: 10 s,
            t_start: 0.1 s}
  valve_1: {type: pneumatic.Valve32, qn: 60 l/min, qn_ex: 60 l/min}
  fc_1:    {type: pneumatic.FlowControl, qn: 20 l/min}
  cyl_1:   {type: pneumatic.SingleActingCylinder, bore: 25 mm, stroke: 50 mm}
  mass_1:  {type: mechanical.Mass, m: 0.3 kg}
  valve_2: {type: pneumatic.Valve32, qn: 60 l/min, qn_ex: 60 l/min}
  fc_2:    {type: pneumatic.FlowControl, qn: 20 l/min}
  cyl_2:   {type: pneumatic.SingleActingCylinder, bore: 25 mm, stroke: 50 mm}
  mass_2:  {type: mechanical.Mass, m: 0.3 kg}
connections:
  - [supply.port, valve_1.P, valve_2.P]
  - [valve_1.R, valve_2.R, exhaust.port]
  - [coil.y, valve_1.u, valve_2.u]
  - [valve_1.A, fc_1.a]
  - [fc_1.b, cyl_1.A]
  - [cyl_1.rod, mass_1.flange]
  - [valve_2.A, fc_2.a]
  - [fc_2.b, cyl_2.A]
  - [cyl_2.rod, mass_2.flange]
simulation: {t_end: 1.5 s, output_step: 1 ms}
