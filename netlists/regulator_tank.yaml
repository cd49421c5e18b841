name: regulator_tank
description: >
  Textbook circuit: a relieving pressure regulator (set 4 bar gauge, proportional band
  0.5 bar, qn 300 l/min, 20 ms diaphragm) feeding a 2 L receiver from an 8 bar supply. A
  base consumer (an ISO 6358 orifice of C = 1e-9 m^3/(s Pa) = 0.1 dm^3/(s bar), b = 0.3)
  draws air all the time; at t_step a second consumer (a 2/2 valve of qn 150 l/min venting
  to the atmosphere) opens for t_use. The receiver pressure droops from its first steady
  value to a lower one (the regulator's proportional band) and recovers when the demand
  ends; tests/test_circuits_textbook.py checks both steady pressures against the hand
  balance and the droop time against the linearised regulator-tank model (docs/circuits.md).
  The receiver is isothermal (a steel tank at ambient temperature).
parameters:
  t_step: 2 s        # the second consumer opens
  t_use: 1.5 s       # for this long
  qn_use: 150 l/min  # its standard nominal flow
components:
  supply:  {type: pneumatic.PressureSource, p: 8 bar, T: 293.15 K}
  exhaust: {type: pneumatic.Atmosphere}
  reg:     {type: pneumatic.PressureRegulator, qn: 300 l/min, b_cr: 0.3, p_set: 4 barg,
            dp_band: 0.5 bar, tau: 20 ms}
  tank:    {type: pneumatic.Tank, V: 2 L, p0: 1 atm, heat: isothermal}
  use1:    {type: pneumatic.Orifice, law: iso6358, C: 1e-9 m^3/(s*Pa), b_cr: 0.3}
  demand:  {type: signal.Trapezoid, amplitude: 0.5, offset: 0.5, width: $t_use, period: 100 s,
            t_start: $t_step}
  use2:    {type: pneumatic.Valve22, qn: $qn_use, b_cr: 0.3, tau: 5 ms}
connections:
  - [supply.port, reg.P]
  - [reg.A, tank.a]
  - [reg.R, exhaust.port]
  - [tank.b, use1.a, use2.P]
  - [use1.b, use2.A, exhaust.port]
  - [demand.y, use2.u]
outputs:
  p: tank.p
  y: reg.y
  m_flow_reg: reg.m_flow_A
  m_flow_use1: use1.m_flow
  m_flow_use2: use2.m_flow
simulation: {t_end: 5 s, output_step: 1 ms, rtol: 1e-7}
