"""Flow laws of the pneumatic family (components/pneumatic/flow.py) against the closed
forms and tabulated numbers of docs/physics.md §Orifice flow and §Restrictions."""
import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from sepp_net.components.pneumatic import flow

K = 1.4
R = 287.0
T20 = 293.15


def f(x):
    return float(x)


# -- constants (docs/physics.md §Conventions, §Orifice flow) ---------------------------
def test_air_constants():
    assert flow.CP == pytest.approx(1004.5, rel=1e-12)
    assert flow.CV == pytest.approx(717.5, rel=1e-12)
    assert flow.R_CR == pytest.approx(0.528282, abs=1e-6)
    assert flow.PSI_MAX == pytest.approx(0.684731, abs=1e-6)
    assert flow.C0 == pytest.approx(0.040418, abs=1e-6)
    # C2 = sqrt(2k/(R(k-1))) = 0.156174 and Ck = C2/C0 = 3.8639 (docs/physics.md §Orifice flow)
    assert math.sqrt(2 * K / (R * (K - 1))) / flow.C0 == pytest.approx(3.8639, abs=1e-4)


# -- ψ(r), eq. (4.4) ----------------------------------------------------------------------
def test_psi_values_and_choke_clamp():
    assert f(flow.psi(1.0)) == pytest.approx(0.0, abs=1e-12)
    # hand values: ψ(0.8) = sqrt(7 (0.8^(10/7) - 0.8^(12/7)))
    assert f(flow.psi(0.8)) == pytest.approx(math.sqrt(7 * (0.8 ** (10 / 7) - 0.8 ** (12 / 7))),
                                            rel=1e-12)
    assert f(flow.psi(0.8)) == pytest.approx(0.56066, abs=1e-5)
    # tabulated in docs/physics.md §Orifice flow: ψ(0.999) = 0.044697, ψ(0.995) = 0.099732
    assert f(flow.psi(0.999)) == pytest.approx(0.044697, abs=1e-6)
    assert f(flow.psi(0.995)) == pytest.approx(0.099732, abs=1e-6)
    # the clamp: below r_cr the flow function is ψ_max (no decreasing branch)
    for r in (0.0, 0.1, 0.3, 0.5, flow.R_CR):
        assert f(flow.psi(r)) == pytest.approx(flow.PSI_MAX, rel=1e-12)
    # the unclamped branch would decrease below r_cr: the clamp must differ from it there
    assert f(flow._psi_sub(0.3)) < flow.PSI_MAX - 0.05
    # the maximum of the subsonic branch is at r_cr
    assert f(flow._psi_sub(flow.R_CR)) == pytest.approx(flow.PSI_MAX, rel=1e-9)


def test_normalized_flow_fig_4_6():
    """ṁ/ṁ_choked = ψ/ψ_max: 1 below r_cr, monotone decreasing to 0 at r = 1."""
    r = np.linspace(0.0, 1.0, 401)
    vals = np.array([f(flow.psi(x)) for x in r]) / flow.PSI_MAX
    assert np.all(np.diff(vals) <= 1e-15)
    assert vals[0] == pytest.approx(1.0) and vals[-1] == pytest.approx(0.0, abs=1e-12)


# -- ISO 6358 (docs/physics.md §Orifice flow) -----------------------------------------------------
def test_iso_bracket_values():
    assert f(flow.iso_bracket(0.3)) == 1.0
    assert f(flow.iso_bracket(1.0)) == pytest.approx(0.0, abs=1e-12)
    # b = 0.3, m = 0.6 at r = 0.8: w = 0.5/0.7, [1 - w²]^0.6
    w = 0.5 / 0.7
    assert f(flow.iso_bracket(0.8, 0.3, 0.6)) == pytest.approx((1 - w * w) ** 0.6, rel=1e-12)
    assert f(flow.iso_bracket(0.8, 0.3, 0.6)) == pytest.approx(0.65164, abs=1e-5)


def test_sonic_conductance_per_mm2():
    # C = 1.992e-9 m³/(s Pa) per mm² of S, i.e. C [dm³/(s bar)] ≈ 0.199 S [mm²]
    assert flow.sonic_conductance(1e-6) == pytest.approx(1.992e-9, rel=1e-3)
    assert flow.effective_area(flow.sonic_conductance(5e-6)) == pytest.approx(5e-6, rel=1e-12)


