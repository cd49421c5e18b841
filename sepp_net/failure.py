"""What a failed run says: the variables that dominate its failing step, each with its
component and type, and the mark its partial result carries (docs/design_notes.md,
Nodes without storage, and solver failures).

At the last good point (t, x, z) of a run, in this order:

1. states whose derivative is not finite (a square root of a negative number, 0/0);
2. when the algebraic Jacobian dg/dz (scaled by the nominal values) has a condition
   number above 1e9, the algebraic variables of its null direction: Newton cannot fix
   them (a node between shut valves, held only by leakage);
3. else the states of the fastest mode: the eigenvector of the largest eigenvalue of
   the scaled Jacobian d(dx/dt)/dx, z eliminated, whose time constant bounds the step
   IDAS can take (a stiff contact, a chamber of a wrong size).
"""
from __future__ import annotations

import math
import weakref

import casadi as ca
import numpy as np

from .errors import SolverError

HINT = ("check the parameters of the components named first (a value in the wrong unit: "
        "a bare number is SI); then tighter rtol or a smaller max_step")
SINGULAR = 1e-9           # smallest / largest singular value of dg/dz below this: singular
_JACOBIANS = weakref.WeakKeyDictionary()     # model -> its Function of the Jacobians


def mark(err: SolverError) -> SolverError:
    """The partial result of a failed run says where and why it stopped (CSV footer,
    a line on the figure)."""
    if err.partial is not None:
        t = err.time if err.time is not None else (err.partial.time[-1]
                                                    if len(err.partial.time) else 0.0)
        err.partial.failure = {"time": float(t), "message": str(err)}
    return err


def dominant(model, t, x, z, p, *, most: int = 3) -> list[str]:
    """``most`` descriptions of the variables that dominate the failing step at (t, x, z)
    (module docstring), e.g. ``mass.v = 0.1 m/s (example.Mass 'mass'; ...)``."""
    dae = model.dae
    fx, fz, gx, gz, rate = jacobians(model, t, x, z, p)
    states = list(dae.states)
    values = np.asarray(x[:len(states)], float)
    bad = [k for k in range(len(states))
           if not (np.isfinite(rate[k]) and np.all(np.isfinite(fx[k])))]
    if bad:
        return [described(model, states[k], values[k], "its derivative is not finite")
                for k in bad[:most]]
    if dae.algebraics:
        if not np.all(np.isfinite(gz)):
            return []
        _, sv, vt = np.linalg.svd(gz * np.array([s.nominal for s in dae.algebraics]))
        if sv[-1] <= SINGULAR * max(sv[0], 1e-300):
            order = np.argsort(-np.abs(vt[-1]))[:most]
            return [described(model, dae.algebraics[k], z[k],
                              "the algebraic equations barely fix it") for k in order]
        fx = fx - fz @ np.linalg.solve(gz, gx)
    if not states:
        return []
    return _fastest_mode(model, states, values, fx, most)


def _fastest_mode(model, states, values, J, most) -> list[str]:
    scale = np.abs(values) + np.array([s.nominal for s in states])
    lam, vec = np.linalg.eig(J * scale[None, :] / scale[:, None])
    k = int(np.argmax(np.abs(lam)))
    w = np.abs(vec[:, k])
    order = [int(i) for i in np.argsort(-w)[:most] if w[i] > 1e-3 * w.max()]
    tau = 1.0 / abs(lam[k]) if abs(lam[k]) > 0 else math.inf
    return [described(model, states[i], values[i], f"fastest mode, time constant {tau:.2g} s"
                      if n == 0 else "same mode") for n, i in enumerate(order)]


def jacobians(model, t, x, z, p):
    """(df/dx, df/dz, dg/dx, dg/dz, f) of the model's DAE at (t, x, z, p), numpy arrays."""
    f = _JACOBIANS.get(model)
    if f is None:
        dae = model.dae_function
        ts, xs, zs, ps = (ca.SX.sym(n, dae.size1_in(i)) for i, n in
                          enumerate(("t", "x", "z", "p")))
        ode, alg = dae(ts, xs, zs, ps, ca.SX(dae.size1_in(4), 1))[:2]
        f = ca.Function("jacobians", [ts, xs, zs, ps],
                        [ca.jacobian(ode, xs), ca.jacobian(ode, zs), ca.jacobian(alg, xs),
                         ca.jacobian(alg, zs), ode])
        _JACOBIANS[model] = f
    with np.errstate(all="ignore"):
        out = f(t, x, z, p)
    return [np.array(ca.DM(m).full(), float) for m in out[:4]] + [np.array(out[4]).ravel()]


def described(model, sym, value, why: str) -> str:
    """``mass.v = 0.1 m/s (example.Mass 'mass'; why)``: value, component, type."""
    spec = model.netlist.components.get(sym.owner)
    kind = f"{spec.type} '{sym.owner}'; " if spec is not None else ""
    unit = f" {sym.unit}" if sym.unit not in ("1", "", "*") else ""
    return f"{sym.name} = {value:.4g}{unit} ({kind}{why})"
