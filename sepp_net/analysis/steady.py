"""Operating points: a consistent equilibrium ``0 = ode(t, x, z, p)``, ``0 = alg(t, x, z, p)``.

Time-dependent sources are frozen at ``t`` (default: the end of the netlist's simulation,
i.e. after its steps). States and algebraic variables are solved for together, scaled by
their nominal values, in up to three stages:

1. Newton (``ca.rootfinder("newton")``) from the model's start values, then a damped
   Newton with least-squares steps from the same start;
2. if neither converges, a pseudo-transient: the DAE with time frozen is integrated by
   IDAS over growing horizons (1 ms, 10 ms ... ``horizon``) and both Newtons are retried
   from the end of each horizon once the rates are small;
3. the damped Newton from the end of the longest horizon.

States whose rate is identically zero at the point (an integrator with zero gain, a
conserved quantity) keep their value: of a family of equilibria the damped Newton
returns the member reached from the start values. Solutions with a non-positive
pressure or temperature state are rejected as unphysical.

A point counts as steady when every state rate is below ``tol`` in units of its nominal
value per second and every algebraic residual is below ``tol`` (rows scaled by their
Jacobian). Otherwise :class:`~sepp_net.SolverError` names the largest residuals.
"""
from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import SolverError, unknown_name
from ..result import pandas
from ..simulate import Model
from ._common import operating_time

_SOLVERS: "weakref.WeakKeyDictionary[Model, _Solver]" = weakref.WeakKeyDictionary()


@dataclass
class OperatingPoint:
    """An equilibrium: time ``t`` at which sources were frozen, states ``x``, algebraic
    variables ``z``, parameter vector ``p``; ``values`` of every variable and alias
    (``op["x"]``, ``op["cylinder.A.p"]``); ``method`` says how it was found; ``rate`` is
    the largest state rate [nominal/s] and ``residual`` the largest scaled algebraic
    residual left."""
    t: float
    x: np.ndarray
    z: np.ndarray
    p: np.ndarray
    params: dict
    method: str
    rate: float
    residual: float
    state_names: list[str]
    values: dict[str, float] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)

    def __getitem__(self, name: str) -> float:
        try:
            return self.values[name]
        except KeyError:
            raise unknown_name(name, self.values, "the operating point") from None

    def __contains__(self, name) -> bool:
        return name in self.values

    def table(self, names: list[str] | None = None) -> str:
        """Name, value, unit: the states (or ``names``), one per line."""
        names = list(names or self.state_names)
        w = max((len(n) for n in names), default=4)
        return "\n".join(f"  {n:{w}s} = {self.values[n]:.8g} {self.units.get(n, '')}".rstrip()
                         for n in names)

    def to_dataframe(self, names: list[str] | None = None):
        """The rows of :meth:`table` (value, unit) indexed by name: the states, or
        ``names``; needs the ``pandas`` extra."""
        names = list(names or self.state_names)
        return pandas().DataFrame({"value": [self[n] for n in names],
                                   "unit": [self.units.get(n, "1") for n in names]},
                                  index=pandas().Index(names, name="name"))


