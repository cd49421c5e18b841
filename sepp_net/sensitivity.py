"""Trajectory sensitivities d(output)(t) / d(parameter) from IDAS forward sensitivities.

Per segment between breakpoints IDAS integrates the forward sensitivities along the
directions ``(dx0/dθ, dz0/dθ, dp/dθ)`` of each parameter θ (the CasADi Jacobian of the
integrator in those directions, started from consistent derivatives, so no IDACalcIC is
needed), which carries ``S = dx/dθ`` forward; at t = 0 and after each restart the algebraic
variables follow by the implicit-function theorem, ``dz/dθ = -g_z⁻¹ (g_x dx/dθ + g_p
dp/dθ)``; an output ``y = h(t, x, z, p)`` then has ``dy/dθ = h_x S + h_z dz/dθ + h_p
dp/dθ``. ``dp/dθ`` is exact too (:meth:`Model.parameter_sensitivity`). A parameter that
moves a breakpoint (a step time) has no such derivative: that is an error.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .errors import NetlistError


@dataclass
class Sensitivity:
    """``values[name]`` (n_t) and ``jacobian[name]`` (n_t × len(wrt)) on ``time``."""
    time: np.ndarray
    wrt: list[str]
    values: dict[str, np.ndarray]
    jacobian: dict[str, np.ndarray]


def output_sensitivity(model, outputs: list[str], wrt: list[str], *, params: dict | None,
                       rtol: float, atol: float, **sim) -> Sensitivity:
    """d(outputs)/d(wrt) along a run of ``model`` (``sim``: ``t_end``, ``output_step``
    or ``t_grid`` as for :meth:`Model.simulate`). Use :meth:`Model.output_sensitivity`."""
    if model.events is not None:
        raise NetlistError("output sensitivities through discrete events are not supported "
                           "(the model has discrete states)", file=model.netlist.file,
                           hint="finite differences of two runs (sepp_net.analysis.sweep)")
    names = [model.dae.aliases.get(n, n) for n in outputs]
    unknown = [o for o, n in zip(outputs, names) if n not in model.dae.var_names]
    if unknown:
        raise NetlistError(f"unknown output '{unknown[0]}'", file=model.netlist.file,
                           hint="an output alias of the netlist or component.variable")
    res = model.simulate(params=params, rtol=rtol, atol=atol, **sim)   # grid and checks
    T = np.asarray(res.time)
    pvec = model.param_vector(params=params)
    sens = [model.parameter_sensitivity(w, params=params) for w in wrt]
    dp = np.column_stack([s for _, s in sens])
    _check_breakpoints(model, pvec, dp, wrt, float(T[-1]))
    # relative directions (dθ = |θ| per unit) keep the sensitivities of the size of the
    # states, which is what IDAS's error test on them expects
    scale = np.array([abs(v) if v != 0 else 1.0 for v, _ in sens])
    X, Z, SX, SZ = _trajectories(model, T, pvec, dp * scale, rtol, atol)
    SX = [s / scale for s in SX]
    SZ = [s / scale for s in SZ]
    index = [model.dae.var_names.index(n) for n in names]
    h = model.output_function.factory("h", ["i0", "i1", "i2", "i3"],
                                      ["o0", "jac:o0:i1", "jac:o0:i2", "jac:o0:i3"])
    values = {n: np.zeros(len(T)) for n in outputs}
    jac = {n: np.zeros((len(T), len(wrt))) for n in outputs}
    for k, t in enumerate(T):
        y, hx, hz, hp = (np.array(a) for a in h(t, X[:, k], Z[:, k], pvec))
        dy = hx @ SX[k] + (hz @ SZ[k] if SZ[k].size else 0.0) + hp @ dp
        for alias, i in zip(outputs, index):
            values[alias][k] = y[i, 0]
            jac[alias][k] = dy[i]
    return Sensitivity(T, list(wrt), values, jac)


def _check_breakpoints(model, pvec, dp, wrt, t_end):
    base = model.breakpoints(pvec, t_end)
    for j, name in enumerate(wrt):
        step = 1e-6 * max(1.0, float(np.max(np.abs(pvec[dp[:, j] != 0]), initial=1.0)))
        if model.breakpoints(pvec + step * dp[:, j], t_end) != base:
            raise NetlistError(f"'{name}' moves a discontinuity (a breakpoint of a source): "
                               "the output has no derivative with respect to it",
                               file=model.netlist.file,
                               hint="differentiate with respect to another parameter")


def _trajectories(model, T, pvec, dp, rtol, atol):
    """x, z and their sensitivities S_x[k] (nx × nθ), S_z[k] on the points T."""
    g = model.dae_function.factory("g", ["t", "x", "z", "p"],
                                   ["jac:alg:x", "jac:alg:z", "jac:alg:p"])
    f = model.dae_function.factory("f", ["t", "x", "z", "p"],
                                   ["ode", "jac:ode:x", "jac:ode:z", "jac:ode:p"])
    dx0 = model.x0_function.factory("dx0", ["i0"], ["jac:o0:i0"])

    def z_and_sz(t, x, sx, guess):
        z = model.consistent_z(t, x, pvec, guess=guess)
        if not model.nz:
            return z, np.zeros((0, dp.shape[1]))
        gx, gz, gp = (np.array(a) for a in g(t, x, z, pvec))
        return z, -np.linalg.solve(gz, gx @ sx + gp @ dp)

    x = model.initial_state(pvec)
    sx = np.array(dx0(pvec)) @ dp
    z, sz = z_and_sz(0.0, x, sx, None)
    X, Z, SX, SZ = [], [], [], []
    if T[0] <= 1e-12:
        X.append(x); Z.append(z); SX.append(sx); SZ.append(sz)
    t_end = float(T[-1])
    cuts = [0.0] + model.breakpoints(pvec, t_end) + [t_end]
    # z0 and its sensitivity are consistent already (solved above): no IDACalcIC
    opts = {"reltol": rtol, "abstol": atol, "calc_ic": False,
            "max_num_steps": 200000, "disable_internal_warnings": True}
    for ta, tb in zip(cuts[:-1], cuts[1:]):
        if ta > 0:                                   # a source jumped: z restarts
            z, sz = z_and_sz(ta, x, sx, z)
        seg = np.append(T[(T > ta + 1e-12) & (T < tb - 1e-12)], tb)
        keep = np.isclose(seg, T[np.searchsorted(T, seg).clip(max=len(T) - 1)], atol=1e-12)
        # IDAS starts from given derivatives (of x and of each sensitivity direction)
        xdot, fx, fz, fp = (np.array(a) for a in f(ta, x, z, pvec))
        sdot = fx @ sx + (fz @ sz if model.nz else 0.0) + fp @ dp
        F = ca.integrator("S", "idas", model.dae_function, ta, list(seg),
                          {**opts, "init_xdot": list(xdot.ravel()), "augmented_options": {
                              "init_xdot": list(np.concatenate([xdot.ravel(),
                                                                sdot.T.ravel()]))}})
        nx, nz = model.nx, model.nz
        # forward sensitivities along the consistent directions (sx, sz, dp) of each θ_j
        d = ca.MX.sym("d", dp.shape[1])
        r = F(x0=ca.DM(x) + ca.DM(sx) @ d, z0=ca.DM(z) + ca.DM(sz) @ d,
              p=ca.DM(pvec) + ca.DM(dp) @ d)
        J = ca.Function("J", [d], [r["xf"], r["zf"], ca.jacobian(ca.vec(r["xf"]), d),
                                   ca.jacobian(ca.vec(r["zf"]), d)])
        xf, zf, jx, jz = (np.array(a) for a in J(np.zeros(dp.shape[1])))
        for k in range(len(seg)):
            sxk = jx[k * nx:(k + 1) * nx]
            szk = jz[k * nz:(k + 1) * nz]
            if keep[k]:
                X.append(xf[:, k]); Z.append(zf[:, k]); SX.append(sxk); SZ.append(szk)
        x, z, sx, sz = xf[:, -1], zf[:, -1], sxk, szk
    return np.array(X).T, np.array(Z, dtype=float).reshape(len(Z), model.nz).T, SX, SZ
