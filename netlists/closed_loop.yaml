name: closed_loop
description: >
  SEPP closed position loop, thesis section 5.4, scenario S2 (docs/thesis_reproduction.md):
  asymmetric cylinder D100/d50, stroke 0.4 m, 25 kg, 75 N*s/m, 2000 N load opposing extension
  plus a 1000 N/m spring; 4/3 closed-centre proportional valve 7 mm^2, Cd 0.72, 80 Hz;
  7 barA supply; 25 V/m transducer; P controller saturated at +-10 V.
parameters:
  kp: 5            # controller gain [V/V]
  u_ref: 10 V      # reference step height (10 V = full stroke, 0.4 m)
  t_step: 0 s      # time of the reference step
components:
  supply:    {type: pneumatic.PressureSource, p: 7 bar, T: 293.15 K}
  exhaust:   {type: pneumatic.Atmosphere}
  valve:     {type: pneumatic.ProportionalValve43, area: 7 mm^2, cd: 0.72, f_n: 80 Hz, zeta: 0.8, u_max: 10 V}
  cylinder:  {type: pneumatic.Cylinder, kind: asymmetric, bore: 100 mm, rod_diameter: 50 mm,
              stroke: 0.4 m, V0_A: 50 cm^3, V0_B: 50 cm^3, h: 50 W/(m^2*K), b_visc: 75 N*s/m}
  mass:      {type: mechanical.Mass, m: 25 kg, x0: 0 m}
  spring:    {type: mechanical.Spring, k: 1000 N/m}
  ground:    {type: mechanical.Fixed}
  load:      {type: mechanical.Force, F: -2000 N}
  sensor:    {type: mechanical.PositionSensor}
  transducer: {type: signal.Gain, k: 25 V/m}
  ref:       {type: signal.Step, height: $u_ref, t_step: $t_step}
  error:     {type: signal.Sum, k1: 1, k2: -1}
  ctrl:      {type: signal.PID, kp: $kp, ki: 0, kd: 0, y_min: -10 V, y_max: 10 V}
connections:
  - [supply.port, valve.P]
  - [exhaust.port, valve.T]
  - [valve.A, cylinder.A]
  - [valve.B, cylinder.B]
  - [cylinder.rod, mass.flange, spring.a, load.flange, sensor.flange]
  - [spring.b, ground.flange]
  - [sensor.x, transducer.u]
  - [ref.y, error.u1]
  - [transducer.y, error.u2]
  - [error.y, ctrl.u]
  - [ctrl.y, valve.u]
outputs:
  x: cylinder.x
  v: mass.v
  pA: cylinder.A.p
  pB: cylinder.B.p
  u: ctrl.y
  ref: ref.y
  x_V: transducer.y      # the measured position as the controller reads it (25 V/m)
plot:                  # simulate --plot: reference and measured position in V on one axis
  - [ref, x_V]
  - [pA, pB]
  - [u]
simulation: {t_end: 10 s, output_step: 1 ms, rtol: 1e-6}