class _Solver:
    """Scaled residual functions and integrators of one model, built once."""

    def __init__(self, model: Model):
        dae = model.dae
        self.model = model
        nx, nz = len(dae.states), len(dae.algebraics)     # model.nx counts a dummy state
        self.nx, self.nz = nx, nz
        nominal = np.array([st.nominal for st in dae.states]
                           + [a.nominal for a in dae.algebraics], dtype=float)
        self.scale = np.where(nominal > 0, nominal, 1.0)
        w = ca.SX.sym("w", nx + nz)
        ra = ca.SX.sym("ra", nz)
        tp = ca.SX.sym("t_op")
        sx, sz = ca.DM(self.scale[:nx]), ca.DM(self.scale[nx:])
        xs = w[:nx] * sx if nx else ca.SX(0, 1)
        zs = w[nx:] * sz if nz else ca.SX(0, 1)
        ode, alg = ca.substitute([dae.ode, dae.alg], [dae.x, dae.z, dae.t], [xs, zs, tp])
        r = ca.vertcat(ode / sx, alg * ra)
        par = ca.vertcat(tp, dae.p, ra)
        self.residual = ca.Function("res", [w, par], [r])
        self.jac = ca.Function("rjac", [w, par], [r, ca.jacobian(r, w)])
        self.alg_jac = ca.Function("ajac", [w, par], [ca.jacobian(alg, w)]) if nz else None
        try:
            self.newton = ca.rootfinder(
                "steady", "newton", self.residual,
                {"abstol": 1e-12, "abstolStep": 1e-14, "max_iter": 60,
                 "error_on_fail": False, "show_eval_warnings": False})
        except RuntimeError:          # structurally singular (a free integrator)
            self.newton = None
        # the DAE with time frozen, for the pseudo-transient
        pe = ca.vertcat(dae.p, tp)
        tau = ca.SX.sym("tau")
        self.frozen = ca.Function(
            "frozen", [tau, dae.x, dae.z, pe, ca.SX(0, 1)],
            [ca.substitute(dae.ode, dae.t, tp), ca.substitute(dae.alg, dae.t, tp),
             ca.SX(0, 1), ca.SX(0, 1)], ca.dyn_in(), ca.dyn_out())
        self._integrators: dict[float, ca.Function] = {}

    def par(self, t, p, w):
        ra = np.ones(self.nz)
        if self.nz:
            J = np.array(self.alg_jac(w, np.concatenate([[t], p, ra])))
            rowmax = np.max(np.abs(J), axis=1) if J.size else np.ones(self.nz)
            ra = 1.0 / np.where(rowmax > 1e-300, rowmax, 1.0)
        return np.concatenate([[t], p, ra])

    def rates(self, w, par):
        r = np.array(self.residual(w, par)).ravel()
        rate = float(np.max(np.abs(r[:self.nx]))) if self.nx else 0.0
        resid = float(np.max(np.abs(r[self.nx:]))) if self.nz else 0.0
        return r, rate, resid

    def solve_newton(self, w0, par):
        if self.newton is None:
            return None
        try:
            w = np.array(self.newton(w0, par)).ravel()
        except RuntimeError:
            return None
        return w if np.all(np.isfinite(w)) else None

    def frozen_states(self, w, par):
        """States whose rate is zero and independent of everything here (an integrator
        with zero gain, a conserved quantity): they keep their value."""
        r, J = (np.array(a) for a in self.jac(w, par))
        r = r.ravel()
        mask = np.zeros(len(w), bool)
        for i in range(self.nx):
            if abs(r[i]) <= 1e-14 and np.all(np.abs(J[i]) <= 1e-14):
                mask[i] = True
        return mask

    def polish(self, w, par, iters=60):
        """Damped Newton with least-squares steps on the states that are not frozen
        (a singular Jacobian gives the nearest member of a family of equilibria);
        backtracking on the 2-norm of the scaled residual."""
        keep = ~self.frozen_states(w, par)
        r, J = (np.array(a) for a in self.jac(w, par))
        r = r.ravel()
        best = float(np.linalg.norm(r[keep]))
        for _ in range(iters):
            if best < 1e-14 or not np.all(np.isfinite(J)):
                break
            Jk = J[np.ix_(keep, keep)]
            step = np.zeros(len(w))
            step[keep] = np.linalg.lstsq(Jk, -r[keep], rcond=1e-13)[0]
            lam = 1.0
            while lam > 1e-6:
                wn = w + lam * step
                rn = np.array(self.residual(wn, par)).ravel()
                nn = float(np.linalg.norm(rn[keep]))
                if np.isfinite(nn) and nn < (1 - 1e-4 * lam) * best:
                    break
                lam *= 0.5
            else:
                break
            w, best = wn, nn
            r, J = (np.array(a) for a in self.jac(w, par))
            r = r.ravel()
        return w

    def integrate(self, dt, x, z, p, t, rtol, atol):
        """Integrate the frozen-time DAE over ``dt`` from (x, z)."""
        pe = np.concatenate([p, [t]])
        opts = {"reltol": rtol, "abstolv": list(atol * self.scale),
                "max_num_steps": 100000, "disable_internal_warnings": True,
                "show_eval_warnings": False}
        if self.nz:
            F = self._integrators.get(dt)
            if F is None:
                F = ca.integrator("pt", "idas", self.frozen, 0.0, [1e-4 * dt, dt],
                                  dict(opts, calc_ic=True))
                self._integrators[dt] = F
        else:
            # an ODE: start from the exact x' (IDACalcIC can fail near a steady state)
            xdot = np.array(self.frozen(0.0, x, z, pe, np.zeros(0))[0]).ravel()
            F = ca.integrator("pt", "idas", self.frozen, 0.0, [1e-4 * dt, dt],
                              dict(opts, calc_ic=False, init_xdot=list(xdot)))
        r = F(x0=x, z0=z, p=pe)
        return np.array(r["xf"])[:, -1], np.array(r["zf"])[:, -1]


def _solver(model: Model) -> _Solver:
    s = _SOLVERS.get(model)
    if s is None:
        s = _Solver(model)
        _SOLVERS[model] = s
    return s


