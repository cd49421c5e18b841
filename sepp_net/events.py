"""Discrete events of a run: zero crossings of ``when()`` conditions and ``every()`` samples.

Between events the discrete states are parameters of the continuous DAE (the last entries
of ``p``), so IDAS integrates the same compiled functions. The run integrates in chunks of
the output grid; the conditions are evaluated at the grid points, and a sign change in a
clause's direction is bracketed by re-integrating its interval on 16 sub-points, until the
bracket is shorter than ``1e-6 s * max(1, t)``; inside it the crossing time and the state
are interpolated linearly (error O(bracket²), far below the integration error for smooth
conditions). The event fires there: the updates are computed from the values there, the algebraic
variables are re-solved, and a condition that the update itself makes cross fires in the
same instant (event iteration, at most 100 rounds). Sample times are known in advance and
are cut points of the integration like the sources' breakpoints.

Limits (docs/design_notes.md, "Discrete events"): a condition that crosses zero and back
within one output step is not seen; updates set discrete states only (no ``reinit`` of a
continuous state).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .component import When
from .errors import NetlistError, SolverError
from .result import Event

CHUNK = 50            # output points per integrator call while conditions are watched
SUBPOINTS = 16        # points per bracketing re-integration
MAX_ITERATIONS = 100  # event iteration rounds at one instant
_FAR = 5e-324         # the smallest positive number: "just above zero"


def tolerance(t: float) -> float:
    """Two times closer than this are one instant: 1e-9 s * max(1, |t|)."""
    return 1e-9 * max(1.0, abs(t))


def bracket(t: float) -> float:
    """Length to which re-integration shrinks the bracket of a crossing: 1e-6 s *
    max(1, |t|); inside it the crossing is interpolated."""
    return 1e-6 * max(1.0, abs(t))


class EventRunner:
    """The event functions of a compiled model and the event loop of its runs."""

    def __init__(self, dae, x, file=None):
        t, z, p = dae.t, dae.z, dae.p
        self.n_params = len(dae.params)
        self.whens = [(o, e) for o, e in dae.events if isinstance(e, When)]
        self.samples = [(o, e) for o, e in dae.events if not isinstance(e, When)]
        conds = [e.condition for _, e in self.whens]
        self.guards = ca.Function("guards", [t, x, z, p], [ca.vertcat(*conds) if conds
                                                           else ca.SX(0, 1)])
        self.direction = np.array([e.direction for _, e in self.whens])
        self.updates = {}
        for k, (owner, e) in enumerate(dae.events):
            self.updates[id(e)] = ca.Function(f"update{k}", [t, x, z, p],
                                              [ca.vertcat(*[v for _, v in e.updates])])
        for owner, e in self.samples:
            if ca.depends_on(ca.vertcat(e.period, e.start), ca.vertcat(t, x, z)):
                raise NetlistError(f"the sample period and start of '{owner}' must be "
                                   "parameters, not variables", file=file, where=owner)
        self.timing = ca.Function("timing", [p], [ca.vertcat(*[ca.vertcat(e.period, e.start)
                                                              for _, e in self.samples])
                                                 if self.samples else ca.SX(0, 1)])
        self.d0 = ca.Function("d0", [p], [dae.d0])

    def extend(self, p: np.ndarray) -> np.ndarray:
        """The parameter vector with the discrete states' start values appended."""
        p = np.asarray(p, dtype=float)
        if len(p) > self.n_params:
            return p
        full = np.concatenate([p, np.zeros(self.d0.size1_out(0))])
        return np.concatenate([p, np.array(self.d0(full)).ravel()])

    # -- the run ---------------------------------------------------------------------------
    def run(self, grid, cuts, x, z, p, integrate, consistent_z):
        """Integrate over ``grid`` through every event. ``integrate(t0, times, x, z, p)``
        -> (xf, zf) on ``times``; ``consistent_z(t, x, p, guess)`` -> z. Returns the
        recorded (T, X, Z, P) and the list of :class:`Event`."""
        self.integrate, self.consistent_z = integrate, consistent_z
        t_end = float(grid[-1]) if len(cuts) > 1 else 0.0
        samples = self._sample_times(p, t_end)
        on_grid = _GridTest(grid)
        rec = ([], [], [], [])
        events: list[Event] = []
        t = 0.0
        if 0.0 in samples:
            z, p = self._fire(0.0, x, z, p, [], samples[0.0], events)
        if grid[0] <= 1e-12:
            _record(rec, 0.0, x, z, p)
        stops = sorted(set(cuts[1:]) | {s for s in samples if s > 0})
        for tb in stops:
            if t > 0:                             # a source jumped: re-solve z
                z = consistent_z(t, x, p, z)
            t, x, z, p = self._interval(t, tb, x, z, p, grid, on_grid, rec, events)
            if tb in samples:
                z, p = self._fire(tb, x, z, p, [], samples[tb], events)
                if tb in on_grid:                 # record the values after the samples
                    _record_after(rec, tb, x, z, p)
        return rec, events

    def _interval(self, t, tb, x, z, p, grid, on_grid, rec, events):
        """Integrate from t to the stop tb, firing the crossings on the way."""
        crossed = {}      # clauses that just fired: on the far side of zero by definition
        while t < tb:
            if tb - t <= tolerance(tb):           # an event fired within tolerance of tb
                if tb in on_grid:
                    _record(rec, tb, x, z, p)
                return tb, x, z, p
            inner = grid[(grid > t + 1e-12) & (grid < tb - 1e-12)]
            if self.whens:
                inner = inner[:CHUNK]
            seg = inner if self.whens and len(inner) == CHUNK else np.append(inner, tb)
            xf, zf = self.integrate(t, seg, x, z, p)
            g0 = self._g(t, x, z, p)
            for j, side in crossed.items():
                g0[j] = side
            k, fired = _first_crossing(g0, self._g(seg, xf, zf, p), self.direction)
            n = len(seg) if k is None else k
            for i in range(n):
                if seg[i] in on_grid:
                    _record(rec, seg[i], xf[:, i], zf[:, i], p)
            if k is None:
                t, x, z, crossed = seg[-1], xf[:, -1], zf[:, -1], {}
                continue
            a = (t, x, z, g0) if k == 0 else (seg[k - 1], xf[:, k - 1], zf[:, k - 1],
                                              self._g(seg[k - 1], xf[:, k - 1], zf[:, k - 1], p))
            t, x, z, fired = self._locate(a, (seg[k], xf[:, k], zf[:, k]), fired, p)
            crossed = {j: _FAR if a[3][j] <= 0 else 0.0 for j in fired}
            z, p = self._fire(t, x, z, p, fired, [], events)
            if t in on_grid:                      # the crossing is on an output time
                _record_after(rec, t, x, z, p)
        return t, x, z, p

    def _locate(self, a, b, fired, p):
        """Shrink the bracket (a, b] of the first crossing by re-integration to
        :func:`bracket` (IDAS is not reliable on much shorter intervals), then take the
        root of the linear interpolation of the conditions inside it (error O(width²)).
        Returns the time, the interpolated state there and the clauses that crossed."""
        ta, xa, za, ga = a
        tb, xb, zb = b
        gb = self._g(tb, xb, zb, p)
        while tb - ta > bracket(tb):
            sub = np.linspace(ta, tb, SUBPOINTS + 1)[1:]
            xf, zf = self.integrate(ta, sub, xa, za, p)
            G = self._g(sub, xf, zf, p)
            k, crossed = _first_crossing(ga, G, self.direction)
            if k is None:    # the crossing is within the integration error of tb: there
                return sub[-1], xf[:, -1], zf[:, -1], fired
            if k > 0:
                ta, xa, za, ga = sub[k - 1], xf[:, k - 1], zf[:, k - 1], G[:, k - 1]
            tb, xb, zb, gb, fired = sub[k], xf[:, k], zf[:, k], G[:, k], crossed
        s = min(ga[j] / (ga[j] - gb[j]) if ga[j] != gb[j] else 1.0 for j in fired)
        s = min(max(s, 0.0), 1.0)
        return ta + s * (tb - ta), xa + s * (xb - xa), za + s * (zb - za), fired

    def _fire(self, t, x, z, p, whens, samples, events):
        """Apply the clauses (samples first, then when-clauses in declaration order; a
        later update of the same discrete state wins), re-solve z, and fire what the
        update makes cross, until nothing changes."""
        for _ in range(MAX_ITERATIONS):
            clauses = samples + [self.whens[j] for j in whens]
            if not clauses:
                return z, p
            g_pre = self._g(t, x, z, p)
            new = p.copy()
            for owner, e in clauses:
                values = np.array(self.updates[id(e)](t, x, z, p)).ravel()
                new[[self.n_params + k for k, _ in e.updates]] = values
                events.append(Event(float(t), owner, e.name))
            if np.array_equal(new, p):
                return z, p
            z = self.consistent_z(t, x, new, z)
            _, whens = _first_crossing(g_pre, self._g(t, x, z, new), self.direction)
            samples, p = [], new
        raise SolverError(f"the events do not settle: {MAX_ITERATIONS} rounds at one instant",
                          time=t, culprits=sorted({f"{o} ({e.name})" for o, e in clauses}),
                          hint="a when() whose update makes its own condition cross again")

    def _g(self, t, x, z, p) -> np.ndarray:
        """The conditions at one point (a vector) or at the columns of x, z (a matrix)."""
        if np.ndim(t) == 0:
            return np.array(self.guards(t, x, z, p)).ravel()
        return np.array(self.guards(np.asarray(t)[None, :], x, z, p)).reshape(-1, len(t))

    def _sample_times(self, p, t_end) -> dict[float, list]:
        """Sample time -> the Every clauses due then, for the times in [0, t_end]."""
        timing = np.array(self.timing(p)).ravel()
        times: dict[float, list] = {}
        for k, (owner, e) in enumerate(self.samples):
            period, start = timing[2 * k], timing[2 * k + 1]
            if not (np.isfinite(period) and period > 0 and np.isfinite(start) and start >= 0):
                raise NetlistError(f"'{owner}' samples with period {period:g} s from "
                                   f"{start:g} s: the period must be > 0, the start >= 0",
                                   where=owner)
            n = int(np.floor((t_end - start) / period + 1e-9)) if t_end >= start else -1
            if n > 10_000_000:
                raise NetlistError(f"'{owner}' would sample {n} times", where=owner,
                                   hint="a larger sample period or a shorter t_end")
            for i in range(n + 1):
                times.setdefault(round(start + i * period, 12), []).append((owner, e))
        return times


