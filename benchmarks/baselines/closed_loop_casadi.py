"""The closed loop of ``netlists/closed_loop.yaml`` written by hand in CasADi SX + IDAS.

Written directly from the physics (docs/physics.md §Orifice flow to §Valves; SEPP thesis §5.4),
mirroring the equations of the library components term by term, so that a benchmark can
compare sepp-net against "what an expert would type": no netlist, no connection sets,
no alias elimination, one ``ca.integrator`` over the whole 1 ms grid.

What a person writing by hand does differently from the compiled netlist:

* terms that vanish for this scenario are left out (cylinder leakage K_leak = 0, Coulomb /
  Stribeck friction 0, the PID's I and D parts with ki = kd = 0, so 8 states, not 10);
* every physical constant is a float, folded at build time; only ``kp`` (and the step
  height) are parameters ``p``. ``symbolic=True`` instead makes every constant an entry
  of ``p`` (as sepp-net does: parameters are symbols, one compiled model per sweep), which
  isolates the cost of symbolic parameters from the cost of the network layer.

States (SI): xs, vs (spool), pA, TA, pB, TB (chambers), x, v (piston + load mass).
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

# -- air and scenario S2 (thesis §5.4) ----------------------------------------------------
R = 287.0
K = 1.4
CP = K * R / (K - 1.0)
P_ATM = 101325.0
T_ATM = 293.15

S2 = {
    "kp": 5.0, "u_ref": 10.0,                                 # P controller, 10 V step at t = 0
    "p_s": 7e5, "T_s": 293.15,                                # supply
    "area": 7e-6, "cd": 0.72, "f_n": 80.0, "zeta": 0.8, "u_max": 10.0,   # valve
    "leak": 1e-10, "b_lam": 0.999, "eps_valve": 1e-3,
    "D": 0.1, "d": 0.05, "L": 0.4, "V0_A": 50e-6, "V0_B": 50e-6,       # cylinder
    "h": 50.0, "T_wall": 293.15, "b_visc": 75.0,
    "k_stop": 1e7, "c_stop": 2e4, "x_eps": 1e-5,
    "M": 25.0, "k_spring": 1000.0, "F_load": 2000.0,          # load (opposes extension)
    "k_trans": 25.0, "y_lim": 10.0,                           # transducer 25 V/m, ±10 V clamp
}
STATE_NAMES = ["valve.xs", "valve.vs", "cylinder.pA", "cylinder.TA", "cylinder.pB",
               "cylinder.TB", "mass.x", "mass.v"]
NOMINAL = np.array([1.0, 100.0, 1e5, 300.0, 1e5, 300.0, 0.1, 0.1])
X0 = np.array([0.0, 0.0, P_ATM, 293.15, P_ATM, 293.15, 0.0, 0.0])


# -- the laws (docs/physics.md §Orifice flow, §Valves) --------------------------------
def softplus(a, eps):
    return eps * ca.log1p(ca.exp(-ca.fabs(a) / eps)) + ca.fmax(a, 0)


def smooth_sat(a, lo, hi, eps):
    return lo + softplus(a - lo, eps) - softplus(a - hi, eps)


def psi_sub(r):
    r = ca.fmax(r, 1e-12)
    return ca.sqrt(ca.fmax(2 * K / (K - 1) * (r ** (2 / K) - r ** ((K + 1) / K)), 1e-300))


def psi(r):
    r_cr = (2 / (K + 1)) ** (K / (K - 1))
    return ca.if_else(r <= r_cr, math.sqrt(K * (2 / (K + 1)) ** ((K + 1) / (K - 1))), psi_sub(r))


def dpsi(r):
    r_cr = (2 / (K + 1)) ** (K / (K - 1))
    num = K / (K - 1) * (2 / K * r ** (2 / K - 1) - (K + 1) / K * r ** (1 / K))
    return ca.if_else(r <= r_cr, 0.0, num / psi_sub(r))


def psi_reg(r, b_lam):
    """ψ with the C¹ cubic blend a y + c y³ above b_lam (docs/physics.md §Orifice flow)."""
    f_l, s_l = psi(b_lam), -dpsi(b_lam) * (1 - b_lam)
    a, c = 0.5 * (3 * f_l - s_l), 0.5 * (s_l - f_l)
    y = (1 - r) / (1 - b_lam)
    return ca.if_else(r > b_lam, a * y + c * y ** 3, psi(r))


def orifice(S, pa, Ta, pb, Tb, b_lam):
    """Signed mass flow a -> b of thesis eq. (4.4), upstream port by the sign of Δp."""
    fwd = pa >= pb
    pu = ca.fmax(ca.if_else(fwd, pa, pb), 1.0)
    pd = ca.if_else(fwd, pb, pa)
    Tu = ca.fmax(ca.if_else(fwd, Ta, Tb), 1.0)
    r = ca.fmin(ca.fmax(pd / pu, 0.0), 1.0)
    m = S * pu / ca.sqrt(R * Tu) * psi_reg(r, b_lam)
    return ca.if_else(fwd, m, -m)


def enthalpy(m, Ta, Tb, area):
    """Upwind enthalpy flow a -> b plus the library's conduction floor 20 W/(K m²)·area."""
    return m * CP * ca.if_else(m >= 0, Ta, Tb) + 20.0 * area * (Ta - Tb)


def ramp(z, eps):
    return ca.if_else(z <= 0, 0.0, ca.if_else(z < eps, z * z / (2 * eps), z - 0.5 * eps))


def opening(z, eps):
    """Critical-centre edge: C¹ sat((z)(1 + 2 eps)) to [0, 1] (docs/physics.md §Valves)."""
    zz = z * (1 + 2 * eps)
    return ramp(zz, eps) - ramp(zz - 1, eps)


