name: axis
description: >
  Positioning axis (SEPP) that turns the butterfly valve of thesis section 5.6, for use as a
  subsystem (`type: subsystem, file: axis.yaml`); scenario S5 of docs/thesis_reproduction.md.
  Cylinder D 50 mm, d 12 mm, stroke 0.1 m; the valve data of S2/S3 (4/3 closed centre, 7 mm^2,
  Cd 0.72, 80 Hz, zeta 0.8) on its own 7 barA instrument-air supply; 25 V/m transducer
  (full stroke = 2.5 V); P position controller saturated at +-10 V (proposed: Kp = 5, as S2).
  Proposed (unstated): 5 kg equivalent moving mass (rod, yoke and disc reflected), 100 N*s/m,
  dead volumes 50 cm^3, h = 50 W/(m^2 K), chambers at 1 atm.
  Position setpoint [V] = u_ref (an internal step, for running this netlist on its own)
  + the signal at port `ref` (optional input, 0 when not connected).
  Exposed ports: `rod` (translational, the rod and moving mass; x = 0 at the cap end) and
  `ref` (signal input, position setpoint in V at 25 V/m).
parameters:
  kp: 5              # position-loop gain [V/V]
  u_ref: 1.25 V      # internal setpoint step (1.25 V = 50 mm, half stroke); 0 when driven via `ref`
  t_step: 0 s        # time of the internal setpoint step
  p_supply: 7 bar    # instrument-air supply of the valve
  m_eq: 5 kg         # equivalent moving mass
  b_visc: 100 N*s/m  # viscous friction
components:
  supply:    {type: pneumatic.PressureSource, p: $p_supply, T: 293.15 K}
  exhaust:   {type: pneumatic.Atmosphere}
  valve:     {type: pneumatic.ProportionalValve43, area: 7 mm^2, cd: 0.72, f_n: 80 Hz, zeta: 0.8, u_max: 10 V}
  cylinder:  {type: pneumatic.Cylinder, kind: asymmetric, bore: 50 mm, rod_diameter: 12 mm,
              stroke: 0.1 m, V0_A: 50 cm^3, V0_B: 50 cm^3, h: 50 W/(m^2*K), b_visc: $b_visc}
  mass:      {type: mechanical.Mass, m: $m_eq, x0: 0 m}
  sensor:    {type: mechanical.PositionSensor}
  transducer: {type: signal.Gain, k: 25 V/m}
  setpoint:  {type: signal.Step, height: $u_ref, t_step: $t_step}
  error:     {type: signal.Sum, k1: 1, k2: -1, k3: 1}   # u_ref - measured + ref
  ctrl:      {type: signal.PID, kp: $kp, ki: 0, kd: 0, y_min: -10 V, y_max: 10 V}
connections:
  - [supply.port, valve.P]
  - [exhaust.port, valve.T]
  - [valve.A, cylinder.A]
  - [valve.B, cylinder.B]
  - [cylinder.rod, mass.flange, sensor.flange]
  - [sensor.x, transducer.u]
  - [setpoint.y, error.u1]
  - [transducer.y, error.u2]
  - [error.y, ctrl.u]
  - [ctrl.y, valve.u]
ports:
  rod: mass.flange
  ref: error.u3
outputs:
  x: cylinder.x
  v: mass.v
  pA: cylinder.A.p
  pB: cylinder.B.p
  u: ctrl.y
  x_V: transducer.y
simulation: {t_end: 3 s, output_step: 1 ms, rtol: 1e-6}
