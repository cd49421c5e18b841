name: hose_cylinder
description: >
  Textbook circuit: a 3/2 solenoid valve driving a single-acting cylinder through a 5 m
  hose (6 mm bore, 20 lumped cells with wave dynamics and Darcy friction). The pressure front
  leaves the valve when the coil is energised and reaches the cylinder L/c = 5 m / 343 m/s
  = 14.6 ms later; the cylinder then extends against its spring. Valve qn 300 l/min,
  2 ms switching time constant; cylinder D 40 mm, stroke 100 mm, spring 60 N + 600 N/m,
  1 kg, 5 N Coulomb friction; 6 bar gauge supply. tests/test_circuits_textbook.py checks
  the delay within 5 % (docs/circuits.md).
parameters:
  length: 5 m        # hose length
  t_on: 10 ms        # coil energised
components:
  supply:  {type: pneumatic.PressureSource, p: 7.01325 bar, T: 293.15 K}
  exhaust: {type: pneumatic.Atmosphere}
  coil:    {type: signal.Step, height: 1, t_step: $t_on}
  valve:   {type: pneumatic.Valve32, qn: 300 l/min, b_cr: 0.3, tau: 2 ms}
  hose:    {type: pneumatic.Line, length: $length, diameter: 6 mm, N: 20}
  cyl:     {type: pneumatic.SingleActingCylinder, kind: push, bore: 40 mm, stroke: 100 mm,
            V0: 10 cm^3, k_spring: 600 N/m, F_spring0: 60 N}
  mass:    {type: mechanical.Mass, m: 1 kg}
  friction: {type: mechanical.Friction, f_coulomb: 5 N, v_eps: 1 mm/s}
connections:
  - [supply.port, valve.P]
  - [valve.A, hose.a]
  - [hose.b, cyl.A]
  - [valve.R, exhaust.port]
  - [coil.y, valve.u]
  - [cyl.rod, mass.flange, friction.flange]
outputs:
  p_valve: hose.p1
  p_cyl: cyl.A.p
  x: cyl.x
  m_flow_valve: valve.m_flow_A
  m_flow_cyl: hose.m_flow_b
simulation: {t_end: 0.4 s, output_step: 0.1 ms, rtol: 1e-6}
