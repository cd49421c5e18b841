name: test_stand
description: >
  SEPP closed position loop (thesis section 5.4, scenario S2 hardware; see
  docs/thesis_reproduction.md) driven the way a test stand drives it (thesis ch. 6,
  Table 6.1): a 28.5 s reference sequence of steps up and down of several sizes with holds
  long enough to settle, a slow triangle and a sine segment. Nominal model: no Coulomb
  friction, no leakage, no spool dead band. The default experiment of
  `sepp-net diagnose` (docs/diagnosis.md). Reference in volts: 25 V/m, 10 V = 0.4 m.
parameters:
  kp: 2            # controller gain [V/V] (thesis ch. 6 test stand: Kp = 2 or 4)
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
  # reference = table + sine [V]: steps 0 -> 2 -> 6 -> 5.5 -> 1 V (40 ms edges, holds of
  # 2.5-3.5 s), a slow triangle 1 -> 7 -> 4 V (2 V/s = 80 mm/s, 13-17.5 s), a hold, and a
  # 0.1 Hz sine of 2 V about 4 V (one period, 18.5-28.5 s)
  steps:     {type: signal.Table, method: linear,
              t:      [0, 0.5, 0.54, 3.5, 3.54, 7.0, 7.04, 9.5, 9.54, 13.0, 16.0, 17.5],
              values: [0, 0,   2,    2,   6,    6,   5.5,  5.5, 1,    1,    7,    4]}
  wave:      {type: signal.Sine, amplitude: 2 V, freq: 0.1 Hz, offset: 0, t_start: 18.5 s}
  ref:       {type: signal.Sum, k1: 1, k2: 1}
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
  - [steps.y, ref.u1]
  - [wave.y, ref.u2]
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
plot:                  # simulate --plot: reference and measured position in V on one axis
  - [ref, transducer.y]  # (the transducer's reading is not an output: the diagnosis
                         # compares every output with the data)
  - [pA, pB]
  - [u]
measured:
  # the measured x is what the position transducer reported (the controller reads the
  # same transducer), converted with its nominal 25 V/m
  x: {sensor: transducer.y, gain: 25 V/m, unit: m}
simulation: {t_end: 28.5 s, output_step: 10 ms, rtol: 1e-6}
