name: valve_chamber
description: >
  MPYE-type proportional valve filling and exhausting one chamber, thesis section 4.4
  (Nouri & Saudi reconstruction, Table 4.2, Figs 4.11-4.20); scenario S4 of
  docs/thesis_reproduction.md. Measured edge areas P->A 7.30, P->B 7.57, B->T 11.96,
  A->T 11.71 mm^2, Cd 0.82, 8 barA supply. Port A ("port 1") feeds a 1 L chamber; port B is
  plugged (a 5 cm^3 valve passage). The command is a square wave +u_cmd / -u_cmd (thesis: +-1 V,
  +-3 V; +-10 V full scale, Amesim convention, docs/physics.md §Valves): the chamber fills for half a
  period through P->A and empties through A->T for the other half.
  Proposed (unstated): chamber 1.0 L at 1 atm, spool 100 Hz / zeta 0.7, adiabatic walls (h = 0;
  set h = 50 for wall heat transfer).
  Outputs in SI: p [Pa], T [K], m_flow [kg/s] and H_flow [W] into the chamber at port 1, m [kg].
parameters:
  u_cmd: 1 V         # command amplitude (thesis: 1 or 3 V; 10 V = full opening)
  period: 20 s       # period of the +-u_cmd command (fill for half of it, exhaust for half)
  V: 1 L             # chamber volume (unstated; a round test-tank size)
  p0: 1 atm          # initial chamber pressure (8 bar with u_cmd < 0: the blow-down of docs/physics.md §Volume B)
  h: 0 W/(m^2*K)     # wall heat-transfer coefficient (0: adiabatic)
components:
  supply:  {type: pneumatic.PressureSource, p: 8 bar, T: 293.15 K}
  exhaust: {type: pneumatic.Atmosphere}
  cmd:     {type: signal.Square, amplitude: $u_cmd, freq: 1 / $period}
  valve:   {type: pneumatic.ProportionalValve43, u_max: 10 V, area_PA: 7.30 mm^2, area_PB: 7.57 mm^2,
            area_BT: 11.96 mm^2, area_AT: 11.71 mm^2, cd: 0.82, f_n: 100 Hz, zeta: 0.7}
  chamber: {type: pneumatic.Volume, V: $V, p0: $p0, T0: 293.15 K, heat: wall, h: $h}
  plug:    {type: pneumatic.Volume, V: 5 cm^3, p0: 1 atm, T0: 293.15 K, heat: adiabatic}
connections:
  - [supply.port, valve.P]
  - [exhaust.port, valve.T]
  - [valve.A, chamber.a]
  - [valve.B, plug.a]
  - [cmd.y, valve.u]
outputs:
  p: chamber.p
  T: chamber.T
  m_flow: chamber.a.m_flow
  H_flow: chamber.a.H_flow
  m: chamber.m
  u: cmd.y
  p_B: plug.p
simulation: {t_end: 20 s, output_step: 1 ms, rtol: 1e-6}
