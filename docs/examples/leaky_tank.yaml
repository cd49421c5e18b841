name: leaky_tank
description: a 1 L tank charged through an orifice and leaking through a custom component
imports: [leaky_parts.py]
components:
  supply:  {type: pneumatic.PressureSource, p: 6 bar}
  orifice: {type: pneumatic.Orifice, area: 1 mm^2, cd: 0.8}
  tank:    {type: pneumatic.Volume, V: 1 L, heat: wall, h: 50 W/(m^2*K)}
  leak:    {type: custom.LaminarLeak, K: 2e-9 kg/(s*Pa)}
  vent:    {type: pneumatic.Atmosphere}
connections:
  - [supply.port, orifice.a]
  - [orifice.b, tank.a, leak.a]
  - [leak.b, vent.port]
outputs: {p: tank.p, T: tank.T, leak: leak.m_flow}
simulation: {t_end: 60 s, output_step: 10 ms}
