"""The closed loop of ``netlists/closed_loop.yaml`` in plain Python/numpy for scipy's solve_ivp.

The same equations as ``closed_loop_casadi.py`` (and as the library components), written
the way a Python user would: scalar ``math`` calls and ``if`` statements in one right-hand
side function (the fastest pure-Python form; numpy ufuncs on scalars are about 2x slower). Jacobians by finite differences (solve_ivp's default).
"""
from __future__ import annotations

import math

import numpy as np

from .closed_loop_casadi import CP, K, NOMINAL, P_ATM, R, S2, T_ATM, X0

R_CR = (2 / (K + 1)) ** (K / (K - 1))
PSI_MAX = math.sqrt(K * (2 / (K + 1)) ** ((K + 1) / (K - 1)))


def softplus(a, eps):
    return eps * math.log1p(math.exp(-abs(a) / eps)) + max(a, 0.0)


def smooth_sat(a, lo, hi, eps):
    return lo + softplus(a - lo, eps) - softplus(a - hi, eps)


def psi_sub(r):
    r = max(r, 1e-12)
    return math.sqrt(max(2 * K / (K - 1) * (r ** (2 / K) - r ** ((K + 1) / K)), 1e-300))


def psi(r):
    return PSI_MAX if r <= R_CR else psi_sub(r)


def dpsi(r):
    if r <= R_CR:
        return 0.0
    return K / (K - 1) * (2 / K * r ** (2 / K - 1) - (K + 1) / K * r ** (1 / K)) / psi_sub(r)


def blend(b_lam):
    f_l, s_l = psi(b_lam), -dpsi(b_lam) * (1 - b_lam)
    return 0.5 * (3 * f_l - s_l), 0.5 * (s_l - f_l)


A_BL, C_BL = blend(S2["b_lam"])


def psi_reg(r, b_lam):
    if r > b_lam:
        y = (1 - r) / (1 - b_lam)
        return A_BL * y + C_BL * y ** 3
    return psi(r)


def orifice(S, pa, Ta, pb, Tb, b_lam):
    if pa >= pb:
        pu, pd, Tu, sgn = max(pa, 1.0), pb, max(Ta, 1.0), 1.0
    else:
        pu, pd, Tu, sgn = max(pb, 1.0), pa, max(Tb, 1.0), -1.0
    r = min(max(pd / pu, 0.0), 1.0)
    return sgn * S * pu / math.sqrt(R * Tu) * psi_reg(r, b_lam)


def enthalpy(m, Ta, Tb, area):
    return m * CP * (Ta if m >= 0 else Tb) + 20.0 * area * (Ta - Tb)


def ramp(z, eps):
    if z <= 0:
        return 0.0
    return z * z / (2 * eps) if z < eps else z - 0.5 * eps


def opening(z, eps):
    zz = z * (1 + 2 * eps)
    return ramp(zz, eps) - ramp(zz - 1, eps)


def stop_force(delta, ddelta, k, c, x_eps):
    """The library's contact law: a C¹ gate over the first x_eps times a softplus max."""
    s = min(max(delta / x_eps, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s) * softplus(k * delta + c * ddelta, k * x_eps)


def make_rhs(P=S2):
    """rhs(t, x) for solve_ivp with the parameters of ``P`` bound as Python floats."""
    kp, u_ref, k_tr, y_lim = P["kp"], P["u_ref"], P["k_trans"], P["y_lim"]
    wn = 2 * math.pi * P["f_n"]
    zeta, u_max, eps_v = P["zeta"], P["u_max"], P["eps_valve"]
    area, leak, cd, bl, p_s, T_s = P["area"], P["leak"], P["cd"], P["b_lam"], P["p_s"], P["T_s"]
    D, L, V0A, V0B = P["D"], P["L"], P["V0_A"], P["V0_B"]
    h, T_wall = P["h"], P["T_wall"]
    AA = math.pi * D ** 2 / 4
    AB = math.pi * (D ** 2 - P["d"] ** 2) / 4
    k_st, c_st, x_eps = P["k_stop"], P["c_stop"], P["x_eps"]
    b_visc, M, k_sp, F_load = P["b_visc"], P["M"], P["k_spring"], P["F_load"]

    def rhs(t, x):
        xs, vs, pA, TA, pB, TB, xp, v = x
        u = smooth_sat(kp * (u_ref - k_tr * xp), -y_lim, y_lim, 1e-3 * 2 * y_lim)
        dvs = wn * wn * (u / u_max - xs) - 2 * zeta * wn * vs
        s = smooth_sat(xs, -1.0, 1.0, eps_v)
        A_PA = area * opening(s, eps_v) + leak
        A_PB = area * opening(-s, eps_v) + leak
        A_AT, A_BT = A_PB, A_PA
        m_PA = orifice(cd * A_PA, p_s, T_s, pA, TA, bl)
        m_AT = orifice(cd * A_AT, pA, TA, P_ATM, T_ATM, bl)
        m_PB = orifice(cd * A_PB, p_s, T_s, pB, TB, bl)
        m_BT = orifice(cd * A_BT, pB, TB, P_ATM, T_ATM, bl)
        HA = enthalpy(m_PA, T_s, TA, A_PA) - enthalpy(m_AT, TA, T_ATM, A_AT)
        HB = enthalpy(m_PB, T_s, TB, A_PB) - enthalpy(m_BT, TB, T_ATM, A_BT)
        mA, mB = m_PA - m_AT, m_PB - m_BT
        VA = max(V0A + AA * xp, 1e-3 * V0A)
        VB = max(V0B + AB * (L - xp), 1e-3 * V0B)
        QA = h * (2 * AA + math.pi * D * VA / AA) * (T_wall - TA)
        QB = h * (2 * AB + math.pi * D * VB / AB) * (T_wall - TB)
        dVA, dVB = AA * v, -AB * v
        dpA = ((K - 1) * (HA + QA) - K * pA * dVA) / VA
        dTA = TA / (pA * VA) * ((K - 1) * HA - R * TA * mA + (K - 1) * (QA - pA * dVA))
        dpB = ((K - 1) * (HB + QB) - K * pB * dVB) / VB
        dTB = TB / (pB * VB) * ((K - 1) * HB - R * TB * mB + (K - 1) * (QB - pB * dVB))
        F_p = pA * AA - pB * AB - P_ATM * (AA - AB)
        F_s = (stop_force(-xp, -v, k_st, c_st, x_eps)
               - stop_force(xp - L, v, k_st, c_st, x_eps))
        dv = (F_p - b_visc * v + F_s - k_sp * xp - F_load) / M
        return np.array([vs, dvs, dpA, dTA, dpB, dTB, v, dv])

    return rhs


def simulate(method="LSODA", t_end=10.0, dt=1e-3, rtol=1e-6, atol=1e-6, P=S2):
    """solve_ivp on the 1 ms grid; atol scaled per state as in sepp-net. Returns (t, X, sol)."""
    from scipy.integrate import solve_ivp
    grid = np.arange(int(round(t_end / dt)) + 1) * dt
    sol = solve_ivp(make_rhs(P), (0.0, grid[-1]), X0, method=method, t_eval=grid,
                    rtol=rtol, atol=atol * NOMINAL)
    return grid, sol.y, sol
