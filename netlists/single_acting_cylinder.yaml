name: single_acting_cylinder
description: >
  Textbook circuit: a single-acting cylinder with spring return on a 3/2 solenoid valve
  (normally closed). The coil is energised at t_on for t_hold: the valve connects P -> A and
  the rod extends against the return spring; de-energised, the valve vents A -> R and the
  spring returns the rod. D 40 mm, stroke 100 mm, spring preload 60 N and rate 600 N/m,
  1 kg moving mass, 5 N Coulomb friction; valve qn 30 l/min for 1 -> 2 and 60 l/min for
  2 -> 3 (b = 0.3), 5 ms switching time constant; 6 bar gauge supply. The extend and return times are checked against a
  quasi-static hand computation by tests/test_circuits_textbook.py (docs/circuits.md).
parameters:
  h: 50 W/(m^2*K)    # chamber wall heat transfer (0: adiabatic, as in the hand computation)
  qn: 30 l/min       # standard nominal flow of the 3/2 valve, 1 -> 2
  qn_ex: 60 l/min    # and 2 -> 3 (exhaust)
  t_on: 0.1 s        # coil energised
  t_hold: 1.5 s      # coil on for this long
components:
  supply:  {type: pneumatic.PressureSource, p: 7.01325 bar, T: 293.15 K}
  exhaust: {type: pneumatic.Atmosphere}
  coil:    {type: signal.Trapezoid, amplitude: 0.5, offset: 0.5, width: $t_hold, period: 100 s,
            t_start: $t_on}
  valve:   {type: pneumatic.Valve32, qn: $qn, qn_ex: $qn_ex, b_cr: 0.3, tau: 5 ms}
  cyl:     {type: pneumatic.SingleActingCylinder, kind: push, bore: 40 mm, stroke: 100 mm,
            V0: 10 cm^3, k_spring: 600 N/m, F_spring0: 60 N, h: $h}
  mass:    {type: mechanical.Mass, m: 1 kg}
  friction: {type: mechanical.Friction, f_coulomb: 5 N, v_eps: 1 mm/s}
connections:
  - [supply.port, valve.P]
  - [valve.A, cyl.A]
  - [valve.R, exhaust.port]
  - [coil.y, valve.u]
  - [cyl.rod, mass.flange, friction.flange]
outputs:
  x: cyl.x
  v: mass.v
  p: cyl.A.p
  T: cyl.A.T
  spool: valve.x
  coil: coil.y
simulation: {t_end: 4 s, output_step: 1 ms, rtol: 1e-6}
