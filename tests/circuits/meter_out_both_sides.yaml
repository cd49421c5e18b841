# expect:
#   node_volumes: 2            # valve.A - fc_a.a and valve.B - fc_b.a
#   max: {cyl.x: [0.0995, 0.1003]}
#   final: {cyl.x: [-0.0002, 0.001]}
name: meter_out_both_sides
description: >
  A double-acting cylinder on a 5/2 valve with a meter-out flow control at each chamber,
  the valve's working ports straight into the flow controls.
components:
  supply: {type: pneumatic.PressureSource, p: 6.01325 bar}
  ex:     {type: pneumatic.Atmosphere}
  coil:   {type: signal.Trapezoid, amplitude: 0.5, offset: 0.5, width: 1 s, period: 10 s,
           t_start: 0.1 s}
  valve:  {type: pneumatic.Valve52, qn: 300 l/min}
  fc_a:   {type: pneumatic.FlowControl, qn: 40 l/min}
  fc_b:   {type: pneumatic.FlowControl, qn: 40 l/min}
  cyl:    {type: pneumatic.Cylinder, bore: 32 mm, rod_diameter: 12 mm, stroke: 100 mm,
           V0_A: 5 cm^3, V0_B: 5 cm^3}
  mass:   {type: mechanical.Mass, m: 1 kg}
connections:
  - [supply.port, valve.P]
  - [valve.A, fc_a.a]
  - [fc_a.b, cyl.A]
  - [valve.B, fc_b.a]
  - [fc_b.b, cyl.B]
  - [valve.EA, valve.EB, ex.port]
  - [coil.y, valve.u]
  - [cyl.rod, mass.flange]
simulation: {t_end: 2.5 s, output_step: 1 ms}
