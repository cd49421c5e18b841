name: closed_loop_triangle
description: >
  SEPP closed position loop of thesis section 5.4 (scenario S2, docs/thesis_reproduction.md)
  driven by a triangular reference for the static (hysteresis) characteristic, thesis Fig. 5.4:
  0.05 Hz, amplitude 0.1 V, 1 V or 10 V (set ref_amp). The reference rises from ref_base to
  ref_base + ref_amp and back once per period, starting at ref_base (0 V = the rest position at
  the cap end), so it joins the initial state without a jump. Plot x against ref for the
  characteristic. Hardware as netlists/closed_loop.yaml.
parameters:
  kp: 5              # controller gain [V/V]
  ref_amp: 10 V      # peak-to-peak swing of the triangle (thesis: 0.1, 1 or 10 V)
  ref_base: 0 V      # lowest value of the triangle
  ref_freq: 0.05 Hz  # frequency (thesis: 0.05 Hz)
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
  # starting 3/4 period early puts t = 0 at the trough, rising
  ref:       {type: signal.Triangle, offset: $ref_base + $ref_amp / 2, amplitude: $ref_amp / 2,
              freq: $ref_freq, t_start: -0.75 / $ref_freq}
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
plot:                  # simulate --plot: reference and measured position in V on one axis
  - [ref, x_V]
  - [pA, pB]
  - [u]
simulation: {t_end: 40 s, output_step: 10 ms, rtol: 1e-6}