def test_iso_equals_eq44_within_0p3_percent():
    """b = 0.5283, m = 0.5, C from docs/physics.md: within 0.3 % of the choked flow for r < 0.99,
    max deviation 0.0015 near r ≈ 0.87 (docs/physics.md §Orifice flow)."""
    r = np.linspace(0.0, 0.99, 991)
    iso = np.array([f(flow.iso_bracket(x, 0.5283, 0.5)) for x in r])
    eq44 = np.array([f(flow.psi(x)) for x in r]) / flow.PSI_MAX
    dev = np.abs(iso - eq44)
    assert dev.max() < 0.003
    assert dev.max() == pytest.approx(0.0015, abs=2e-4)
    assert r[np.argmax(dev)] == pytest.approx(0.87, abs=0.02)
    # the same through the full mass-flow functions (regularised, T = T0)
    S = 0.72 * 7e-6
    C = flow.sonic_conductance(S)
    pu = 6e5
    m_ch = S * pu / math.sqrt(R * T20) * flow.PSI_MAX
    for rr in (0.2, 0.5, 0.6, 0.7, 0.8, 0.87, 0.9, 0.95, 0.98):
        m1 = f(flow.mdot_eq44(S, pu, T20, rr * pu, T20))
        m2 = f(flow.mdot_iso6358(C, pu, T20, rr * pu, T20, b=0.5283, m=0.5))
        assert abs(m1 - m2) < 0.003 * m_ch


def test_iso_mass_flow_closed_form():
    C, pu, Tu = 2e-8, 5e5, 320.0        # 2 dm³/(s bar)
    pd = 4e5
    w = (0.8 - 0.3) / 0.7
    expected = C * 1.185 * pu * math.sqrt(293.15 / Tu) * (1 - w * w) ** 0.5
    assert f(flow.mdot_iso6358(C, pu, Tu, pd, Tu, b=0.3, m=0.5)) == pytest.approx(expected,
                                                                                rel=1e-12)
    # choked (r < b): C ρ0 pu sqrt(T0/Tu)
    assert f(flow.mdot_iso6358(C, pu, Tu, 1e5, Tu, b=0.3)) == pytest.approx(
        C * 1.185 * pu * math.sqrt(293.15 / Tu), rel=1e-12)


# -- laminar blend (docs/physics.md §Orifice flow) ------------------------------------------------
@pytest.mark.parametrize("b_lam,fL,SL,a,c", [(0.999, 0.044697, 0.022325, 0.055884, -0.011186),
                                             (0.995, 0.099732, 0.049597, 0.124799, -0.025067)])
def test_blend_coefficients_table(b_lam, fL, SL, a, c):
    f_l, df_l = f(flow.psi(b_lam)), f(flow.dpsi_dr(b_lam))
    assert f_l == pytest.approx(fL, abs=1e-6)
    assert -df_l * (1 - b_lam) == pytest.approx(SL, abs=1e-6)
    aa, cc = flow.blend_coefficients(f_l, df_l, b_lam)
    assert aa == pytest.approx(a, abs=1e-6)
    assert cc == pytest.approx(c, abs=1e-6)


def _value_and_slopes(fun, r0, h=1e-7):
    left = (fun(r0) - fun(r0 - h)) / h
    right = (fun(r0 + h) - fun(r0)) / h
    return fun(r0 - 1e-13), fun(r0 + 1e-13), left, right


@pytest.mark.parametrize("law", ["eq44", "iso"])
@pytest.mark.parametrize("b_lam", [0.999, 0.995])
def test_blend_is_c1_at_b_lam(law, b_lam):
    if law == "eq44":
        def fun(r):
            return f(flow.psi_reg(r, b_lam))
    else:
        def fun(r):
            return f(flow.iso_reg(r, 0.5283, 0.5, b_lam))
    v_l, v_r, s_l, s_r = _value_and_slopes(fun, b_lam, h=1e-8)
    assert v_l == pytest.approx(v_r, rel=1e-9)
    assert s_l == pytest.approx(s_r, rel=2e-4)
    assert fun(1.0) == pytest.approx(0.0, abs=1e-15)
    # regularised slope at r = 1 is finite: -a/(1 - b_lam)
    slope_1 = (fun(1.0) - fun(1.0 - 1e-9)) / 1e-9
    assert np.isfinite(slope_1) and slope_1 < 0


