# expect:
#   node_volumes: 1            # valve.A - check.a
#   final: {tank.p: [6.9e5, 7.02e5]}   # the check valve holds the charge after the valve vents
name: check_valve_holds
description: >
  A 3/2 valve charges a tank through a check valve, then vents (t = 1 s): the check
  valve closes and the tank keeps its pressure.
components:
  supply: {type: pneumatic.PressureSource, p: 7.01325 bar}
  ex:     {type: pneumatic.Atmosphere}
  coil:   {type: signal.Trapezoid, amplitude: 0.5, offset: 0.5, width: 0.9 s, period: 10 s,
           t_start: 0.1 s}
  valve:  {type: pneumatic.Valve32, qn: 100 l/min, qn_ex: 100 l/min}
  check:  {type: pneumatic.CheckValve, qn: 100 l/min, p_crack: 0.05 bar}
  tank:   {type: pneumatic.Volume, V: 0.1 L, heat: isothermal}
connections:
  - [supply.port, valve.P]
  - [valve.A, check.a]
  - [check.b, tank.a]
  - [valve.R, ex.port]
  - [coil.y, valve.u]
simulation: {t_end: 2 s, output_step: 1 ms}
