name: cylinder_asymmetric
description: >
  SEPP with an asymmetric (single-rod) cylinder, thesis section 5.5, Fig. 5.9b / 5.12, Table 5.3;
  scenario S3 of docs/thesis_reproduction.md. D 80 mm, d 25 mm (A = 5026.55 mm^2 cap side,
  4535.67 mm^2 rod side), stroke 0.4 m, 30 kg, 100 N*s/m viscous friction, 5000 N/m spring (zero at the start
  position); 4/3 closed-centre valve 7 mm^2, Cd 0.72, 70 Hz, zeta 0.8; 7 barA; 25 V/m;
  P controller Kp = 1 saturated at +-10 V. The thesis's sign inverter (block 8, a port-orientation
  convention, docs/physics.md §Valves) is not needed here: u > 0 opens P->A and extends the rod.
  The piston starts at the end of stroke (cap end, x = 0); x is measured from there (1 V = 40 mm).
  Proposed (unstated): h = 50 W/(m^2 K), dead volumes 50 cm^3, chambers at 1 atm initially.
parameters:
  kp: 1              # controller gain [V/V] (thesis: 1)
  u_ref: 1 V         # reference step height (thesis: 1 V = 40 mm)
  t_step: 0 s        # time of the reference step
  x_start: 0 m       # start position of the piston from the cap end (end of stroke)
components:
  supply:    {type: pneumatic.PressureSource, p: 7 bar, T: 293.15 K}
  exhaust:   {type: pneumatic.Atmosphere}
  valve:     {type: pneumatic.ProportionalValve43, area: 7 mm^2, cd: 0.72, f_n: 70 Hz, zeta: 0.8, u_max: 10 V}
  cylinder:  {type: pneumatic.Cylinder, kind: asymmetric, bore: 80 mm, rod_diameter: 25 mm,
              stroke: 0.4 m, V0_A: 50 cm^3, V0_B: 50 cm^3, h: 50 W/(m^2*K), b_visc: 100 N*s/m}
  mass:      {type: mechanical.Mass, m: 30 kg, x0: $x_start}
  spring:    {type: mechanical.Spring, k: 5000 N/m}
  ground:    {type: mechanical.Fixed, x0: $x_start}      # spring relaxed at the start position
  sensor:    {type: mechanical.PositionSensor, offset: $x_start}
  transducer: {type: signal.Gain, k: 25 V/m}
  ref:       {type: signal.Step, height: $u_ref, t_step: $t_step}
  error:     {type: signal.Sum, k1: 1, k2: -1}
  ctrl:      {type: signal.PID, kp: $kp, ki: 0, kd: 0, y_min: -10 V, y_max: 10 V}
connections:
  - [supply.port, valve.P]
  - [exhaust.port, valve.T]
  - [valve.A, cylinder.A]
  - [valve.B, cylinder.B]
  - [cylinder.rod, mass.flange, spring.a, sensor.flange]
  - [spring.b, ground.flange]
  - [sensor.x, transducer.u]
  - [ref.y, error.u1]
  - [transducer.y, error.u2]
  - [error.y, ctrl.u]
  - [ctrl.y, valve.u]
outputs:
  x: sensor.x
  v: mass.v
  pA: cylinder.A.p
  pB: cylinder.B.p
  u: ctrl.y
  ref: ref.y
  x_V: transducer.y
simulation: {t_end: 8 s, output_step: 1 ms, rtol: 1e-6}
