"""Lines and storage: pneumatic.Line (hose with wave dynamics), pneumatic.Tank,
pneumatic.Compressor.

The line is a staggered chain of N lumped cells (Amesim's C-IR-...-C-IR line): with
ΔL = L/(N − 1/2), cell 1 (port a, at the end) holds the volume A ΔL/2 and cells 2..N
hold A ΔL; each is a chamber with the balances of :func:`.volume.chamber_rates` (states
p_i, T_i, wall heat h π D ℓ (T_wall − T_i) over its length ℓ). Segment i joins cell i to
cell i+1 (segment N: cell N to port b, of length ΔL/2; the others ΔL) and carries the
mass flow ṁ_i, a state of the momentum balance (convective term neglected, low Mach):

    dṁ_i/dt = (A/ℓ_i) (p_i − p_{i+1} − Δp_f,i),   Δp_f = ℓ_i μ (f Re) ṁ / (2 ρ D² A),

with Darcy friction f Re = 64 (laminar) blended with the Haaland turbulent f(Re)·Re
(:func:`friction_f_re`) and ρ the mean density of the segment (upwind T). Total volume
A L and inertance L/A are exact; small-signal waves travel at c = sqrt(k R T) (adiabatic
cells); a line closed at a and fed at b resonates at the quarter-wave frequency
f1 = c/(4 L), which the N cells give to the factor (4N/π) sin(π/(4N)) (0.9997 for N = 20).
Sources: Beater "Pneumatic Drives" §3 (lines); Amesim/Simscape lumped pipes.
"""
from __future__ import annotations

import math

import casadi as ca

from sepp_net import smooth
from sepp_net.component import Component, Input, Param, Port, State, Var

from . import flow
from .valve_laws import ramp
from .volume import PortVolume, Volume, chamber_rates

N_MAX = 20                           # cells a line may have (states beyond N are dropped)
RE_TURB = 2300.0                     # Haaland is evaluated at Re ≥ RE_TURB (smooth floor)
N_BLEND = 8.0                        # p-norm exponent of the laminar/turbulent blend


def friction_f_re(Re, rel_rough):
    """Darcy f·Re: max(64, f_Haaland(Re) Re) as a smooth p-norm (exponent N_BLEND).

    Haaland (1983): 1/√f = −1.8 log10[(ε/(3.7 D))^1.11 + 6.9/Re], evaluated at a Reynolds
    number floored smoothly at RE_TURB, so f·Re is 64 in laminar flow and grows as the
    turbulent law from Re ≈ 1300 on (a smooth stand-in for the transition zone).
    """
    re_t = smooth.smooth_max(Re, RE_TURB, 100.0)
    inv_sqrt_f = -1.8 * ca.log10((rel_rough / 3.7) ** 1.11 + 6.9 / re_t)
    f_re_turb = Re / (inv_sqrt_f * inv_sqrt_f)
    return (64.0 ** N_BLEND + f_re_turb ** N_BLEND) ** (1.0 / N_BLEND)


def _cell_states(cls_dict):
    for i in range(1, N_MAX + 1):
        cls_dict[f"p{i}"] = State("Pa", start="p0", nominal=1e5, doc=f"pressure of cell {i}")
        cls_dict[f"T{i}"] = State("K", start="T0", nominal=300.0, doc=f"temperature of cell {i}")
        cls_dict[f"m{i}"] = State("kg/s", start=0.0, nominal=1e-3,
                                  doc=f"mass flow of segment {i} (cell {i} -> {i + 1} or b)")


