"""pneumatic.ButterflyValve: DN200 butterfly valve on an air line (docs/physics.md §Butterfly
valve and linkage)."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from sepp_net import smooth
from sepp_net.component import Param, Port, Var

from .accounts import Work
from . import flow
from .restrictions import Restriction

# Valmate split-shaft DN200 (8") Cv table (Valmate data sheet); 0° = seat-leakage floor,
# 0.1 % of the fully open Cv.
THETA_TABLE = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]
CV_TABLE = [3.25, 4.0, 148.0, 250.0, 420.0, 700.0, 1300.0, 1750.0, 2725.0, 3250.0]
# x_T: proposed default, linear from 0.55 at 10° to 0.25 at 90° (an assumption)
XT_TABLE = [0.55, 0.55, 0.5125, 0.475, 0.4375, 0.4, 0.3625, 0.325, 0.2875, 0.25]
AV_PER_CV = 2.4027e-5       # m²: Av (ṁ = Av sqrt(ρ Δp)) per US Cv [MSL]


def pchip_expr(x_table, y_table, xq):
    """Monotone cubic (PCHIP) interpolant of a table as a C¹ piecewise cubic in ``xq``.

    The slopes are computed once (scipy, Fritsch-Carlson/Fritsch-Butland) from the
    structural table; the result is an ``if_else`` chain of the local cubics, with linear
    extrapolation at the end slopes outside the table (so it stays C¹ everywhere).
    Works with floats or CasADi SX.
    """
    x = np.asarray(x_table, dtype=float)
    y = np.asarray(y_table, dtype=float)
    if x.ndim != 1 or x.shape != y.shape or len(x) < 2:
        raise ValueError(f"a table needs two equally long lists of at least 2 numbers, "
                         f"got {len(x)} and {len(y)}")
    if np.any(np.diff(x) <= 0):
        raise ValueError("the table's abscissae must be strictly increasing")
    from scipy.interpolate import PchipInterpolator   # slow import: only when used
    p = PchipInterpolator(x, y)
    dp = p.derivative()
    s0, sN = float(dp(x[0])), float(dp(x[-1]))
    expr = float(y[-1]) + sN * (xq - float(x[-1]))
    for i in reversed(range(len(x) - 1)):
        dx = xq - float(x[i])
        c3, c2, c1, c0 = (float(v) for v in p.c[:, i])
        cubic = ((c3 * dx + c2) * dx + c1) * dx + c0
        expr = ca.if_else(xq < float(x[i + 1]), cubic, expr)
    return ca.if_else(xq < float(x[0]), float(y[0]) + s0 * (xq - float(x[0])), expr)


class ButterflyValve(Restriction, type_name="pneumatic.ButterflyValve"):
    """Butterfly valve a <-> b with a disc angle from a rotational flange.

    Angle θ = flange.phi [rad] (0 closed, π/2 open), smoothly clamped to the table range;
    with the flange open (unconnected) θ = ``angle``. Cv(θ): PCHIP (monotone, C¹) on
    log Cv (``interp="log"``, default) or on Cv (``interp="linear"``) of the
    structural table ``cv_table`` at ``theta_table`` [deg] (default: Valmate DN200 with a
    0.1 % seat-leakage floor at 0°). Av = 2.4027e-5 Cv m².
    Note: near 10° the two differ a lot (Cv(11.7°) = 5.4 log, 12.4 linear; the table
    jumps 4 -> 148 between 10° and 20°), so a flow loop settles at a different angle.
    ``law="iec60534"`` (default, Modelica ValveCompressible):
    x = Δp/pu, x_s = min(x, Fγ x_T), Y = 1 - x_s/(3 Fγ x_T), ṁ = Av Y sqrt(ρu) regRoot(pu x_s),
    Fγ = k/1.4, x_T(θ) PCHIP of ``xt_table`` (proposed 0.55 at 10° -> 0.25 at 90°).
    ``law="orifice"``: thesis eq. (4.4) with S = Av/√2.
    Reverse flow by symmetry, upwind enthalpy.
    Torque (AWWA form): T_h = Ct D³ |Δp|, self-closing, so the valve exerts
    -T_h on the flange node (flange.tau = +T_h); 0 unless Ct > 0.
    Units: ṁ kg/s (a -> b), torque N m.
    """
    flange = Port("rotational", doc="disc shaft (phi = opening angle, rad)", required=False)
    theta_table = Param("deg", default=THETA_TABLE, structural=True,
                        doc="disc angles of the tables [deg]")
    cv_table = Param("1", default=CV_TABLE, structural=True,
                     doc="flow coefficient Cv [US gpm/psi^0.5] at theta_table (> 0)")
    xt_table = Param("1", default=XT_TABLE, structural=True,
                     doc="pressure differential ratio factor x_T at theta_table")
    law = Param(default="iec60534", structural=True, choices=("iec60534", "orifice"),
                doc="gas-flow law")
    interp = Param(default="log", structural=True, choices=("log", "linear"),
                   doc="PCHIP on log Cv (default) or on Cv itself")
    angle = Param("rad", default=math.pi / 2, doc="disc angle when the flange is not connected")
    D = Param("m", default=0.2, min=0, plausible=(1e-2, 5.0), min_open=True,
              doc="nominal diameter (torque)")
    Ct = Param("1", default=0.0, doc="hydrodynamic torque coefficient (self-closing if > 0)")
    dp_small = Param("Pa", default=100.0, min=0, min_open=True, delta=True,
                     doc="regularisation pressure drop of regRoot (iec60534)")
    theta = Var("deg", nominal=10.0, doc="disc angle used in the tables")
    Cv = Var("1", nominal=100.0, doc="flow coefficient")
    m_flow = Var("kg/s", nominal=0.1, start=0.0, doc="mass flow a -> b")
    torque = Var("N*m", nominal=10.0, start=0.0, doc="hydrodynamic (closing) torque")
    work = Work("flange.tau", "flange.w")

    def equations(self):
        th_tab = [float(v) for v in self.theta_table]
        cv_tab = [float(v) for v in self.cv_table]
        if len(cv_tab) != len(th_tab) or len(self.xt_table) != len(th_tab):
            raise ValueError(f"theta_table, cv_table and xt_table must have the same length "
                             f"({len(th_tab)}, {len(cv_tab)}, {len(self.xt_table)})")
        if min(cv_tab) <= 0:
            raise ValueError("cv_table values must be > 0 (log-Cv interpolation); "
                             "give a small seat-leakage Cv at the closed angle")
        if self.connected("flange"):
            phi = self.flange.phi
        else:
            phi = self.angle
            self.eq(self.flange.phi, self.angle)
            self.eq(self.flange.w, 0.0)
        theta = smooth.smooth_sat(phi * 180.0 / math.pi, th_tab[0], th_tab[-1], 0.05)
        if self.interp == "log":
            cv = ca.exp(pchip_expr(th_tab, np.log(cv_tab), theta))
        else:
            cv = ca.fmax(pchip_expr(th_tab, cv_tab, theta), 1e-9)
        Av = AV_PER_CV * cv
        a, b = self.a, self.b
        if self.law == "orifice":
            m = flow.mdot_eq44(Av / math.sqrt(2.0), a.p, a.T, b.p, b.T)
        else:
            xT = pchip_expr(th_tab, [float(v) for v in self.xt_table], theta)
            c = flow.KAPPA / 1.4 * xT
            dp_small = self.dp_small

            def mag(pu, Tu, r):
                x = 1.0 - r
                xs = ca.if_else(x < c, x, c)
                Y = 1.0 - xs / (3.0 * c)
                return Av * Y * ca.sqrt(pu / (flow.R_AIR * Tu)) * smooth.reg_root(pu * xs, dp_small)

            m = flow.two_way(a.p, a.T, b.p, b.T, mag)
        H = self.upwind(m, Av)
        dp = a.p - b.p
        T_h = self.Ct * self.D ** 3 * dp * ca.tanh(dp / self.dp_small)
        if self.connected("flange"):
            self.eq(self.flange.tau, T_h)       # (an open flange has tau = 0 already)
        self.eq(self.theta, theta)
        self.eq(self.Cv, cv)
        self.eq(self.m_flow, m)
        self.eq(self.torque, T_h)
        self.pass_through(m, H)
