# expect:
#   node_volumes: 1            # the sensor draws no flow: the node is still only restrictions
#   final: {gauge.p: [7.0e5, 7.02e5], tank.p: [7.0e5, 7.02e5]}
name: pressure_sensor_at_valve
description: A pressure sensor on the node between a 2/2 valve and an orifice.
components:
  supply: {type: pneumatic.PressureSource, p: 7.01325 bar}
  cmd:    {type: signal.Step, height: 1, t_step: 0.1 s}
  valve:  {type: pneumatic.Valve22, qn: 100 l/min}
  gauge:  {type: pneumatic.PressureSensor}
  orifice: {type: pneumatic.Orifice, area: 1 mm^2}
  tank:   {type: pneumatic.Volume, V: 0.1 L, heat: isothermal}
connections:
  - [supply.port, valve.P]
  - [valve.A, gauge.a, orifice.a]
  - [orifice.b, tank.a]
  - [cmd.y, valve.u]
simulation: {t_end: 1.5 s, output_step: 1 ms}
