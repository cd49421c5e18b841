name: reciprocating_cylinder
description: >
  Textbook circuit: a double-acting cylinder reciprocating on a monostable 5/2 solenoid
  valve with meter-out flow controls in both lines. Two limit switches read the rod
  position (a PositionSensor): the one at the extended end sets a latch (the relay latch
  of the control), the one at the retracted end resets it; the valve coil is the latch's
  inverted output, so the rod extends, retracts at the end switch and extends again at
  the home switch -- a free-running cycle whose period the needle openings set. D 32 mm,
  rod 12 mm, stroke 100 mm, 2 kg, 6 bar gauge; throttles qn_thr 100 l/min fully open,
  opened to $throttle. The stroke times are checked against the choked meter-out speed
  v = C_thr rho0 R T / A_exhaust by tests/test_circuits_textbook.py (docs/circuits.md).
parameters:
  throttle: 0.3      # needle opening of both flow controls (0 shut, 1 full)
  qn_thr: 100 l/min  # throttle nominal flow when fully open
components:
  supply:  {type: pneumatic.PressureSource, p: 7.01325 bar, T: 293.15 K}
  ex_a:    {type: pneumatic.Atmosphere}
  ex_b:    {type: pneumatic.Atmosphere}
  valve:   {type: pneumatic.Valve52, qn: 300 l/min, qn_ex: 300 l/min, tau: 5 ms}
  fc_a:    {type: pneumatic.FlowControl, qn: 300 l/min, qn_thr: $qn_thr, throttle: $throttle}
  fc_b:    {type: pneumatic.FlowControl, qn: 300 l/min, qn_thr: $qn_thr, throttle: $throttle}
  cyl:     {type: pneumatic.Cylinder, bore: 32 mm, rod_diameter: 12 mm, stroke: 100 mm,
            V0_A: 5 cm^3, V0_B: 5 cm^3, pB0: 7.01325 bar, h: 0 W/(m^2*K)}
  mass:    {type: mechanical.Mass, m: 2 kg, x0: 1 mm}
  friction: {type: mechanical.Friction, f_coulomb: 10 N, v_eps: 1 mm/s}
  sensor:  {type: mechanical.PositionSensor}
  s_end:   {type: signal.LimitSwitch, x_switch: 98 mm, hysteresis: 1 mm}
  s_home:  {type: signal.LimitSwitch, x_switch: 2 mm, hysteresis: 1 mm, actuated: below,
            y0: 1}
  latch:   {type: signal.Latch}
connections:
  - [supply.port, valve.P]
  - [valve.A, fc_a.a]
  - [fc_a.b, cyl.A]
  - [valve.B, fc_b.a]
  - [fc_b.b, cyl.B]
  - [valve.EA, ex_a.port]
  - [valve.EB, ex_b.port]
  - [cyl.rod, mass.flange, friction.flange, sensor.flange]
  - [sensor.x, s_end.x, s_home.x]
  - [s_end.y, latch.set]
  - [s_home.y, latch.reset]
  - [latch.qn, valve.u]
outputs:
  x: cyl.x
  v: mass.v
  pA: cyl.A.p
  pB: cyl.B.p
  coil: latch.qn
simulation: {t_end: 3 s, output_step: 1 ms, rtol: 1e-6}
