name: closed_loop_sine
description: >
  SEPP closed position loop of thesis section 5.4 (scenario S2, docs/thesis_reproduction.md)
  following a sinusoidal reference: the dynamic characteristic and Bode plot (thesis Fig. 5.6a,
  Fig. 5.8; the Fig. 5.8 caption's "50 Hz" is a typo for 0.05 Hz, docs/thesis_reproduction.md).
  The reference is ref_offset + ref_amp sin(2 pi ref_freq t - pi/2), so it starts at
  ref_offset - ref_amp (0 V = the cylinder's rest position at the cap end) without a jump.
  Hardware as netlists/closed_loop.yaml.
parameters:
  kp: 5              # controller gain [V/V]
  ref_offset: 5 V    # mean of the reference (5 V = 0.2 m, mid-stroke; offset unstated in the thesis)
  ref_amp: 5 V       # amplitude of the reference (thesis: "10 V", read as 5 V +- 5 V, docs/thesis_reproduction.md S2)
  ref_freq: 0.05 Hz  # frequency of the reference (thesis: 0.05 Hz)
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
  ref:       {type: signal.Sine, offset: $ref_offset, amplitude: $ref_amp, freq: $ref_freq,
              phase: -1.5707963267948966}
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
  x_V: transducer.y
  F_rod: cylinder.F_pressure
plot:                  # simulate --plot: reference and measured position in V on one axis
  - [ref, x_V]
  - [pA, pB]
  - [u]
simulation: {t_end: 40 s, output_step: 10 ms, rtol: 1e-6}
