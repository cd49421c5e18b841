# expect:
#   node_volumes: 1            # hose.b - orifice.a
#   final: {tank.p: [6.9e5, 7.02e5]}
#   min: {tank.p: [101000, 101400]}
name: hose_into_orifice
description: A 3 m hose whose end b goes into an orifice, then a tank.
components:
  supply: {type: pneumatic.PressureSource, p: 7.01325 bar}
  cmd:    {type: signal.Step, height: 1, t_step: 0.05 s}
  valve:  {type: pneumatic.Valve22, qn: 200 l/min}
  hose:   {type: pneumatic.Line, length: 3 m, diameter: 6 mm, N: 4}
  orifice: {type: pneumatic.Orifice, area: 3 mm^2}
  tank:   {type: pneumatic.Volume, V: 0.5 L}
connections:
  - [supply.port, valve.P]
  - [valve.A, hose.a]
  - [hose.b, orifice.a]
  - [orifice.b, tank.a]
  - [cmd.y, valve.u]
simulation: {t_end: 3 s, output_step: 1 ms}
