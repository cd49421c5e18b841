# expect:
# runs: true
# node_volumes: 1            # the valve_1.A - qe_1.P node gets a port volume
# final: {cyl_1.x: [-0.0001, 0.002], cyl_2.x: [-0.0001, 0.002]}   # both back at rest after the cycle
# max: {cyl_1.x: [0.098, 0.1005], cyl_2.x: [0.098, 0.1005]}  # both reach the full stroke
name: two_quick_exhaust_copies
description: >
  Two copies of one circuit in one netlist, as a newcomer builds them: a single-acting
  cylinder on a 3/2 valve with a quick exhaust valve between them (no volume at the node
  between the valve's A port and the quick exhaust's P port), and the same cylinder on a
  3/2 valve without a quick exhaust. Before the node rule: IDA_TOO_MUCH_WORK at t = 1.6 s.
components:
  supply:  {type: pneumatic.PressureSource, p: 7.01325 bar, T: 293.15 K}
  exhaust: {type: pneumatic.Atmosphere}
  coil:    {type: signal.Trapezoid, amplitude: 0.5, offset: 0.5, width: 1.5 s, period: 100 s,
            t_start: 0.1 s}
  valve_1: {type: pneumatic.Valve32, qn: 30 l/min, qn_ex: 60 l/min, tau: 5 ms}
  qe_1:    {type: pneumatic.QuickExhaust, qn: 300 l/min}
  cyl_1:   {type: pneumatic.SingleActingCylinder, bore: 40 mm, stroke: 100 mm, V0: 10 cm^3,
            k_spring: 600 N/m, F_spring0: 60 N}
  mass_1:  {type: mechanical.Mass, m: 1 kg}
  valve_2: {type: pneumatic.Valve32, qn: 30 l/min, qn_ex: 60 l/min, tau: 5 ms}
  cyl_2:   {type: pneumatic.SingleActingCylinder, bore: 40 mm, stroke: 100 mm, V0: 10 cm^3,
            k_spring: 600 N/m, F_spring0: 60 N}
  mass_2:  {type: mechanical.Mass, m: 1 kg}
connections:
  - [supply.port, valve_1.P, valve_2.P]
  - [valve_1.A, qe_1.P]
  - [qe_1.A, cyl_1.A]
  - [valve_1.R, qe_1.R, exhaust.port, valve_2.R]
  - [coil.y, valve_1.u, valve_2.u]
  - [cyl_1.rod, mass_1.flange]
  - [valve_2.A, cyl_2.A]
  - [cyl_2.rod, mass_2.flange]
simulation: {t_end: 3 s, output_step: 1 ms}