def _first_crossing(g0, G, direction):
    """(column index, indices of the conditions) of the first column of G where a
    condition crossed zero in its direction from the previous column (g0 before the
    first); (None, []) if none did."""
    if not len(g0):
        return None, []
    A = np.column_stack([g0, G])
    up = (A[:, :-1] <= 0) & (A[:, 1:] > 0)
    down = (A[:, :-1] > 0) & (A[:, 1:] <= 0)
    d = direction[:, None]
    C = np.where(d == "up", up, np.where(d == "down", down, up | down))
    cols = np.flatnonzero(C.any(axis=0))
    if not len(cols):
        return None, []
    k = int(cols[0])
    return k, np.flatnonzero(C[:, k]).tolist()


class _GridTest:
    """``t in on_grid``: t is within 1e-12 s of an output time (as the plain run keeps a
    breakpoint that falls on the grid)."""

    def __init__(self, grid):
        self.grid = np.asarray(grid, dtype=float)

    def __contains__(self, t) -> bool:
        k = np.searchsorted(self.grid, t)
        return any(0 <= i < len(self.grid) and abs(self.grid[i] - t) <= 1e-12
                   for i in (k - 1, k))


def _record_after(rec, t, x, z, p) -> None:
    """Record the values just after an event at t (replacing those before it)."""
    if rec[0] and abs(rec[0][-1] - t) <= 1e-12:
        for lst in rec:
            lst.pop()
    _record(rec, t, x, z, p)


def _record(rec, t, x, z, p) -> None:
    for lst, v in zip(rec, (t, x, z, p)):
        lst.append(v)
