name: butterfly_diffusers
description: >
  Flow control of an aeration air line with an electro-pneumatically actuated butterfly
  valve, thesis section 5.6 (Figs 5.13-5.14); scenario S5 of docs/thesis_reproduction.md.
  A compressor with a sinusoidal absolute pressure (1.6 barA +- 0.1 bar at 1/60 Hz, proposed)
  feeds, through a flow meter (tau 0.2 s), a DN200 butterfly valve (Valmate Cv table, IEC 60534
  gas law); the valve feeds a 0.5 m^3 manifold and three diffusers of 325 / 375 / 200 mm^2
  (Cd 0.7, to the atmosphere). The disc is turned by the positioning axis of netlists/axis.yaml,
  used as a subsystem, through a scotch-yoke linkage (r = 70.7 mm: 0.1 m of stroke = 90 deg).
  A PI flow controller (Kp 0.3 V/(kg/s), Ki 0.5 V/(kg/s s), output clamped to 0-2.5 V = the
  full stroke, back-calculation anti-windup) sets the axis position to hold m_flow_set.
  Every number except the valve size, the stroke, the actuator and the diffuser areas is a
  proposal (the thesis gives none).
parameters:
  m_flow_set: 0.15 kg/s   # supply-flow set point (~65 % of the fully open capacity)
  p_comp: 1.6 bar         # mean compressor pressure (absolute)
  p_comp_amp: 0.1 bar     # amplitude of the compressor pressure swing
  f_comp: 1/60 Hz    # frequency of the compressor pressure swing (1/60 Hz)
  kp_flow: 0.3 V*s/kg     # PI proportional gain (V per kg/s)
  ki_flow: 0.5 V/kg       # PI integral gain (V per kg/s, per s)
components:
  comp_p:    {type: signal.Sine, offset: $p_comp, amplitude: $p_comp_amp, freq: $f_comp}
  compressor: {type: pneumatic.PressureSource, p: $p_comp, T: 293.15 K}   # p_in overrides p
  meter:     {type: pneumatic.FlowSensor, tau: 0.2 s}
  butterfly: {type: pneumatic.ButterflyValve, D: 200 mm}
  manifold:  {type: pneumatic.Volume, V: 0.5 m^3, p0: 1 atm, T0: 293.15 K, heat: wall, h: 50 W/(m^2*K)}
  diffuser1: {type: pneumatic.Diffuser, area: 325 mm^2, cd: 0.7}
  diffuser2: {type: pneumatic.Diffuser, area: 375 mm^2, cd: 0.7}
  diffuser3: {type: pneumatic.Diffuser, area: 200 mm^2, cd: 0.7}
  axis:      {type: subsystem, file: axis.yaml, u_ref: 0 V}
  linkage:   {type: mechanical.Linkage, kind: scotch_yoke, r: 70.7107 mm}
  flow_set:  {type: signal.Constant, k: $m_flow_set}
  flow_err:  {type: signal.Sum, k1: 1, k2: -1}
  flow_ctrl: {type: signal.PID, kp: $kp_flow, ki: $ki_flow, kd: 0, y_min: 0 V, y_max: 2.5 V, k_aw: 10}
connections:
  - [comp_p.y, compressor.p_in]
  - [compressor.port, meter.a]
  - [meter.b, butterfly.a]
  - [butterfly.b, manifold.a, diffuser1.a, diffuser2.a, diffuser3.a]
  - [axis.rod, linkage.a]
  - [linkage.b, butterfly.flange]
  - [flow_set.y, flow_err.u1]
  - [meter.m_flow, flow_err.u2]
  - [flow_err.y, flow_ctrl.u]
  - [flow_ctrl.y, axis.ref]
outputs:
  m_flow: meter.m_flow
  angle: linkage.b.phi
  m_flow_d1: diffuser1.m_flow
  m_flow_d2: diffuser2.m_flow
  m_flow_d3: diffuser3.m_flow
  p_manifold: manifold.p
  p_compressor: compressor.port.p
  m_flow_valve: butterfly.m_flow
  x_axis: axis.x
  u_flow: flow_ctrl.y
simulation: {t_end: 120 s, output_step: 10 ms, rtol: 1e-6}
