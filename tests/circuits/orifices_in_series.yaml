# expect:
#   node_volumes: 1
#   final: {tank.p: [7.0e5, 7.02e5]}
#   min: {tank.p: [101000, 101400]}
#   mass_closure: 1.0e-3
name: orifices_in_series
description: A tank charged through two orifices in series (a volume-less junction).
components:
  supply: {type: pneumatic.PressureSource, p: 7.01325 bar}
  o1:     {type: pneumatic.Orifice, area: 2 mm^2}
  o2:     {type: pneumatic.Orifice, area: 1 mm^2}
  tank:   {type: pneumatic.Volume, V: 0.2 L, heat: isothermal}
connections:
  - [supply.port, o1.a]
  - [o1.b, o2.a]
  - [o2.b, tank.a]
simulation: {t_end: 3 s, output_step: 1 ms}
