name: open_loop_cc_trapezoid
description: >
  Open-loop linear actuator, thesis section 5.4 Table 5.1 case PA-CC-PV-TRAP (Figs 5.1-5.2);
  scenario S1 of docs/thesis_reproduction.md: the S2 hardware (asymmetric cylinder
  D100/d50, stroke 0.4 m, 25 kg, 75 N*s/m, 2000 N load opposing extension plus a 1000 N/m spring;
  4/3 valve 7 mm^2, Cd 0.72, 80 Hz; 7 barA) without feedback, the valve driven directly by a
  trapezoidal command between -u_amp and +u_amp (10 V), period 10 s,
  1 s ramps, 4 s at each level.
  Closed-centre (critical centre) valve, 'DPP closed-center': all edges closed at u = 0.
  The signal's amplitude and frequency are unstated in the thesis; these are this project's
  proposals. The rod runs into its end stops (k 1e7 N/m, c 2e4 N*s/m) at both ends of the stroke.
parameters:
  u_amp: 10 V       # command amplitude (10 V = full opening)
  period: 10 s       # period of the trapezoid
  ramp: 1 s          # rise and fall times
components:
  supply:    {type: pneumatic.PressureSource, p: 7 bar, T: 293.15 K}
  exhaust:   {type: pneumatic.Atmosphere}
  valve:     {type: pneumatic.ProportionalValve43, area: 7 mm^2, cd: 0.72, f_n: 80 Hz, zeta: 0.8, u_max: 10 V,
              o_P: 0, o_T: 0}
  cylinder:  {type: pneumatic.Cylinder, kind: asymmetric, bore: 100 mm, rod_diameter: 50 mm,
              stroke: 0.4 m, V0_A: 50 cm^3, V0_B: 50 cm^3, h: 50 W/(m^2*K), b_visc: 75 N*s/m}
  mass:      {type: mechanical.Mass, m: 25 kg, x0: 0 m}
  spring:    {type: mechanical.Spring, k: 1000 N/m}
  ground:    {type: mechanical.Fixed}
  load:      {type: mechanical.Force, F: -2000 N}
  cmd:       {type: signal.Trapezoid, amplitude: $u_amp, rising: $ramp, falling: $ramp,
              width: $period / 2 - $ramp, period: $period}
connections:
  - [supply.port, valve.P]
  - [exhaust.port, valve.T]
  - [valve.A, cylinder.A]
  - [valve.B, cylinder.B]
  - [cylinder.rod, mass.flange, spring.a, load.flange]
  - [spring.b, ground.flange]
  - [cmd.y, valve.u]
outputs:
  x: cylinder.x
  v: mass.v
  pA: cylinder.A.p
  pB: cylinder.B.p
  u: cmd.y
simulation: {t_end: 20 s, output_step: 5 ms, rtol: 1e-6}
