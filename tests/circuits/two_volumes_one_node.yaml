# expect:
#   merges: 1                  # b merges into a: one 0.3 L volume
#   same_as: {set: {a.V: 0.3 L}, without: b, compare: [a.p]}
#   final: {a.p: [6.9e5, 7.02e5]}
name: two_volumes_one_node
description: Two Volumes joined port to port, charged through an orifice.
components:
  supply: {type: pneumatic.PressureSource, p: 7.01325 bar}
  orifice: {type: pneumatic.Orifice, area: 2 mm^2}
  a:      {type: pneumatic.Volume, V: 0.1 L}
  b:      {type: pneumatic.Volume, V: 0.2 L}
connections:
  - [supply.port, orifice.a]
  - [orifice.b, a.a]
  - [a.b, b.a]
simulation: {t_end: 3 s, output_step: 1 ms}
