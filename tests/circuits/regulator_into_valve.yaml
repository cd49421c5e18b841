# expect:
#   node_volumes: 1            # reg.A - valve.P: the regulator feeds the valve directly
#   final: {cyl.p: [4.9e5, 5.15e5]}    # the chamber settles near the 4 bar gauge set point
#   max: {cyl.x: [0.0495, 0.0502]}
name: regulator_into_valve
description: A pressure regulator (4 bar gauge) straight into a 3/2 valve and a cylinder.
components:
  supply: {type: pneumatic.PressureSource, p: 7.01325 bar}
  ex:     {type: pneumatic.Atmosphere}
  reg:    {type: pneumatic.PressureRegulator, p_set: 4 barg, qn: 200 l/min}
  coil:   {type: signal.Step, height: 1, t_step: 0.1 s}
  valve:  {type: pneumatic.Valve32, qn: 100 l/min, qn_ex: 100 l/min}
  cyl:    {type: pneumatic.SingleActingCylinder, bore: 25 mm, stroke: 50 mm}
  mass:   {type: mechanical.Mass, m: 0.2 kg}
connections:
  - [supply.port, reg.P]
  - [reg.A, valve.P]
  - [reg.R, valve.R, ex.port]
  - [coil.y, valve.u]
  - [valve.A, cyl.A]
  - [cyl.rod, mass.flange]
simulation: {t_end: 1.5 s, output_step: 1 ms}