class Line(PortVolume, type_name="pneumatic.Line"):
    """Pneumatic hose or pipe with wave dynamics: N lumped cells and N segments.

    Staggered grid, ΔL = L/(N − 1/2): cell 1 (port a) holds A ΔL/2, cells 2..N hold A ΔL,
    each a chamber with the balances of pneumatic.Volume (states p_i [Pa], T_i [K], wall
    heat h π D ℓ (T_wall − T_i)); segment i joins cell i to cell i+1 (segment N: to port
    b, length ΔL/2) and carries the state ṁ_i [kg/s] of the momentum balance
    dṁ_i/dt = (A/ℓ_i)(p_i − p_{i+1}) − A Δp_f/ℓ_i, Darcy friction Δp_f/ℓ = μ (f Re) ṁ/(2 ρ D² A)
    with f Re = 64 (laminar) blended into Haaland (turbulent). Waves travel at
    c = sqrt(k R T): a front needs L/c from one end to the other, and a line closed at a
    and fed at b resonates at c/(4 L) (to the factor (4N/π) sin(π/4N)).
    Port a is the first cell (a storage: connect a valve, an orifice or a regulator to
    it; left open it is a closed end); port b is the end of the last segment (a flow
    port: connect a storage, e.g. a cylinder chamber, a tank or a source; ended on a
    restriction, the node gets the fittings' port volumes V_port, docs/physics.md §Nodes). The
    declarations go to N_MAX = 20 cells; the unused ones are dropped. Source: Beater
    "Pneumatic Drives" §3 (lines); Amesim's C-IR lumped line.
    Reference tests: front delay L/c and quarter-wave resonance c/(4 L) of a closed line,
    mass conservation, and the steady laminar pressure drop vs Hagen–Poiseuille
    (tests/test_pneumatic_lines.py).
    """
    a = Port("pneumatic", storage=True, required=False,
             doc="end a: the first cell (open: a closed end)")
    b = Port("pneumatic", capacity="V_port",
             doc="end b: the last segment's outlet (a storage, or a fitting's V_port)")
    length = Param("m", default=5.0, min=0, plausible=(1e-2, 200.0), min_open=True, doc="length L")
    diameter = Param("m", default=0.006, min=0, plausible=(2e-4, 0.2), min_open=True,
                     doc="inner diameter D")
    N = Param(default=10, structural=True, choices=tuple(range(1, N_MAX + 1)),
              doc="number of cells (segment length L/N)")
    roughness = Param("m", default=1.5e-6, min=0, doc="absolute wall roughness ε")
    mu = Param("Pa*s", default=flow.MU_AIR, min=0, min_open=True, doc="dynamic viscosity")
    h = Param("W/(m^2*K)", default=50.0, min=0, doc="wall heat-transfer coefficient")
    T_wall = Param("K", default=293.15, min=0, plausible=(200.0, 600.0), min_open=True,
                   doc="wall temperature")
    p0 = Param("Pa", default=101325.0, min=0, plausible=flow.P_ABS, min_open=True,
               doc="initial pressure")
    T0 = Param("K", default=293.15, min=0, plausible=(200.0, 600.0), min_open=True,
               doc="initial temperature")
    _cell_states(locals())
    m_flow_a = Var("kg/s", nominal=1e-3, start=0.0, doc="mass flow into the line at a")
    m_flow_b = Var("kg/s", nominal=1e-3, start=0.0, doc="mass flow out of the line at b")

    def equations(self):
        n, D = self.N, self.diameter
        area = math.pi * D ** 2 / 4.0
        dL = self.length / (n - 0.5)
        cell_len = [0.5 * dL] + [dL] * (n - 1)
        seg_len = [dL] * (n - 1) + [0.5 * dL]
        p = [getattr(self, f"p{i}") for i in range(1, n + 1)]
        T = [getattr(self, f"T{i}") for i in range(1, n + 1)]
        m = [getattr(self, f"m{i}") for i in range(1, n + 1)]
        p_next = p[1:] + [self.b.p]
        T_next = T[1:] + [self.b.T]
        H = [flow.upwind_enthalpy(m[i], T[i], T_next[i]) for i in range(n)]
        m_in = [self.a.m_flow] + m[:-1]
        H_in = [self.a.H_flow] + H[:-1]
        for i in range(n):
            Q = self.h * math.pi * D * cell_len[i] * (self.T_wall - T[i])
            dp, dT = chamber_rates(p[i], T[i], area * cell_len[i], 0.0, m_in[i] - m[i],
                                   H_in[i] - H[i], Q)
            self.der(p[i], dp)
            self.der(T[i], dT)
            self.der(m[i], area / seg_len[i] * (p[i] - p_next[i]) - area * self.friction(
                m[i], p[i], p_next[i], ca.if_else(m[i] >= 0, T[i], T_next[i])))
        for i in range(n + 1, N_MAX + 1):
            self.drop(getattr(self, f"p{i}"), self.p0)
            self.drop(getattr(self, f"T{i}"), self.T0)
            self.drop(getattr(self, f"m{i}"), 0.0)
        self.eq(self.a.p, p[0])
        self.eq(self.a.T, T[0])
        self.eq(self.b.m_flow, -m[-1])
        self.eq(self.b.H_flow, -H[-1])
        self.eq(self.m_flow_a, self.a.m_flow)
        self.eq(self.m_flow_b, m[-1])

    def friction(self, m, p_up, p_dn, T_up):
        """Darcy friction pressure drop per unit length [Pa/m] of a segment carrying ṁ."""
        D = self.diameter
        area = math.pi * D ** 2 / 4.0
        rho = 0.5 * (p_up + p_dn) / (flow.R_AIR * T_up)
        Re = smooth.smooth_abs(m, 1e-9) * D / (area * self.mu)
        return self.mu * friction_f_re(Re, self.roughness / D) * m / (2.0 * rho * D ** 2 * area)


