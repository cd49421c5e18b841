"""Linearisation of the DAE at an operating point.

For ``der(x) = f(t, x, z, p)``, ``0 = g(t, x, z, p)`` and outputs ``y = h(t, x, z, p)``,
with inputs ``u`` that are parameters (``p = p(u)``, so ``∂p/∂u`` is exact for a
component parameter and the affine map of a netlist-level one), the algebraic variables
are eliminated with the implicit-function theorem (``dz = −g_z⁻¹ (g_x dx + g_p dp)``)::

    A = f_x − f_z g_z⁻¹ g_x        B = (f_p − f_z g_z⁻¹ g_p) ∂p/∂u
    C = h_x − h_z g_z⁻¹ g_x        D = (h_p − h_z g_z⁻¹ g_p) ∂p/∂u

All Jacobians are CasADi's (exact, symbolic). ``G(s) = C (sI − A)⁻¹ B + D``.

Note for servo models: a tanh-regularised Coulomb friction linearised at v = 0 acts as a
viscous damper of slope Fc/v_s, i.e. the stuck piston; it shows up as a large negative
real eigenvalue (≈ −Fc/(v_s m)). Linearise about a moving state, or raise v_s, when that
matters.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..simulate import Model
from ._common import output_name, sensitivity
from .steady import OperatingPoint, steady_state


@dataclass
class LinearModel:
    """``dx' = A dx + B du``, ``dy = C dx + D du`` about the operating point ``op``."""
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: list[str]
    input_names: list[str]
    output_names: list[str]
    op: OperatingPoint
    u0: np.ndarray
    y0: np.ndarray
    nominal: np.ndarray = field(repr=False, default=None)

    @property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A [1/s], sorted by real part (slowest first)."""
        ev = np.linalg.eigvals(self.scaled()[0]) if self.A.size else np.zeros(0, complex)
        return ev[np.argsort(-ev.real)]


    def scaled(self):
        """(A, B, C, D) in states divided by their nominal values (better conditioned)."""
        n = self.nominal if self.nominal is not None else np.ones(len(self.A))
        A = self.A * (1.0 / n)[:, None] * n[None, :]
        B = self.B / n[:, None]
        C = self.C * n[None, :]
        return A, B, C, self.D

    def _io(self, input, output):
        def pick(which, names, kind):
            if isinstance(which, (int, np.integer)):
                return int(which)
            if which in names:
                return names.index(which)
            raise KeyError(f"unknown {kind} '{which}' (have {', '.join(names)})")
        return pick(input, self.input_names, "input"), pick(output, self.output_names, "output")

    def frequency_response(self, f_Hz, *, input=0, output=0) -> np.ndarray:
        """Complex ``G(j 2π f)`` from ``input`` to ``output`` (names or indices)."""
        i, o = self._io(input, output)
        A, B, C, D = self.scaled()
        f = np.atleast_1d(np.asarray(f_Hz, dtype=float))
        n = len(A)
        out = np.empty(len(f), complex)
        for k, fk in enumerate(f):
            s = 2j * np.pi * fk
            if n:
                xk = np.linalg.solve(s * np.eye(n) - A, B[:, i])
                out[k] = C[o] @ xk + D[o, i]
            else:
                out[k] = D[o, i]
        return out

    def dc_gain(self, *, input=0, output=0) -> float:
        """``G(0)``, evaluated at s = 1e-9 rad/s so that a mode that the input does not
        excite (a zero eigenvalue of an unused integrator) does not make it undefined;
        a true integrator on the path gives a huge value."""
        i, o = self._io(input, output)
        A, B, C, D = self.scaled()
        if not len(A):
            return float(D[o, i])
        s = 1e-9
        return float(np.real(C[o] @ np.linalg.solve(s * np.eye(len(A)) - A, B[:, i])
                             + D[o, i]))

    def transfer_function(self, *, input=0, output=0) -> tuple[np.ndarray, np.ndarray]:
        """``(num, den)``: polynomial coefficients in s (highest power first) of the
        transfer function from ``input`` to ``output`` (scipy.signal.ss2tf)."""
        from scipy.signal import ss2tf
        i, o = self._io(input, output)
        A, B, C, D = self.scaled()
        num, den = ss2tf(A, B[:, [i]], C[[o]], D[[o]][:, [i]])
        return np.asarray(num).ravel(), np.asarray(den).ravel()

    def __repr__(self):
        return (f"<LinearModel {len(self.A)} states, inputs {self.input_names}, "
                f"outputs {self.output_names}>")


def linearize(model: Model, inputs, outputs, *, params: dict | None = None,
              op: OperatingPoint | None = None, t: float | None = None, x=None,
              z=None) -> LinearModel:
    """Linearise ``model`` from parameter ``inputs`` to variable ``outputs``.

    ``inputs``: a parameter name or a list (``"ref.offset"``, a netlist parameter such as
    ``"u_ref"``; may be empty: A and the eigenvalues only); ``outputs``: output aliases or
    variable names. The operating point is
    ``op``, or the state ``x`` given (with consistent ``z``), or else
    :func:`~sepp_net.analysis.steady_state` with ``params`` at time ``t``.
    """
    inputs = [inputs] if isinstance(inputs, str) else list(inputs or [])
    outputs = [outputs] if isinstance(outputs, str) else list(outputs or [])
    targets = [output_name(model, o) for o in outputs]
    sens = [sensitivity(model, u, params=params) for u in inputs]
    if op is None:
        if x is not None:
            op = _point_at(model, params, t, x, z)
        else:
            op = steady_state(model, params=params, t=t)
    dae = model.dae
    idx = [dae.var_names.index(n) for n in targets]
    h = ca.vertcat(*[dae.var_exprs[k] for k in idx]) if idx else ca.SX(0, 1)
    f, g = dae.ode, dae.alg
    jac = ca.Function("lin", [dae.t, dae.x, dae.z, dae.p],
                      [ca.jacobian(f, dae.x), ca.jacobian(f, dae.z), ca.jacobian(f, dae.p),
                       ca.jacobian(g, dae.x), ca.jacobian(g, dae.z), ca.jacobian(g, dae.p),
                       ca.jacobian(h, dae.x), ca.jacobian(h, dae.z), ca.jacobian(h, dae.p),
                       h])
    fx, fz, fp, gx, gz, gp, hx, hz, hp, h0 = (np.array(m, dtype=float) for m in
                                             jac(op.t, op.x, op.z, op.p))
    S = np.column_stack([s for _, s in sens]) if sens else np.zeros((len(op.p), 0))
    if model.nz:
        try:
            Kx = np.linalg.solve(gz, gx)
            Kp = np.linalg.solve(gz, gp)
        except np.linalg.LinAlgError:
            raise ValueError("the algebraic Jacobian g_z is singular at the operating "
                             "point: the DAE is not index 1 there") from None
        A = fx - fz @ Kx
        Bp = fp - fz @ Kp
        C = hx - hz @ Kx
        Dp = hp - hz @ Kp
    else:
        A, Bp, C, Dp = fx, fp, hx, hp
    nx = len(dae.states)
    A = A.reshape(nx, nx)
    C = C.reshape(len(idx), nx)
    npar = len(op.p)
    return LinearModel(A, Bp.reshape(nx, npar) @ S, C, Dp.reshape(len(idx), npar) @ S,
                       [s.name for s in dae.states], inputs, outputs, op,
                       np.array([u0 for u0, _ in sens]), h0.ravel(),
                       nominal=np.array([max(st.nominal, 1e-300) if st.nominal > 0 else 1.0
                                         for st in dae.states]))


def _point_at(model, params, t, x, z):
    from ._common import operating_time
    from .steady import _point, _solver
    s = _solver(model)
    pvec = model.param_vector(params=params)
    t_op = operating_time(model, t)
    x = np.asarray(x, dtype=float).ravel()[:s.nx]
    from .steady import model_x
    z = model.consistent_z(t_op, model_x(model, x), pvec,
                           guess=None if z is None else np.asarray(z, float))
    w = np.concatenate([x, z]) / s.scale
    _, rate, resid = s.rates(w, s.par(t_op, pvec, w))
    return _point(model, s, w, t_op, pvec, params, "given", rate, resid)