def test_law_is_c1_at_r_cr():
    v_l, v_r, s_l, s_r = _value_and_slopes(lambda r: f(flow.psi_reg(r)), flow.R_CR, h=1e-6)
    assert v_l == pytest.approx(v_r, rel=1e-9)
    assert abs(s_l) < 1e-9 and abs(s_r) < 1e-2      # ψ has its maximum at r_cr: slope 0
    # ISO bracket at r = b: left slope 0, right slope 0 (sqrt(1 - w²) has zero slope at w=0)
    v_l, v_r, s_l, s_r = _value_and_slopes(lambda r: f(flow.iso_reg(r)), 0.5283, h=1e-6)
    assert v_l == pytest.approx(v_r, rel=1e-9)
    assert abs(s_l) < 1e-9 and abs(s_r) < 1e-2


def test_laminar_conductance_and_reverse_flow():
    """G = S a/((1-b_lam) sqrt(R T)) = 0.1927 s/m × S at 293 K, independent of p_u;
    ṁ(Δp) odd, and C¹ at Δp = 0 (docs/physics.md §Orifice flow)."""
    S = 5e-6
    G = flow.laminar_conductance(S, 293.0)
    assert G / S == pytest.approx(0.1927, abs=1e-4)
    for p in (2e5, 7e5):
        dp = 1e-3
        fwd = f(flow.mdot_eq44(S, p + dp, 293.0, p, 293.0)) / dp
        rev = f(flow.mdot_eq44(S, p - dp, 293.0, p, 293.0)) / -dp
        assert fwd == pytest.approx(G, rel=1e-6)
        assert rev == pytest.approx(G, rel=1e-6)
    assert f(flow.mdot_eq44(S, 3e5, 293.0, 3e5, 293.0)) == 0.0
    for pa, pb in [(7e5, 1e5), (3e5, 2.9e5), (1.2e5, 1.19999e5)]:
        m_ab = f(flow.mdot_eq44(S, pa, 300.0, pb, 300.0))
        m_ba = f(flow.mdot_eq44(S, pb, 300.0, pa, 300.0))
        assert m_ab > 0 and m_ba == pytest.approx(-m_ab, rel=1e-14)
        i_ab = f(flow.mdot_iso6358(1e-8, pa, 300.0, pb, 300.0))
        assert f(flow.mdot_iso6358(1e-8, pb, 300.0, pa, 300.0)) == pytest.approx(-i_ab, rel=1e-14)
    # reverse flow uses the upstream (b) temperature
    m = f(flow.mdot_eq44(S, 1e5, 300.0, 7e5, 350.0))
    assert m == pytest.approx(-S * 7e5 / math.sqrt(R * 350.0) * flow.PSI_MAX, rel=1e-12)


def test_choked_mass_flow_closed_form():
    # 0.82 × 7.30 mm² from 8 barA, 293.15 K into 1 atm: ṁ = S C0 pu/sqrt(Tu)
    S = 0.82 * 7.3e-6
    m = f(flow.mdot_eq44(S, 8e5, T20, 101325.0, T20))
    assert m == pytest.approx(S * flow.C0 * 8e5 / math.sqrt(T20), rel=1e-12)
    assert m == pytest.approx(0.0113, abs=1e-4)


# -- Perry Cd (docs/physics.md §Orifice flow) -----------------------------------------------------
def test_perry_cd_values():
    assert f(flow.perry_cd(0.0)) == pytest.approx(0.8414, abs=1e-4)
    assert f(flow.perry_cd(0.5283)) == pytest.approx(0.7374, abs=1e-4)
    assert f(flow.perry_cd(0.8)) == pytest.approx(0.6358, abs=1e-4)
    assert f(flow.perry_cd(1.0)) == pytest.approx(0.6001, abs=1e-4)
    A = 7e-6
    m = f(flow.mdot_eq44(A, 6e5, T20, 1e5, T20, perry=True))
    r = 1e5 / 6e5
    assert m == pytest.approx(f(flow.perry_cd(r)) * A * 6e5 / math.sqrt(R * T20) * flow.PSI_MAX,
                              rel=1e-12)