def sound_speed(T):
    """Adiabatic speed of sound sqrt(k R T) [m/s] of air at T [K]."""
    return math.sqrt(flow.KAPPA * flow.R_AIR * T)


class Tank(Volume, type_name="pneumatic.Tank"):
    """Air receiver (pressure tank): pneumatic.Volume under its catalogue name.

    Same ports, parameters, states and balances as pneumatic.Volume; heat exchange
    ``wall`` with h A_w (T_wall − T), or ``adiabatic`` / ``isothermal``.

    Reference tests: those of pneumatic.Volume (reference charging and blow-down closed
    forms, tests/test_pneumatic_components.py); the Compressor test charges a Tank.
    """


class Compressor(PortVolume, type_name="pneumatic.Compressor"):
    """Compressor (or flow source) with a linear flow–pressure characteristic.

    Delivered mass flow ṁ = n ρ0 q_fad y, y = max(0, (p_max − p)/(p_max − p_atm)) (a C¹
    corner at 0, :func:`.valve_laws.ramp`): the free-air delivery q_fad (ANR, ISO 1217) at
    ambient outlet pressure, falling linearly to zero at the shut-off pressure p_max; it
    never flows back (a check valve at the outlet). Delivered at T_out (after-cooled), Ḣ = ṁ cp T_out.
    ``n`` is a speed/load fraction (signal, default 1). A large p_max makes it an ideal
    flow source. Reference test: charging an isothermal tank, p(t) = p_max − (p_max − p0)
    exp(−t/τ), τ = V (p_max − p_atm)/(R T ρ0 q_fad) (tests/test_pneumatic_lines.py).
    """
    port = Port("pneumatic", capacity="V_port", doc="outlet (connect a storage: a tank or volume)")
    q_fad = Param("m^3/s", default=200 / 60000, min=0, doc="free-air delivery (ANR)")
    p_max = Param("Pa", default=11e5, min=0, min_open=True, doc="shut-off pressure (absolute)")
    p_atm = Param("Pa", default=101325.0, min=0, min_open=True, doc="ambient (suction) pressure")
    T_out = Param("K", default=293.15, min=0, plausible=(200.0, 600.0), min_open=True,
                  doc="delivery temperature")
    n = Input("1", default=1.0, doc="speed / load fraction (0 stopped, 1 full)")
    m_flow = Var("kg/s", nominal=1e-3, start=0.0, doc="delivered mass flow")

    def equations(self):
        y = ramp((self.p_max - self.port.p) / (self.p_max - self.p_atm))
        m = self.n * flow.RHO0_ISO * self.q_fad * y
        self.eq(self.m_flow, m)
        self.eq(self.port.m_flow, -m)
        self.eq(self.port.H_flow, -m * flow.CP * self.T_out)
