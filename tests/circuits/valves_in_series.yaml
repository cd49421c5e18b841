# expect:
#   node_volumes: 1            # v1.A-v2.P: two 2/2 valves in series, no volume between
#   final: {tank.p: [7.0e5, 7.02e5]}   # the tank charges to the supply pressure
#   mass_closure: 1.0e-3
name: valves_in_series
description: Two 2/2 valves in series charge a tank, nothing between them.
components:
  supply: {type: pneumatic.PressureSource, p: 7.01325 bar}
  cmd:    {type: signal.Step, height: 1, t_step: 0.1 s}
  v1:     {type: pneumatic.Valve22, qn: 100 l/min}
  v2:     {type: pneumatic.Valve22, qn: 100 l/min}
  tank:   {type: pneumatic.Volume, V: 0.1 L, heat: isothermal}
connections:
  - [supply.port, v1.P]
  - [v1.A, v2.P]
  - [v2.A, tank.a]
  - [cmd.y, v1.u, v2.u]
simulation: {t_end: 1.5 s, output_step: 1 ms}