# -- enthalpy flow (docs/physics.md §Orifice flow) ------------------------------------------------
def test_upwind_enthalpy():
    assert f(flow.upwind_enthalpy(0.01, 300.0, 250.0, g_th=0.0)) == pytest.approx(
        0.01 * 1004.5 * 300.0)
    assert f(flow.upwind_enthalpy(-0.01, 300.0, 250.0, g_th=0.0)) == pytest.approx(
        -0.01 * 1004.5 * 250.0)
    # the conduction floor is tiny (1e-4 W/K for 5 mm²), zero for a plug, and odd in Ta - Tb
    g = flow.conduction(5e-6)
    assert g == pytest.approx(1e-4)
    assert flow.conduction(0.0) == 0.0
    assert f(flow.upwind_enthalpy(0.0, 300.0, 250.0, g)) == pytest.approx(g * 50.0)
    assert f(flow.upwind_enthalpy(0.0, 250.0, 300.0, g)) == pytest.approx(-g * 50.0)


# -- valve edge ramps (docs/physics.md §Valves) ---------------------------------------------------
def test_edge_opening_is_exact_at_the_ends_and_c1():
    eps = 1e-3
    assert f(flow.edge_opening(0.0, 0.0, eps)) == 0.0
    assert f(flow.edge_opening(-0.3, 0.0, eps)) == 0.0
    assert f(flow.edge_opening(1.0 - eps * math.log(2), 0.0, eps)) == 1.0
    assert f(flow.edge_opening(0.5, 0.0, eps)) == pytest.approx(0.5, abs=2e-3)
    # ABT: o_T = -0.05 opens 0.05/1.05 of the edge at s = 0
    assert f(flow.edge_opening(0.0, -0.05, eps)) == pytest.approx(0.05 / 1.05, abs=1e-3)
    zs = ca.SX.sym("z")
    fun = ca.Function("edge", [zs], [flow.edge_opening(zs, 0.0, eps)])
    z = np.linspace(-0.01, 1.01, 20001)
    y = np.array(fun(z[None, :])).ravel()
    dy = np.diff(y) / np.diff(z)
    assert np.all(dy >= -1e-12) and dy.max() < 1.01
    assert np.max(np.abs(np.diff(dy))) < 0.06      # slope changes gradually: C¹


# -- pipe (docs/physics.md §Restrictions) ---------------------------------------------------------
def test_pipe_laminar_hagen_poiseuille():
    D, L, mu = 0.006, 2.0, flow.MU_AIR
    pb = 2e5
    for dp in (1e-2, 1.0):
        m = f(flow.mdot_pipe(pb + dp, T20, pb, T20, L, D, mu=mu))
        rho = (pb + dp / 2) / (R * T20)
        assert m == pytest.approx(rho * math.pi * D ** 4 * dp / (128 * mu * L), rel=2e-3)
    # odd in Δp
    assert f(flow.mdot_pipe(pb, T20, pb + 500.0, T20, L, D)) == pytest.approx(
        -f(flow.mdot_pipe(pb + 500.0, T20, pb, T20, L, D)), rel=1e-12)


def test_pipe_turbulent_colebrook():
    """The explicit solution satisfies Colebrook with the isothermal line relation."""
    D, L, eps_r = 0.01, 3.0, 2e-5
    A = math.pi * D ** 2 / 4
    for pa, pb in [(1.3e5, 1.0e5), (7e5, 6.5e5), (3e5, 2.99e5)]:
        m = f(flow.mdot_pipe(pa, T20, pb, T20, L, D, roughness=eps_r))
        Re = m * D / (A * flow.MU_AIR)

        def resid(fr):
            return 1 / math.sqrt(fr) + 2 * math.log10(eps_r / D / 3.7 + 2.51 / (Re * math.sqrt(fr)))
        fr = brentq(resid, 1e-3, 0.2)
        # p_a² - p_b² = (ṁ/A)² R T f L/D  (no acceleration term)
        m_ref = A * math.sqrt((pa ** 2 - pb ** 2) / (R * T20 * fr * L / D))
        assert Re > 4000
        assert m == pytest.approx(m_ref, rel=5e-3)


def test_pipe_minor_losses_in_series():
    D, zeta = 0.01, 5.0
    A = math.pi * D ** 2 / 4
    pa, pb = 1.5e5, 1.2e5
    # a very short pipe: only the minor loss ρΔp = ζ ṁ²/(2A²) acts
    m = f(flow.mdot_pipe(pa, T20, pb, T20, 1e-6, D, zeta=zeta))
    Y = (pa ** 2 - pb ** 2) / (2 * R * T20)
    assert m == pytest.approx(A * math.sqrt(2 * Y / zeta), rel=1e-3)