def steady_state(model: Model, *, params: dict | None = None, t: float | None = None,
                 x0=None, z0=None, tol: float = 1e-7, horizon: float = 1e4,
                 rtol: float = 1e-8, atol: float = 1e-10) -> OperatingPoint:
    """A consistent equilibrium of ``model`` with ``params`` (module docstring).

    ``t``: time at which sources are evaluated (default: the netlist's ``t_end``);
    ``x0``/``z0``: starting guesses (default: the model's start values);
    ``tol``: steadiness threshold (rates in nominal/s, scaled algebraic residuals);
    ``horizon``: longest pseudo-transient [s]; ``rtol``/``atol``: its tolerances.
    """
    s = _solver(model)
    pvec = model.param_vector(params=params)
    t_op = operating_time(model, t)
    x = model.initial_state(pvec)[:s.nx] if x0 is None else \
        np.asarray(x0, dtype=float).ravel()
    if z0 is not None:
        z = np.asarray(z0, dtype=float).ravel()
    else:
        try:
            z = model.consistent_z(t_op, model_x(model, x), pvec)
        except SolverError:
            z = model.z_guess.copy()
    w0 = np.concatenate([x, z]) / s.scale
    par = s.par(t_op, pvec, w0)

    positive = np.array([st.unit in ("Pa", "K") for st in model.dae.states]
                        + [False] * s.nz, bool)

    def accept(w, method):
        if w is None or not np.all(np.isfinite(w)) or np.any(w[positive] <= 0):
            return None
        _, rate, resid = s.rates(w, par)
        if rate <= tol and resid <= tol:
            return _point(model, s, w, t_op, pvec, params, method, rate, resid)
        return None

    w = s.solve_newton(w0, par)
    if op := accept(w, "newton"):
        return op
    w = s.polish(w0, par)
    if op := accept(w, "newton (damped, least squares)"):
        return op
    # pseudo-transient with time frozen, then Newton from the end of each horizon
    xs, zs = x, z
    tau, last_w = 0.0, w0
    dts = [1e-3 * 10.0 ** k for k in range(int(math.log10(horizon / 1e-3)) + 1)] \
        if s.nx else []
    failure = None
    for dt in dts:
        try:
            xs, zs = s.integrate(dt, xs, zs, pvec, t_op, rtol, atol)
        except RuntimeError as exc:
            failure = str(exc).strip().splitlines()[-1] if str(exc).strip() else "IDAS failed"
            break
        tau += dt
        last_w = np.concatenate([xs, zs]) / s.scale
        par = s.par(t_op, pvec, last_w)
        _, rate, _ = s.rates(last_w, par)
        if rate < 1e-2 or dt == dts[-1]:
            w = s.solve_newton(last_w, par)
            if op := accept(w, f"simulate {tau:.3g} s + newton"):
                return op
            w = s.polish(last_w, par)
            if op := accept(w, f"simulate {tau:.3g} s + damped newton"):
                return op
    par = s.par(t_op, pvec, last_w)
    w = s.polish(last_w, par)
    r, rate, resid = s.rates(w, par)
    raise SolverError(
        "no steady state found: " + ("the pseudo-transient failed (" + failure + "); "
                                     if failure else "")
        + f"largest state rate {rate:.3g} nominal/s, algebraic residual {resid:.3g} "
        f"(sources evaluated at t = {t_op:g} s)",
        culprits=_culprits(model, s, w, par, r),
        hint="the system may have no equilibrium for these parameters (a constant force on "
             "a free mass, a tank filled through an open path); check the inputs at t, or "
             "pass a better x0")


def _culprits(model, s, w, par, r):
    dae = model.dae
    items = []
    for k in range(s.nx):
        st = dae.states[k]
        raw = r[k] * s.scale[k]
        items.append((abs(r[k]), f"der({st.name}) = {raw:.3g} {st.unit}/s"))
    for k in range(s.nz):
        a = dae.algebraics[k]
        items.append((abs(r[s.nx + k]), f"{a.name} (equation of {dae.alg_owners[k]}): "
                                         f"scaled residual {r[s.nx + k]:.3g}"))
    items.sort(key=lambda it: -it[0])
    return [text for mag, text in items[:4] if mag > 0]


def _point(model, s, w, t_op, pvec, params, method, rate, resid) -> OperatingPoint:
    xz = w * s.scale
    x, z = xz[:s.nx], xz[s.nx:]
    vals = np.array(model.output_function(t_op, model_x(model, x), z, pvec)).ravel()
    values = dict(zip(model.dae.var_names, vals.tolist()))
    units = dict(model.dae.var_units)
    for alias, target in model.dae.aliases.items():
        values[alias] = values[target]
        units[alias] = units.get(target, "1")
    return OperatingPoint(t_op, x, z, pvec, dict(params or {}), method, rate, resid,
                          [st.name for st in model.dae.states], values, units)


def model_x(model: Model, x) -> np.ndarray:
    """``x`` as the model's Functions take it (a model without states has a dummy)."""
    x = np.asarray(x, dtype=float).ravel()
    return x if len(x) == model.nx else np.zeros(model.nx)
