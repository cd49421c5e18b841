"""Flow of a switching-valve path from data-sheet values, shared by the valve catalogue.

A valve path (1→2, 2→3, ...) is a restriction whose conductance is scaled by an opening
fraction y ∈ [0, 1] (spool travel, poppet lift). Its flow is either

* ISO 6358-1:2013: ṁ = C y ρ0 pu sqrt(T0/Tu) [1 - ((r - b)/(1 - b))²]^m (``law: iso6358``),
  with C given, or computed from the standard nominal flow ``qn``; or
* SEPP thesis §4.4 eq. (4.4): ṁ = S y pu/sqrt(R Tu) ψ(r), S = Cd·A (``law: eq44``),

both through :mod:`.flow` (laminar blend, reverse flow, upwind enthalpy).

Standard nominal flow (VDI 3290, used by Festo, SMC and Bosch Rexroth data sheets): the
ANR volume flow qn = ṁ/ρ0 (ISO 8778 reference atmosphere, ρ0 = 1.185 kg/m³) at an
inlet of 6 bar gauge and an outlet of 5 bar gauge at 20 °C, so by ISO 6358

    qn = C p1 sqrt(1 - ((p2/p1 - b)/(1 - b))²),   p1 = 7.01325 bar, p2 = 6.01325 bar,

and C = qn / (p1 f(p2/p1)) (:func:`sonic_conductance_from_qn`). With b = 0.3 a valve of
qn = 1000 l/min has C = 3.93 dm³/(s·bar).
"""
from __future__ import annotations

import casadi as ca

from sepp_net.component import Component, Param

from . import flow
from .volume import PortVolume

P_ATM_QN = 101325.0                 # Pa: the atmosphere the gauge pressures refer to
QN_P1 = 6e5 + P_ATM_QN              # Pa abs: inlet of the standard nominal flow (6 bar g)
QN_P2 = 5e5 + P_ATM_QN              # Pa abs: outlet (5 bar g)
B_VALVE = 0.3                       # default critical ratio of a switching valve path


def qn_from_sonic_conductance(C, b=B_VALVE, m=0.5):
    """Standard nominal flow qn [m³/s ANR] of a path of sonic conductance C [m³/(s·Pa)]."""
    return C * QN_P1 * flow.iso_bracket(QN_P2 / QN_P1, b, m)


def sonic_conductance_from_qn(qn, b=B_VALVE, m=0.5):
    """ISO 6358 sonic conductance C [m³/(s·Pa)] of a path of standard nominal flow qn [m³/s]."""
    return qn / (QN_P1 * flow.iso_bracket(QN_P2 / QN_P1, b, m))


def ramp(z, w=1e-3):
    """0 for z ≤ 0, z for z ≥ w, the C¹ cubic 2z²/w − z³/w² in between (monotone)."""
    return ca.if_else(z <= 0, 0.0, ca.if_else(z < w, 2.0 * z * z / w - z ** 3 / (w * w), z))


def clip01(z, w=1e-3):
    """C¹ clip of z to [0, 1]: exactly 0 for z ≤ 0, exactly z on [w, 1 − w], exactly 1 for
    z ≥ 1 (cubic corners of width w), so a linear opening law holds exactly between them."""
    return ca.if_else(z < 0.5, ramp(z, w), 1.0 - ramp(1.0 - z, w))


def pressure_opening(dp, dp_open, dp_band):
    """Opening in [0, 1] of a pressure-operated poppet: 0 for dp ≤ dp_open, 1 above
    dp_open + dp_band, (dp − dp_open)/dp_band in between (:func:`clip01`)."""
    return clip01((dp - dp_open) / dp_band)


class FlowPath(PortVolume):
    """Partial base: the data-sheet flow parameters of a valve path and its flow law.

    Subclasses call :meth:`path` for every path with its opening fraction and
    :meth:`balance` to write the port equations.
    """
    law = Param(default="iso6358", structural=True, choices=("iso6358", "eq44"),
                doc="path flow law: ISO 6358 (C or qn, b, m) or thesis eq. (4.4) (S = Cd·A)")
    qn = Param("m^3/s", default=100 / 60000, min=0, min_open=True,
               doc="standard nominal flow (ANR, 6 → 5 bar gauge) of a fully open path, "
                   "e.g. 100 l/min; used when C = 0")
    C = Param("m^3/(s*Pa)", default=0.0, min=0,
              doc="ISO 6358 sonic conductance of a fully open path; 0 = from qn")
    b_cr = Param("1", default=B_VALVE, min=0, max=0.99, doc="ISO 6358 critical pressure ratio b")
    m_iso = Param("1", default=0.5, min=0, min_open=True, doc="ISO 6358 subsonic index m")
    S = Param("m^2", default=5e-6, min=0, doc="effective area Cd·A of a fully open path (eq44)")
    leak = Param("1", default=1e-6, min=0, max=0.1,
                 doc="leakage of a closed path, as a fraction of the open conductance")
    b_lam = Param("1", default=flow.B_LAM, min=0.995, max=0.99999,
                  doc="pressure ratio where the laminar (linear) blend starts (> b)")

    def conductance(self, qn=None, C=None, S=None):
        """C [m³/(s·Pa)] (iso6358) or S [m²] (eq44) of a fully open path."""
        if self.law == "eq44":
            return self.S if S is None else S
        qn = self.qn if qn is None else qn
        C = self.C if C is None else C
        return ca.if_else(C > 0, C, sonic_conductance_from_qn(qn, self.b_cr, self.m_iso))

    def path(self, up, dn, opening, g_open):
        """(ṁ, Ḣ) up -> dn of a path of open conductance ``g_open`` opened by ``opening``."""
        g = g_open * (opening + self.leak)
        if self.law == "eq44":
            m = flow.mdot_eq44(g, up.p, up.T, dn.p, dn.T, b_lam=self.b_lam)
            area = g
        else:
            m = flow.mdot_iso6358(g, up.p, up.T, dn.p, dn.T, b=self.b_cr, m=self.m_iso,
                                  b_lam=self.b_lam)
            area = g * flow.effective_area(1.0)
        return m, flow.upwind_enthalpy(m, up.T, dn.T, flow.conduction(area))

    def balance(self, ports, flows):
        """Port equations for ``flows`` = [(from_port, to_port, ṁ, Ḣ), ...]: what leaves a
        port through a path is positive into the component at that port."""
        m_in = {id(p): 0.0 for p in ports}
        H_in = {id(p): 0.0 for p in ports}
        for a, b, m, H in flows:
            m_in[id(a)] = m_in[id(a)] + m
            H_in[id(a)] = H_in[id(a)] + H
            m_in[id(b)] = m_in[id(b)] - m
            H_in[id(b)] = H_in[id(b)] - H
        for p in ports:
            self.eq(p.m_flow, m_in[id(p)])
            self.eq(p.H_flow, H_in[id(p)])


class ExhaustPaths(Component):
    """Partial base: a separate data-sheet flow for the exhaust paths (2→3, 4→5)."""
    qn_ex = Param("m^3/s", default="qn", min=0, min_open=True,
                  doc="standard nominal flow of the exhaust paths (default: qn)")
    C_ex = Param("m^3/(s*Pa)", default="C", min=0,
                 doc="sonic conductance of the exhaust paths (default: C); 0 = from qn_ex")
    S_ex = Param("m^2", default="S", min=0, doc="effective area of the exhaust paths (eq44)")

    def exhaust_conductance(self):
        return self.conductance(self.qn_ex, self.C_ex, self.S_ex)
