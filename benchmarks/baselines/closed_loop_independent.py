"""The closed loop of ``netlists/closed_loop.yaml`` formulated independently, in CasADi SX + IDAS.

A second hand-written baseline, written from the laws of docs/physics.md (§Orifice flow,
§Volume, §Cylinder, §Valves, §Mechanical laws, §Signal blocks and PID) and the SEPP thesis
§4.7 / §5.4, not from the component code and not from ``closed_loop_casadi.py``:

* each chamber's states are its gas **mass m and internal energy U** (not p and T):
  ṁ = Σṁ_in, U̇ = ΣḢ_in + Q̇ - p V̇, with p = (κ-1) U / V and T = U / (m c_v) read off;
  the first law and continuity are then literally the state equations;
* the orifice law eq. (4.4) is written as ṁ = Cd A p_u sqrt(2κ/((κ-1) R T_u)) φ(r) with
  φ(r) = sqrt(r^(2/κ) - r^((κ+1)/κ)) clamped at its maximum below r_cr, and the laminar
  cubic above b_lam fitted numerically (value and slope of φ at b_lam, in floats);
* the valve's metering edges are one C¹ opening function of the saturated spool position
  written as an explicit piecewise quadratic;
* every number of the scenario is a float folded at build time; only ``kp`` and the step
  height are parameters ``p`` (what someone writing this model for a gain sweep would do);
  the PID's I and D parts (ki = kd = 0), leakage and Coulomb friction (both 0) are left out.

Same parameters as netlists/closed_loop.yaml; 8 states: xs, vs, mA, UA, mB, UB, x, v.
:func:`observed` gives (x, pA, pB) on the grid, to compare with sepp-net's trajectory.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

R, KAPPA = 287.0, 1.4
CV = R / (KAPPA - 1.0)
CP = KAPPA * CV
P_ATM, T_ATM = 101325.0, 293.15

# netlists/closed_loop.yaml (and the library defaults it relies on)
P_S, T_S = 7e5, 293.15                         # supply
A_MAX, CD, F_N, ZETA, U_MAX = 7e-6, 0.72, 80.0, 0.8, 10.0
A_LEAK, B_LAM, EPS_EDGE = 1e-10, 0.999, 1e-3   # valve leakage area, laminar blend, edge corner
G_FLOOR = 20.0                                 # conduction floor [W/(K m²)] per m² of edge area
BORE, ROD, STROKE, V0_A, V0_B = 0.1, 0.05, 0.4, 50e-6, 50e-6
H_WALL, T_WALL, B_VISC = 50.0, 293.15, 75.0
K_STOP, C_STOP, X_EPS = 1e7, 2e4, 1e-5
MASS, K_SPRING, F_LOAD = 25.0, 1000.0, -2000.0
K_TRANS, Y_LIM = 25.0, 10.0
PARAMS = {"kp": 5.0, "u_ref": 10.0}

A_A = math.pi * BORE ** 2 / 4
A_B = math.pi * (BORE ** 2 - ROD ** 2) / 4
STATE_NAMES = ["xs", "vs", "mA", "UA", "mB", "UB", "x", "v"]


def _initial_state() -> np.ndarray:
    """At rest at x = 0, both chambers at p_atm and T_atm: m = pV/(RT), U = pV/(κ-1)."""
    va, vb = V0_A, V0_B + A_B * STROKE
    return np.array([0.0, 0.0, P_ATM * va / (R * T_ATM), P_ATM * va / (KAPPA - 1),
                     P_ATM * vb / (R * T_ATM), P_ATM * vb / (KAPPA - 1), 0.0, 0.0])


X0 = _initial_state()
NOMINAL = np.array([1.0, 100.0, 1e-4, 10.0, 1e-4, 10.0, 0.1, 0.1])


# -- the flow law ----------------------------------------------------------------------
R_CRIT = (2 / (KAPPA + 1)) ** (KAPPA / (KAPPA - 1))


def _phi_float(r: float) -> float:
    return math.sqrt(r ** (2 / KAPPA) - r ** ((KAPPA + 1) / KAPPA))


PHI_MAX = _phi_float(R_CRIT)
_H = 1e-7 * (1 - B_LAM)
_PHI_B = _phi_float(B_LAM)
_DPHI_B = (_phi_float(B_LAM + _H) - _phi_float(B_LAM - _H)) / (2 * _H)   # dφ/dr at b_lam
# cubic in y = (1 - r)/(1 - b_lam): φ = c1 y + c3 y³ with φ(1) = 0, value and slope at y = 1
_S = -_DPHI_B * (1 - B_LAM)                    # dφ/dy at y = 1
C3 = (_S - _PHI_B) / 2
C1 = _PHI_B - C3
FLOW_K = math.sqrt(2 * KAPPA / ((KAPPA - 1) * R))


def phi(r):
    """Flow function of eq. (4.4) without its constant: choked plateau, subsonic branch,
    laminar cubic above b_lam (zero and linear in Δp at r = 1)."""
    sub = ca.sqrt(ca.fmax(r ** (2 / KAPPA) - r ** ((KAPPA + 1) / KAPPA), 0.0))
    y = (1 - r) / (1 - B_LAM)
    return ca.if_else(r <= R_CRIT, PHI_MAX, ca.if_else(r < B_LAM, sub, C1 * y + C3 * y ** 3))


def edge_flow(area, p1, T1, p2, T2):
    """(mass flow 1 -> 2, enthalpy flow 1 -> 2) through one metering edge of area ``area``:
    upstream state by the sign of Δp, the upstream stagnation enthalpy carried, plus the
    conduction floor G_FLOOR·area·(T1 - T2)."""
    forward = p1 >= p2
    p_up, p_dn = ca.if_else(forward, p1, p2), ca.if_else(forward, p2, p1)
    T_up = ca.if_else(forward, T1, T2)
    r = ca.fmin(p_dn / p_up, 1.0)
    mag = CD * area * p_up * FLOW_K / ca.sqrt(T_up) * phi(r)
    mdot = ca.if_else(forward, mag, -mag)
    return mdot, mdot * CP * T_up + G_FLOOR * area * (T1 - T2)


# -- smooth corners ------------------------------------------------------------------------
def soft_clip(a, lo, hi, w):
    """C^∞ clip of a to [lo, hi] with corners of width w (log-sum-exp on each side)."""
    def splus(z):
        return ca.fmax(z, 0) + w * ca.log1p(ca.exp(-ca.fabs(z) / w))
    return lo + splus(a - lo) - splus(a - hi)


def edge_open(s):
    """Fraction open of a critical-centre edge at the saturated spool position s ∈ [-1, 1]:
    a linear opening with quadratic corners of width EPS_EDGE, exactly 0 for s ≤ 0 and 1 at
    full stroke (docs/physics.md §Valves)."""
    e = EPS_EDGE
    z = s * (1 + 2 * e)
    return ca.if_else(z <= 0, 0.0,
           ca.if_else(z < e, z * z / (2 * e),
           ca.if_else(z <= 1, z - e / 2,
           ca.if_else(z < 1 + e, z - e / 2 - (z - 1) ** 2 / (2 * e), 1.0))))


def stop(pen, pen_rate):
    """Penalty end stop (docs/physics.md §Mechanical laws): smoothstep gate over X_EPS times a
    spring-damper that only pushes (softplus corner K_STOP·X_EPS)."""
    g = ca.fmin(ca.fmax(pen / X_EPS, 0.0), 1.0)
    f = K_STOP * pen + C_STOP * pen_rate
    w = K_STOP * X_EPS
    return g * g * (3 - 2 * g) * (ca.fmax(f, 0) + w * ca.log1p(ca.exp(-ca.fabs(f) / w)))


# -- the model -------------------------------------------------------------------------------
def chamber(m, U, V, dV, mdot_in, H_in, wall_area):
    """(p, T, ṁ, U̇) of a chamber from its mass and internal energy."""
    p = (KAPPA - 1) * U / V
    T = U / (m * CV)
    Q = H_WALL * wall_area * (T_WALL - T)
    return p, T, mdot_in, H_in + Q - p * dV


def rhs(x, kp, u_ref):
    xs, vs, mA, UA, mB, UB, xp, v = (x[i] for i in range(8))
    VA, VB = V0_A + A_A * xp, V0_B + A_B * (STROKE - xp)
    dVA, dVB = A_A * v, -A_B * v
    pA, TA = (KAPPA - 1) * UA / VA, UA / (mA * CV)
    pB, TB = (KAPPA - 1) * UB / VB, UB / (mB * CV)
    u = soft_clip(kp * (u_ref - K_TRANS * xp), -Y_LIM, Y_LIM, 2e-3 * Y_LIM)
    w = 2 * math.pi * F_N
    s = soft_clip(xs, -1.0, 1.0, EPS_EDGE)
    a_pos = A_MAX * edge_open(s) + A_LEAK       # P->A and B->T
    a_neg = A_MAX * edge_open(-s) + A_LEAK      # P->B and A->T
    m_pa, h_pa = edge_flow(a_pos, P_S, T_S, pA, TA)
    m_at, h_at = edge_flow(a_neg, pA, TA, P_ATM, T_ATM)
    m_pb, h_pb = edge_flow(a_neg, P_S, T_S, pB, TB)
    m_bt, h_bt = edge_flow(a_pos, pB, TB, P_ATM, T_ATM)
    wall_A = 2 * A_A + math.pi * BORE * VA / A_A
    wall_B = 2 * A_B + math.pi * BORE * VB / A_B
    _, _, dmA, dUA = chamber(mA, UA, VA, dVA, m_pa - m_at, h_pa - h_at, wall_A)
    _, _, dmB, dUB = chamber(mB, UB, VB, dVB, m_pb - m_bt, h_pb - h_bt, wall_B)
    F = (pA * A_A - pB * A_B - P_ATM * (A_A - A_B) - B_VISC * v - K_SPRING * xp + F_LOAD
         + stop(-xp, -v) - stop(xp - STROKE, v))
    return ca.vertcat(vs, w * w * (u / U_MAX - xs) - 2 * ZETA * w * vs, dmA, dUA, dmB, dUB,
                      v, F / MASS)


def dae():
    x, p = ca.SX.sym("x", 8), ca.SX.sym("p", 2)
    return {"x": x, "p": p, "ode": rhs(x, p[0], p[1])}


def p_default() -> np.ndarray:
    return np.array([PARAMS["kp"], PARAMS["u_ref"]])


def n_instructions() -> int:
    d = dae()
    return ca.Function("f", [d["x"], d["p"]], [d["ode"]]).n_instructions()


def integrator(grid, rtol=1e-6, atol=1e-6, **extra):
    """One IDAS integrator over the whole grid; abstol scaled by NOMINAL as sepp-net scales
    by its states' nominal values."""
    opts = {"reltol": rtol, "abstolv": list(atol * NOMINAL), "max_num_steps": 200000,
            "calc_ic": True, "disable_internal_warnings": True, **extra}
    return ca.integrator("independent", "idas", dae(), float(grid[0]), list(grid), opts)


def observed(X: np.ndarray) -> dict[str, np.ndarray]:
    """x [m], pA, pB [Pa] from the states (columns = time)."""
    xp = X[6]
    VA, VB = V0_A + A_A * xp, V0_B + A_B * (STROKE - xp)
    return {"x": xp, "pA": (KAPPA - 1) * X[3] / VA, "pB": (KAPPA - 1) * X[5] / VB}


def simulate(t_end=10.0, dt=1e-3, **kw):
    """(grid, states [8 x n]) of the 10 s step response on the output grid."""
    grid = np.arange(int(round(t_end / dt)) + 1) * dt
    F = integrator(grid, **kw)
    return grid, np.array(F(x0=X0, p=p_default())["xf"])


if __name__ == "__main__":
    import time
    t0 = time.perf_counter()
    grid, X = simulate()
    print(f"independent CasADi: {time.perf_counter() - t0:.3f} s, x(10 s) = {X[6, -1]:.6f} m")
