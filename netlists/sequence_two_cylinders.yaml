name: sequence_two_cylinders
description: >
  Textbook circuit: the two-cylinder sequence A+ B+ B- A- (e.g. clamp, punch, release).
  Each double-acting cylinder has a monostable 5/2 solenoid valve and meter-out flow
  controls; limit switches a0/a1 and b0/b1 read the rods. Two edge-triggered latches are
  the control: the start signal sets LA (A+); a1 sets LB (B+); b1 resets LB (B-); b0,
  reached again, resets LA (A-). D 32 mm, rod 12 mm, stroke 100 mm, 2 kg each, 6 bar
  gauge, throttles at $throttle of 100 l/min. The four stroke times are checked against
  the choked meter-out speed v = C_thr rho0 R T / A_exhaust by
  tests/test_events_circuits.py (docs/circuits.md).
parameters:
  throttle: 0.3      # needle opening of every flow control
  qn_thr: 100 l/min  # throttle nominal flow when fully open
  t_start: 0.1 s     # start button
components:
  supply:  {type: pneumatic.PressureSource, p: 7.01325 bar, T: 293.15 K}
  ex:      {type: pneumatic.Atmosphere}
  start:   {type: signal.Step, height: 1, t_step: $t_start}
  # cylinder A
  valve_a: {type: pneumatic.Valve52, qn: 300 l/min, qn_ex: 300 l/min, tau: 5 ms}
  fc_a1:   {type: pneumatic.FlowControl, qn: 300 l/min, qn_thr: $qn_thr, throttle: $throttle}
  fc_a2:   {type: pneumatic.FlowControl, qn: 300 l/min, qn_thr: $qn_thr, throttle: $throttle}
  cyl_a:   {type: pneumatic.Cylinder, bore: 32 mm, rod_diameter: 12 mm, stroke: 100 mm,
            V0_A: 5 cm^3, V0_B: 5 cm^3, pB0: 7.01325 bar, h: 0 W/(m^2*K)}
  mass_a:  {type: mechanical.Mass, m: 2 kg, x0: 1 mm}
  fric_a:  {type: mechanical.Friction, f_coulomb: 10 N, v_eps: 1 mm/s}
  pos_a:   {type: mechanical.PositionSensor}
  a0:      {type: signal.LimitSwitch, x_switch: 2 mm, hysteresis: 1 mm, actuated: below, y0: 1}
  a1:      {type: signal.LimitSwitch, x_switch: 98 mm, hysteresis: 1 mm}
  # cylinder B
  valve_b: {type: pneumatic.Valve52, qn: 300 l/min, qn_ex: 300 l/min, tau: 5 ms}
  fc_b1:   {type: pneumatic.FlowControl, qn: 300 l/min, qn_thr: $qn_thr, throttle: $throttle}
  fc_b2:   {type: pneumatic.FlowControl, qn: 300 l/min, qn_thr: $qn_thr, throttle: $throttle}
  cyl_b:   {type: pneumatic.Cylinder, bore: 32 mm, rod_diameter: 12 mm, stroke: 100 mm,
            V0_A: 5 cm^3, V0_B: 5 cm^3, pB0: 7.01325 bar, h: 0 W/(m^2*K)}
  mass_b:  {type: mechanical.Mass, m: 2 kg, x0: 1 mm}
  fric_b:  {type: mechanical.Friction, f_coulomb: 10 N, v_eps: 1 mm/s}
  pos_b:   {type: mechanical.PositionSensor}
  b0:      {type: signal.LimitSwitch, x_switch: 2 mm, hysteresis: 1 mm, actuated: below, y0: 1}
  b1:      {type: signal.LimitSwitch, x_switch: 98 mm, hysteresis: 1 mm}
  # control
  latch_a: {type: signal.Latch}
  latch_b: {type: signal.Latch}
connections:
  - [supply.port, valve_a.P, valve_b.P]
  - [valve_a.EA, valve_a.EB, valve_b.EA, valve_b.EB, ex.port]
  - [valve_a.A, fc_a1.a]
  - [fc_a1.b, cyl_a.A]
  - [valve_a.B, fc_a2.a]
  - [fc_a2.b, cyl_a.B]
  - [cyl_a.rod, mass_a.flange, fric_a.flange, pos_a.flange]
  - [pos_a.x, a0.x, a1.x]
  - [valve_b.A, fc_b1.a]
  - [fc_b1.b, cyl_b.A]
  - [valve_b.B, fc_b2.a]
  - [fc_b2.b, cyl_b.B]
  - [cyl_b.rod, mass_b.flange, fric_b.flange, pos_b.flange]
  - [pos_b.x, b0.x, b1.x]
  - [start.y, latch_a.set]
  - [b0.y, latch_a.reset]
  - [a1.y, latch_b.set]
  - [b1.y, latch_b.reset]
  - [latch_a.q, valve_a.u]
  - [latch_b.q, valve_b.u]
outputs:
  xa: cyl_a.x
  xb: cyl_b.x
  coil_a: latch_a.q
  coil_b: latch_b.q
simulation: {t_end: 3.5 s, output_step: 1 ms, rtol: 1e-6}