def stop_force(delta, ddelta, k, c, x_eps):
    """The library's contact law: a C¹ gate over the first x_eps times a softplus max."""
    s = ca.fmin(ca.fmax(delta / x_eps, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s) * softplus(k * delta + c * ddelta, k * x_eps)


def rhs(t, x, P):
    """der(x) of the closed loop; P maps names to floats or SX symbols."""
    xs, vs, pA, TA, pB, TB, xp, v = (x[i] for i in range(8))
    # controller: u = sat(kp (ref - 25 x)), ±10 V, corner 1e-3 of the span
    u = smooth_sat(P["kp"] * (P["u_ref"] - P["k_trans"] * xp), -P["y_lim"], P["y_lim"],
                   1e-3 * 2 * P["y_lim"])
    # spool, order 2
    wn = 2 * math.pi * P["f_n"]
    dxs = vs
    dvs = wn * wn * (u / P["u_max"] - xs) - 2 * P["zeta"] * wn * vs
    s = smooth_sat(xs, -1.0, 1.0, P["eps_valve"])
    A_PA = P["area"] * opening(s, P["eps_valve"]) + P["leak"]
    A_BT = A_PA
    A_PB = P["area"] * opening(-s, P["eps_valve"]) + P["leak"]
    A_AT = A_PB
    S, bl = P["cd"], P["b_lam"]
    m_PA = orifice(S * A_PA, P["p_s"], P["T_s"], pA, TA, bl)
    m_AT = orifice(S * A_AT, pA, TA, P_ATM, T_ATM, bl)
    m_PB = orifice(S * A_PB, P["p_s"], P["T_s"], pB, TB, bl)
    m_BT = orifice(S * A_BT, pB, TB, P_ATM, T_ATM, bl)
    H_PA = enthalpy(m_PA, P["T_s"], TA, A_PA)
    H_AT = enthalpy(m_AT, TA, T_ATM, A_AT)
    H_PB = enthalpy(m_PB, P["T_s"], TB, A_PB)
    H_BT = enthalpy(m_BT, TB, T_ATM, A_BT)
    # cylinder chambers (docs/physics.md §Volume) with wall heat exchange
    D, L = P["D"], P["L"]
    AA = math.pi * D ** 2 / 4
    AB = math.pi * (D ** 2 - P["d"] ** 2) / 4
    VA = ca.fmax(P["V0_A"] + AA * xp, 1e-3 * P["V0_A"])
    VB = ca.fmax(P["V0_B"] + AB * (L - xp), 1e-3 * P["V0_B"])
    QA = P["h"] * (2 * AA + math.pi * D * VA / AA) * (P["T_wall"] - TA)
    QB = P["h"] * (2 * AB + math.pi * D * VB / AB) * (P["T_wall"] - TB)
    mA, HA, dVA = m_PA - m_AT, H_PA - H_AT, AA * v
    mB, HB, dVB = m_PB - m_BT, H_PB - H_BT, -AB * v
    dpA = ((K - 1) * (HA + QA) - K * pA * dVA) / VA
    dTA = TA / (pA * VA) * ((K - 1) * HA - R * TA * mA + (K - 1) * (QA - pA * dVA))
    dpB = ((K - 1) * (HB + QB) - K * pB * dVB) / VB
    dTB = TB / (pB * VB) * ((K - 1) * HB - R * TB * mB + (K - 1) * (QB - pB * dVB))
    # piston + load: pressure force, viscous friction, end stops, spring, constant load
    F_p = pA * AA - pB * AB - P_ATM * (AA - AB)
    F_s = (stop_force(-xp, -v, P["k_stop"], P["c_stop"], P["x_eps"])
           - stop_force(xp - L, v, P["k_stop"], P["c_stop"], P["x_eps"]))
    dv = (F_p - P["b_visc"] * v + F_s - P["k_spring"] * xp - P["F_load"]) / P["M"]
    return ca.vertcat(dxs, dvs, dpA, dTA, dpB, dTB, v, dv)


def build(symbolic: bool = False, params=("kp", "u_ref")):
    """(dae dict, names of p, default p). ``symbolic``: every constant of S2 is in p."""
    names = list(S2) if symbolic else list(params)
    p = ca.SX.sym("p", len(names))
    P = dict(S2)
    P.update({n: p[i] for i, n in enumerate(names)})
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", 8)
    return {"t": t, "x": x, "p": p, "ode": rhs(t, x, P)}, names, np.array([S2[n] for n in names])


def n_instructions(symbolic: bool = False) -> int:
    """SX instructions of der(x) (to compare with the compiled model's DAE function)."""
    dae, _, _ = build(symbolic)
    return ca.Function("f", [dae["t"], dae["x"], dae["p"]], [dae["ode"]]).n_instructions()


def integrator(grid, rtol=1e-6, atol=1e-6, symbolic=False, **extra):
    """One IDAS integrator over the whole grid (tolerances scaled as sepp-net scales them)."""
    dae, names, p0 = build(symbolic)
    opts = {"reltol": rtol, "abstolv": list(atol * NOMINAL), "max_num_steps": 200000,
            "calc_ic": True, "disable_internal_warnings": True, **extra}
    return ca.integrator("hand", "idas", dae, float(grid[0]), list(grid), opts), p0


def simulate(t_end=10.0, dt=1e-3, kp=5.0, **kw):
    grid = np.arange(int(round(t_end / dt)) + 1) * dt
    F, p0 = integrator(grid, **kw)
    p0[0] = kp
    return grid, np.array(F(x0=X0, p=p0)["xf"])


if __name__ == "__main__":
    import time
    t0 = time.perf_counter()
    grid, X = simulate()
    print(f"hand CasADi: {time.perf_counter() - t0:.3f} s, x(10 s) = {X[6, -1]:.6f} m")
