# expect:
#   node_volumes: 0
#   max: {cyl.x: [0.0995, 0.1003]}
#   final: {cyl.x: [-0.0002, 0.001]}
name: cylinder_at_stop_switches
description: >
  A double-acting cylinder on a 5/2 valve that rests at its end stop, fully pressurised,
  when the valve switches back (t = 0.6 s): it must leave the stop and return.
components:
  supply: {type: pneumatic.PressureSource, p: 7.01325 bar}
  ex:     {type: pneumatic.Atmosphere}
  coil:   {type: signal.Trapezoid, amplitude: 0.5, offset: 0.5, width: 0.5 s, period: 10 s,
           t_start: 0.1 s}
  valve:  {type: pneumatic.Valve52, qn: 300 l/min}
  cyl:    {type: pneumatic.Cylinder, bore: 32 mm, rod_diameter: 12 mm, stroke: 100 mm,
           V0_A: 5 cm^3, V0_B: 5 cm^3}
  mass:   {type: mechanical.Mass, m: 1 kg}
connections:
  - [supply.port, valve.P]
  - [valve.A, cyl.A]
  - [valve.B, cyl.B]
  - [valve.EA, valve.EB, ex.port]
  - [coil.y, valve.u]
  - [cyl.rod, mass.flange]
simulation: {t_end: 1.5 s, output_step: 1 ms}
