name: tank_charge
description: a 1 L tank charged to 6 bar through an orifice (the diagnosis example of a user's own effect)
imports: [tank_effects.py]
components:
  supply:  {type: pneumatic.PressureSource, p: 6 bar}
  orifice: {type: pneumatic.Orifice, area: 1 mm^2, cd: 0.8}
  tank:    {type: pneumatic.Volume, V: 1 L, heat: wall, h: 50 W/(m^2*K)}
connections:
  - [supply.port, orifice.a]
  - [orifice.b, tank.a]
outputs: {p: tank.p}
simulation: {t_end: 8 s, output_step: 10 ms}
