# expect:
#   node_volumes: 2            # v.A - valve.A and valve.R - orifice.a
#   final: {tank.p: [101325, 103000]}
#   mass_closure: 1.0e-3
name: valve_vents_through_orifice
description: >
  A charged tank vents through a 2/2 valve, a 3/2 valve and an orifice to atmosphere
  (the 3/2 valve at rest vents A to R; two restriction-only nodes on the way): it empties to ambient.
components:
  tank:   {type: pneumatic.Volume, V: 0.2 L, p0: 7 bar, heat: isothermal}
  cmd:    {type: signal.Step, height: 1, t_step: 0.1 s}
  v:      {type: pneumatic.Valve22, qn: 100 l/min}
  valve:  {type: pneumatic.Valve32, qn: 100 l/min, qn_ex: 100 l/min}
  orifice: {type: pneumatic.Orifice, area: 4 mm^2}
  air:    {type: pneumatic.Atmosphere}
  plug:   {type: pneumatic.Volume, V: 1 cm^3}
connections:
  - [tank.a, v.P]
  - [v.A, valve.A]
  - [valve.P, plug.a]
  - [valve.R, orifice.a]
  - [orifice.b, air.port]
  - [cmd.y, v.u]
simulation: {t_end: 2 s, output_step: 1 ms}
