# expect:
#   runs: true
#   merges: 1                  # tank merges into cyl.A
#   same_as: {set: {cyl.V0: 60 cm^3}, without: tank, compare: [cyl.x, cyl.A.p]}
name: volume_at_cylinder_port
description: >
  A newcomer models the hose volume at the cylinder as a pneumatic.Volume connected at the
  cylinder's port: two storages in one node. They merge into one well-mixed volume (the
  Volume's 50 cm³ added to the chamber's 10 cm³ dead volume), so the run equals the same
  circuit without the Volume and V0 = 60 cm³.
components:
  supply:  {type: pneumatic.PressureSource, p: 7.01325 bar}
  exhaust: {type: pneumatic.Atmosphere}
  coil:    {type: signal.Step, height: 1, t_step: 0.05 s}
  valve:   {type: pneumatic.Valve32, qn: 60 l/min, qn_ex: 60 l/min}
  tank:    {type: pneumatic.Volume, V: 50 cm^3}
  cyl:     {type: pneumatic.SingleActingCylinder, bore: 32 mm, stroke: 50 mm, V0: 10 cm^3}
  mass:    {type: mechanical.Mass, m: 0.5 kg}
connections:
  - [supply.port, valve.P]
  - [valve.A, cyl.A, tank.a]
  - [valve.R, exhaust.port]
  - [coil.y, valve.u]
  - [cyl.rod, mass.flange]
outputs: {p_tank: tank.p}
simulation: {t_end: 0.5 s, output_step: 1 ms}
