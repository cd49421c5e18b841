"""Model-vs-measurement diagnosis: compare, localise, hypothesise and fit, add, show.

Given a netlist and measured data (:mod:`.data`), :func:`diagnose`

1. **compares**: simulates the nominal model on the data's time base. Residuals are
   normalised per signal by the measurement noise estimated from the data itself
   (:func:`.data.noise_sigma`, floored at 1e-4 of the signal's span), so
   ``r_s(t) = (measured - simulated) / sigma_s`` is in units of noise standard
   deviations. The **cost** is the mean of ``r_s^2`` over samples, averaged over the
   signals: about 1 when the model explains the data to within the noise.
2. **localises**: finds time windows, regimes and patterns where the residuals are
   large (:mod:`.localise`), reported as findings.
3. **hypothesises and tests**: every applicable (effect, component) of the effects
   library (:mod:`.effects`, including ``nominal.recalibrate``) is inserted, compiled
   once per distinct structure (to C when gcc is found) and fitted by bounded least
   squares (``scipy.optimize.least_squares``, trust-region reflective, a forward-
   difference Jacobian counted against a budget of runs): a short *screen* fit for
   every candidate, then the best few (and the best one's extensions, e.g. Stribeck
   friction for Coulomb friction) *refined* to convergence. Scores are a quasi-BIC,
   chi^2 / phi + k ln N (chi^2 = sum of squared normalised residuals, N = samples x
   signals, phi >= 1 the dispersion of the round's best fit), so a candidate with more
   parameters must earn them. The findings order the queue (most plausible first); no
   candidate is skipped. The fits run in parallel worker processes (``jobs``), forked
   so that they inherit the compiled models.
4. **adds**: keeps the best candidate if it lowers BIC by more than ``significance``
   (default 10, "very strong" evidence) *and* the cost by at least ``min_gain``
   (10 %), refits all added parameters jointly, and repeats up to ``max_effects``.
5. **shows**: before/after cost and RMSE per signal, fitted values with standard errors
   from the Jacobian of the final fit, the ranking (:mod:`.report` writes JSON,
   markdown and figures).

Fits use a decimated copy of the data (at most ``fit_points`` samples per signal,
every k-th sample); baseline and final costs are computed on every sample.
"""
from __future__ import annotations

import math
import multiprocessing as mp
import os
import time as _time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from ..errors import NetlistError, SolverError
from ..simulate import compile as compile_model
from . import effects as fx
from .data import DataError, Measured, closest, noise_sigma, signal_scale

SIGNIFICANCE = 10.0     # BIC drop a candidate needs to be added
MIN_GAIN = 0.10         # ... and at least this relative cost reduction
FIT_POINTS = 1000       # samples per signal used by the fits


# -- the experiment -----------------------------------------------------------------------
@dataclass
class Experiment:
    """A netlist document, the measured data and the signals compared."""
    doc: dict
    base_dir: Path
    data: Measured
    signals: list[str]
    drive: list[str]
    sigma: dict[str, float]
    fit_index: np.ndarray
    netlist_file: str = ""
    original_doc: dict | None = None
    drive_map: dict = field(default_factory=dict)     # output -> (table, original target)
    units: dict = field(default_factory=dict)
    jit: bool = False                                 # fits run the models compiled to C

    @property
    def t_full(self):
        return self.data.time

    @property
    def t_fit(self):
        return self.data.time[self.fit_index]


def _rdp(t, y, tol, max_points=300):
    """Ramer-Douglas-Peucker simplification of a sampled signal: indices of kept points
    such that linear interpolation stays within ``tol`` (tol grows until <= max_points)."""
    n = len(t)
    while True:
        keep = np.zeros(n, bool)
        keep[0] = keep[-1] = True
        stack = [(0, n - 1)]
        while stack:
            a, b = stack.pop()
            if b <= a + 1:
                continue
            ts, ys = t[a:b + 1], y[a:b + 1]
            line = y[a] + (y[b] - y[a]) * (ts - t[a]) / (t[b] - t[a])
            k = int(np.argmax(np.abs(ys - line)))
            if abs(ys[k] - line[k]) > tol:
                keep[a + k] = True
                stack += [(a, a + k), (a + k, b)]
        if keep.sum() <= max_points:
            return np.where(keep)[0]
        tol *= 1.5


def _drive_doc(doc, data: Measured, name: str) -> dict:
    """Replace the signal behind output ``name`` by a table of the measured column."""
    from ..component import lookup
    outputs = doc.get("outputs") or {}
    if name not in outputs:
        raise DataError(f"--drive {name}: the netlist has no output '{name}'"
                        + closest(name, outputs))
    if name not in data.columns:
        raise DataError(f"--drive {name}: the data has no column '{name}'"
                        + closest(name, data.columns))
    target = str(outputs[name])
    comp, port = target.rsplit(".", 1) if "." in target else (target, "")
    spec = (doc.get("components") or {}).get(comp)
    decl = None
    if isinstance(spec, dict) and spec.get("type") not in (None, "subsystem"):
        decl = lookup(spec["type"]).declarations.get(port)
    if decl is None or decl.kind != "output":
        raise DataError(f"--drive {name}: '{target}' is not a signal output of a top-level "
                        "component; only signals (references, commands) can be driven")
    t, y = data.time, data.columns[name]
    tol = max(3 * noise_sigma(y, t), 1e-3 * max(signal_scale(y), 1e-12))
    idx = _rdp(t, y, tol)
    import copy
    doc = copy.deepcopy(doc)
    table = fx._unique(doc, f"drive_{name}")
    doc["components"][table] = {"type": "signal.Table", "method": "linear",
                                "t": [float(f"{v:.9g}") for v in t[idx]],
                                "values": [float(f"{v:.9g}") for v in y[idx]]}
    doc["connections"] = [[f"{table}.y" if r == target else r for r in conn]
                          for conn in doc.get("connections") or []]
    doc["outputs"][name] = f"{table}.y"
    doc.setdefault("_drive", {})[name] = (table, target)
    return doc


def _time_only(model, alias: str) -> bool:
    """True if an output depends on time only (a reference, not a response)."""
    var = model.dae.aliases.get(alias, alias)
    try:
        k = model.dae.var_names.index(var)
    except ValueError:
        return False
    e = model.dae.var_exprs[k]
    return not ca.depends_on(e, ca.vertcat(model.dae.x, model.dae.z))


def prepare(netlist: str | Path, data: Measured, signals: list[str] | None = None,
            drive: list[str] | None = None, fit_points: int = FIT_POINTS):
    """Check netlist and data against each other; the nominal model and the experiment."""
    path = Path(netlist)
    doc = fx.read_doc(path)
    original = doc
    drive = list(drive or [])
    for name in drive:
        doc = _drive_doc(doc, data, name)
    drive_map = doc.pop("_drive", {})
    net = fx.netlist_from_doc(doc, path.parent, path.stem) if drive else fx.load(path)
    net.file = str(path)
    model = compile_model(net)
    outputs = list(model.dae.aliases)
    if signals:
        for s in signals:
            if s not in data.columns:
                raise DataError(f"{data.file}: --signals {s}: no column '{s}' in the data "
                                f"(columns: {', '.join(data.columns)})" + closest(s, data.columns))
            if s not in outputs:
                raise DataError(f"--signals {s}: the netlist has no output '{s}' "
                                f"(outputs: {', '.join(outputs)})" + closest(s, outputs))
            if s in drive:
                raise DataError(f"--signals {s}: '{s}' is driven by the data (--drive); it "
                                "cannot also be compared")
    else:
        # columns named like model variables (a CSV written by `sepp-net simulate` holds the
        # states too) are left out; any other unknown name is a mistake (a typo: p_A)
        variables = set(model.dae.var_names)
        for c in [c for c in data.columns if c not in outputs and c in variables]:
            del data.columns[c]
        unknown = [c for c in data.columns if c not in outputs]
        if unknown:
            raise DataError(f"{data.file}: unknown signal{'s' if len(unknown) > 1 else ''} "
                            f"{', '.join(repr(u) for u in unknown)}"
                            + closest(unknown[0], outputs)
                            + f": columns must be named like the netlist's outputs "
                              f"({', '.join(outputs)}), or choose columns with --signals")
        signals = [c for c in data.columns if c not in drive and not _time_only(model, c)]
        if not signals:
            raise DataError(f"{data.file}: no measured response to compare (columns "
                            f"{', '.join(data.columns)} are inputs)")
    sigma = {}
    for s in signals:
        y = data.columns[s]
        sigma[s] = max(noise_sigma(y, data.time), 1e-4 * signal_scale(y), 1e-12)
    n = len(data.time)
    step = max(1, int(math.ceil(n / fit_points)))
    fit_index = np.arange(0, n, step)
    if fit_index[-1] != n - 1:
        fit_index = np.append(fit_index, n - 1)
    exp = Experiment(doc, path.parent, data, list(signals), drive, sigma, fit_index, str(path),
                     original, drive_map,
                     {s: model.dae.var_units.get(model.dae.aliases.get(s, s), "1")
                      for s in signals})
    return exp, model


# -- costs --------------------------------------------------------------------------------
def evaluate(exp: Experiment, sim: dict[str, np.ndarray], index=None) -> dict:
    """Cost, mean r^2 and RMSE per signal of simulated signals against the data."""
    idx = slice(None) if index is None else index
    ms, rmse = {}, {}
    for s in exp.signals:
        e = np.asarray(sim[s]) - exp.data.columns[s][idx]
        ms[s] = float(np.mean((e / exp.sigma[s]) ** 2))
        rmse[s] = float(np.sqrt(np.mean(e ** 2)))
    return {"cost": float(np.mean(list(ms.values()))), "ms": ms, "rmse": rmse}


def bic(exp: Experiment, ms: dict[str, float], k: int, n: int, phi: float = 1.0) -> float:
    """(Quasi-)BIC = chi^2 / phi + k ln N: chi^2 is the sum of squared normalised
    residuals (the weighted least-squares objective of the fits; -2 log-likelihood up to
    a constant for Gaussian noise of the estimated sigma), N = samples x signals, and
    phi >= 1 the dispersion (chi^2 / (N - k) of the best candidate of the round): when
    even the best model leaves a misfit, every chi^2 difference counts less, so extra
    parameters must earn more (QAIC/QBIC, Burnham & Anderson 2002 §6.2)."""
    chi2 = sum(n * ms[s] for s in exp.signals)
    return chi2 / phi + k * math.log(n * len(exp.signals))


def simulate_signals(model, exp: Experiment, overrides: dict, t_grid, jit=None) -> dict:
    res = model.simulate(t_grid=t_grid, params=overrides,
                         jit=exp.jit if jit is None else jit)
    return {s: np.asarray(res[s]) for s in exp.signals}


# -- candidates and fits ------------------------------------------------------------------
@dataclass
class Chain:
    """Placed effects on one structure: (placement, values) in order; the last ones'
    parameters listed in ``free`` are fitted."""
    key: str                                   # structure (compiled model) key
    items: list[tuple[fx.Placement, dict]]
    free: list[tuple[int, str]] = field(default_factory=list)

    def overrides(self, base: dict[str, float], values: list[dict] | None = None):
        values = values or [v for _, v in self.items]
        cur = dict(base)
        out: dict[str, float] = {}
        for (pl, _), v in zip(self.items, values):
            o = pl.overrides(v, cur)
            cur.update(o)
            out.update(o)
        return out


_W: dict = {}     # worker state: inherited by forked workers


def _model_base(key):
    cache = _W.setdefault("base", {})
    if key not in cache:
        cache[key] = dict(_W["models"][key].parameters)
    return cache[key]


class _Budget(Exception):
    """The fit used its simulation budget."""


def fit_chain(chain: Chain, exp: Experiment | None = None, models=None, budget: int = 0,
              ftol: float = 1e-4, xtol: float = 1e-4, stderr: str = "exact",
              starts: list[dict] | None = None) -> dict:
    """Fit the free parameters of ``chain`` to the data (fit grid).

    Bounded least squares (trust-region reflective) in parameters normalised by their
    typical magnitude, with a forward-difference Jacobian computed here (step 1e-2 in
    normalised units) so that every simulation is counted: ``budget`` caps the runs
    (0: 12 (k + 1)); the best point seen is returned. ``starts``: other values of the
    free effect (warm starts), each run once; the fit starts from the best of them and
    the chain's own values. Standard errors from the Jacobian
    at the result (``stderr="exact"``; ``"last"``: the last Jacobian computed, ``""``:
    none): cov = s^2 (J^T J)^-1 with s^2 = sum r^2 / (N - k).
    """
    from scipy.optimize import least_squares
    exp = exp or _W["exp"]
    model = (models or _W["models"])[chain.key]
    base = dict(model.parameters) if models is not None else _model_base(chain.key)
    t_fit, idx = exp.t_fit, exp.fit_index
    meas = np.concatenate([exp.data.columns[s][idx] for s in exp.signals])
    sig = np.concatenate([np.full(len(idx), exp.sigma[s]) for s in exp.signals])
    values = [dict(v) for _, v in chain.items]
    specs = [chain.items[i][0].effect.params[p] for i, p in chain.free]
    k = len(specs)
    scale = np.array([sp.typical for sp in specs])
    lo = np.array([sp.min for sp in specs]) / scale
    hi = np.array([sp.max for sp in specs]) / scale
    theta0 = np.clip(np.array([values[i][p] for i, p in chain.free]) / scale, lo, hi)
    budget = budget or 12 * (k + 1)
    state = {"runs": 0, "fails": 0, "best": None, "best_c": np.inf, "last": None,
             "jac": None, "jac_at": None, "worst": None}
    start = _time.perf_counter()

    def unpack(theta):
        vals = [dict(v) for v in values]
        for (i, p), th, sc in zip(chain.free, theta, scale):
            vals[i][p] = float(th * sc)
        return vals

    def run(theta):
        key = np.asarray(theta, float).tobytes()
        if state["last"] is not None and state["last"][0] == key:
            return state["last"][1]
        if state["runs"] >= budget:
            raise _Budget()
        state["runs"] += 1
        try:
            sim = simulate_signals(model, exp, chain.overrides(base, unpack(theta)), t_fit)
            e = (np.concatenate([sim[s] for s in exp.signals]) - meas) / sig
            if not np.all(np.isfinite(e)):
                raise SolverError("non-finite outputs")
            c = float(e @ e)
            if c < state["best_c"]:
                state["best"], state["best_c"] = np.array(theta, float), c
            if state["worst"] is None or c > float(state["worst"] @ state["worst"]):
                state["worst"] = e
        except (SolverError, NetlistError, RuntimeError):
            state["fails"] += 1
            w = state["worst"] if state["worst"] is not None else np.full(len(meas), 1e3)
            e = np.abs(w) * 3 + 10.0
        state["last"] = (key, e)
        return e

    def jac(theta):
        theta = np.asarray(theta, float)
        e0 = run(theta)
        J = np.empty((len(e0), k))
        for j in range(k):
            h = 1e-2 * max(1.0, abs(theta[j]))
            if theta[j] + h > hi[j]:
                h = -h
            th = theta.copy()
            th[j] += h
            J[:, j] = (run(th) - e0) / h
        state["last"] = (theta.tobytes(), e0)
        state["jac"], state["jac_at"] = J, theta.copy()
        return J

    status = "ok"
    if k and starts:
        i_last = chain.free[-1][0]
        cands = [theta0] + [np.clip(np.array([st.get(p, values[i][p]) if i == i_last
                                              else values[i][p] for i, p in chain.free])
                                    / scale, lo, hi) for st in starts]
        costs = []
        for th in cands:
            e = run(th)
            costs.append(float(e @ e))
        theta0 = cands[int(np.argmin(costs))]
    if k:
        try:
            least_squares(run, theta0, jac=jac, bounds=(lo, hi), method="trf", x_scale=1.0,
                          xtol=xtol, ftol=ftol, gtol=1e-8, max_nfev=10 * budget)
        except _Budget:
            status = "ok (budget)"
        except Exception as exc:   # noqa: BLE001 - reported as a failed candidate
            return {"status": f"fit failed: {type(exc).__name__}: {exc}", "values": values,
                    "stderr": {}, "runs": state["runs"], "time": _time.perf_counter() - start}
    if state["best"] is None:
        try:
            run(theta0)
        except _Budget:
            pass
    if state["best"] is None:
        return {"status": "failed: no parameter set could be simulated", "values": values,
                "stderr": {}, "runs": state["runs"], "time": _time.perf_counter() - start}
    theta = state["best"]
    if state["fails"]:
        status += f" ({state['fails']} trial runs failed)"
    se = {}
    if k and stderr:
        J = state["jac"]
        if stderr == "exact" and (J is None or not np.allclose(state["jac_at"], theta)):
            budget = state["runs"] + k + 1
            try:
                J = jac(theta)
            except _Budget:
                J = state["jac"]
        if J is not None:
            s2 = state["best_c"] / max(len(meas) - k, 1)
            cov = np.linalg.pinv(J.T @ J) * s2
            for (i, p), v, sc in zip(chain.free, np.diag(cov), scale):
                se[(i, p)] = float(np.sqrt(max(v, 0.0)) * sc)
    vals = unpack(theta)
    # the per-signal cost at the best point (from the residual of that run)
    n = len(idx)
    sim_e = None
    if state["last"] is not None and state["last"][0] == theta.tobytes():
        sim_e = state["last"][1]
    if sim_e is None:
        state["last"] = None
        budget = state["runs"] + 1
        sim_e = run(theta)
    ms = {s: float(np.mean(sim_e[j * n:(j + 1) * n] ** 2)) for j, s in enumerate(exp.signals)}
    rmse = {s: float(np.sqrt(ms[s]) * exp.sigma[s]) for s in exp.signals}
    return {"status": status, "values": vals, "stderr": se, "runs": state["runs"],
            "cost": float(np.mean(list(ms.values()))), "ms": ms, "rmse": rmse, "k": k,
            "time": _time.perf_counter() - start,
            "at_bound": [p for (i, p), th, a, b in zip(chain.free, theta, lo, hi)
                         if min(th - a, b - th) < 1e-6 * max(1.0, abs(th))]}


def _fit_task(args):
    i, chain, kw = args
    return i, fit_chain(chain, **kw), os.getpid()


def run_fits(chains: list[Chain], jobs: int, kws: list[dict] | None = None):
    """Fit chains in parallel (fork: workers inherit the compiled models); the
    longest fits (most parameters) are started first, then in the given order."""
    kws = kws or [{} for _ in chains]
    order = sorted(range(len(chains)), key=lambda i: (-len(chains[i].free), i))
    tasks = [(i, chains[i], kws[i]) for i in order]
    out = [None] * len(chains)
    if jobs <= 1 or len(chains) <= 1 or "fork" not in mp.get_all_start_methods():
        for t in tasks:
            i, r, _ = _fit_task(t)
            out[i] = r
        return out
    ctx = mp.get_context("fork")
    with ProcessPoolExecutor(max_workers=min(jobs, len(chains)), mp_context=ctx) as pool:
        for i, r, _ in pool.map(_fit_task, tasks, chunksize=1):
            out[i] = r
    return out


# -- the workflow -------------------------------------------------------------------------
def _rank(e):
    return (e["score"] is None, e["score"] if e["score"] is not None else 0.0)


def _structure_key(doc) -> str:
    return fx.dump_netlist(doc)


class Diagnosis:
    """One diagnosis run; :meth:`run` returns the report dict (JSON shape of issue 5)."""

    def __init__(self, netlist, data: Measured, signals=None, drive=None, jobs=None,
                 max_effects: int = 2, fit_points: int = FIT_POINTS, log=None,
                 significance: float = SIGNIFICANCE, min_gain: float = MIN_GAIN,
                 effects: list[str] | None = None, jit: bool | None = None):
        self.exp, self.nominal = prepare(netlist, data, signals, drive, fit_points)
        if jit is None:
            from ..jit import find_compiler
            jit = find_compiler() is not None
        self.exp.jit = bool(jit)
        self.jobs = jobs or min(os.cpu_count() or 1, 8)
        self.max_effects = max_effects
        self.significance, self.min_gain = significance, min_gain
        self.log = log or (lambda msg: None)
        self.effect_ids = effects
        self.screen_iters = 4     # stage-1 budget: runs per (parameter + 1)
        self.refine = 3           # at most this many candidates refined per round ...
        self.refine_margin = 30.0  # ... those within max(30, 5 % of the best's dBIC) of it
        self.models: dict[str, object] = {}
        self.docs: dict[str, dict] = {}
        self.timing: dict[str, float] = {}

    # models per structure ------------------------------------------------------------
    def model_for(self, doc) -> str:
        """The compiled model of a structure (compiled once; with jit, also compiled to C
        and run once on the fit grid here, so forked workers inherit it ready)."""
        key = _structure_key(doc)
        if key not in self.models:
            if not self.models:
                model = self.nominal
            else:
                net = fx.netlist_from_doc(doc, self.exp.base_dir, "candidate")
                model = compile_model(net)
            if self.exp.jit:
                try:
                    simulate_signals(model, self.exp, {}, self.exp.t_fit, jit=True)
                except SolverError:
                    pass            # parameters of a failed run do not matter here
                except Exception as exc:   # noqa: BLE001 - no compiler: run interpreted
                    self.log(f"jit unavailable ({type(exc).__name__}); fits run interpreted")
                    self.exp.jit = False
            self.models[key] = model
            self.docs[key] = doc
        return key

    def candidates(self, base_doc, added) -> list[tuple[dict, fx.Placement]]:
        done = {pl.key for pl, _ in added}
        out = []
        ids = self.effect_ids or list(fx.EFFECTS)
        for eid in ids:
            eff = fx.get(eid)
            for at in eff.targets(base_doc):
                doc, pl = eff.place(base_doc, at)
                if pl.key in done:
                    continue
                out.append((doc, pl))
        return out

    def run(self) -> dict:
        from .localise import localise, order_candidates
        t0 = _time.perf_counter()
        exp = self.exp
        _W.clear()
        _W["exp"] = exp
        _W["models"] = self.models
        base_doc = exp.doc
        nominal_key = self.model_for(base_doc)
        try:
            res = self.nominal.simulate(t_grid=exp.t_full)
        except SolverError as exc:
            raise SolverError(f"the nominal model cannot be simulated on the data's time "
                              f"base: {exc}") from None
        nominal_sim = {s: np.asarray(res[s]) for s in exp.signals}
        baseline = evaluate(exp, nominal_sim)
        n_fit = len(exp.fit_index)
        base_fit = evaluate(exp, {s: v[exp.fit_index] for s, v in nominal_sim.items()},
                            exp.fit_index)
        base_score = bic(exp, base_fit["ms"], 0, n_fit)
        rmse = ", ".join(f"{s}: rmse {v:.3g}" for s, v in baseline["rmse"].items())
        self.log(f"baseline cost {baseline['cost']:.4g} ({rmse})")
        findings, features = localise(exp, res, nominal_sim)
        self.timing["compare"] = _time.perf_counter() - t0

        added: list[tuple[fx.Placement, dict]] = []
        added_stderr: dict = {}
        chain_key = nominal_key
        current = {"cost": base_fit["cost"], "score": base_score, "ms": base_fit["ms"], "k": 0}
        rounds = []
        for rnd in range(max(self.max_effects, 0)):
            tr = _time.perf_counter()
            cands = self.candidates(base_doc, added)
            cands = order_candidates(cands, features)
            chains, meta = [], []
            for prior, (doc, pl) in enumerate(cands):
                key = self.model_for(doc)
                base = dict(self.models[key].parameters)
                start = pl.start(base)
                items = [(p, dict(v)) for p, v in added] + [(pl, start)]
                free = [(len(items) - 1, p) for p in pl.effect.params]
                chains.append(Chain(key, items, free))
                meta.append((doc, pl, prior))
            self.timing[f"compile_{rnd + 1}"] = _time.perf_counter() - tr
            self.log(f"round {rnd + 1}: fitting {len(chains)} candidates on {self.jobs} "
                     f"process{'es' if self.jobs > 1 else ''}")
            # stage 1: every candidate, a short fit (about 4 Gauss-Newton iterations)
            kws = []
            for c in chains:
                pl, start = c.items[-1]
                scan = pl.effect.scan_starts(start)
                kws.append({"budget": self.screen_iters * (len(c.free) + 1) + len(scan),
                            "ftol": 1e-3, "xtol": 1e-3, "stderr": "last", "starts": scan})
            results = run_fits(chains, self.jobs, kws)
            table = []
            for (doc, pl, prior), chain, r in zip(meta, chains, results):
                entry = self._entry(pl, chain, r, n_fit, current)
                entry["fit"] = "screen"
                entry["prior_rank"] = prior + 1
                entry["_chain"], entry["_doc"], entry["_result"] = chain, doc, r
                table.append(entry)
            table.sort(key=_rank)
            self.timing[f"screen_{rnd + 1}"] = _time.perf_counter() - tr
            # stage 2: the best few fitted to convergence, from where stage 1 stopped
            top = []
            if table and table[0]["score"] is not None:
                lead = table[0]["delta_score"]
                margin = max(self.refine_margin, 0.05 * abs(min(lead, 0.0)))
                top = [e for e in table[:self.refine] if e["score"] is not None
                       and e["score"] - table[0]["score"] <= margin]
            if top:
                tq = _time.perf_counter()
                # the best candidate's extensions (an effect that nests it) are refined too
                lead = table[0]
                for e in table[1:]:
                    if all(e is not t for t in top) and e["score"] is not None and \
                            e["at"] == lead["at"] and lead["effect"] in fx.get(e["effect"]).nests:
                        top.append(e)
                chains2 = [Chain(e["_chain"].key, [(pl, dict(v)) for (pl, _), v in
                                                   zip(e["_chain"].items, e["_result"]["values"])],
                                 e["_chain"].free) for e in top]
                kws2 = []
                for e, c in zip(top, chains2):
                    eff = fx.get(e["effect"])
                    warm = [eff.warm_start(o["effect"], o["params"], e["params"])
                            for o in table if o["effect"] in eff.nests and o["params"]
                            and o["at"] == e["at"]]
                    kws2.append({"budget": 12 * (len(c.free) + 1) + len(warm), "ftol": 1e-5,
                                 "xtol": 1e-5, "stderr": "exact", "starts": warm})
                for e, c, r in zip(top, chains2, run_fits(chains2, self.jobs, kws2)):
                    if r.get("cost") is not None and r["cost"] <= e["cost"] * (1 + 1e-9):
                        pl = c.items[-1][0]
                        runs = e["runs"]
                        t_fit = e["fit_time"]
                        e.update(self._entry(pl, c, r, n_fit, current))
                        e["runs"] = runs + r["runs"]
                        e["fit_time"] = round(t_fit + r["time"], 3)
                        e["fit"] = "refined"
                        e["_chain"], e["_result"] = c, r
                self.timing[f"refine_{rnd + 1}"] = _time.perf_counter() - tq
            phi = self._rescore(table, current, n_fit)
            rounds.append(table)
            self.timing[f"round_{rnd + 1}"] = _time.perf_counter() - tr
            best = table[0] if table else None
            if best is None or best["score"] is None:
                break
            gain = 1 - best["cost"] / current["cost"] if current["cost"] > 0 else 0.0
            sig = (current["score"] - best["score"] > self.significance
                   and gain >= self.min_gain)
            self.log(f"  best {best['effect']} at {best['at']}: cost {best['cost']:.4g} "
                     f"(-{100 * gain:.0f} %), dBIC {best['score'] - current['score']:.1f}"
                     f" (dispersion {phi:.3g}) -> {'added' if sig else 'not significant'}")
            if not sig:
                break
            r = best["_result"]
            added = [(pl, dict(v)) for (pl, _), v in zip(best["_chain"].items, r["values"])]
            added_stderr.update(r["stderr"])
            base_doc, chain_key = best["_doc"], best["_chain"].key
            if len(added) > 1:       # refit every added parameter jointly
                tj = _time.perf_counter()
                joint = Chain(chain_key, added, [(i, p) for i, (pl, _) in enumerate(added)
                                                 for p in pl.effect.params])
                jr = fit_chain(joint, exp, self.models)
                self.timing[f"joint_{rnd + 1}"] = _time.perf_counter() - tj
                if "cost" in jr and jr["cost"] <= best["cost"]:
                    added = [(pl, dict(v)) for (pl, _), v in zip(added, jr["values"])]
                    added_stderr = dict(jr["stderr"])
                    r = jr
            k_added = sum(len(pl.effect.params) for pl, _ in added)
            current = {"cost": r["cost"], "ms": r["ms"], "k": k_added,
                       "score": bic(exp, r["ms"], k_added, n_fit)}
            if current["cost"] <= 1.05:      # at the noise floor: nothing left to explain
                self.log("  residuals are at the noise level")
                break

        # final model on the full grid
        final_sim, final_over = nominal_sim, {}
        if added:
            model = self.models[chain_key]
            ch = Chain(chain_key, added)
            final_over = ch.overrides(dict(model.parameters))
            try:
                res_f = model.simulate(t_grid=exp.t_full, params=final_over)
                final_sim = {s: np.asarray(res_f[s]) for s in exp.signals}
            except SolverError as exc:
                self.log(f"final model failed: {exc}")
        final = evaluate(exp, final_sim)
        self.timing["total"] = _time.perf_counter() - t0
        return self._report(baseline, final, findings, rounds, added, added_stderr, base_doc,
                            chain_key, final_over, nominal_sim, final_sim)

    def _rescore(self, table, current, n_fit) -> float:
        """Scores with the round's dispersion phi; sorts the table; updates current."""
        exp = self.exp
        N = n_fit * len(exp.signals)
        disp = [n_fit * sum(e["_ms"].values()) / max(N - e["_k"], 1)
                for e in table if e.get("_ms") is not None]
        phi = max(1.0, min(disp)) if disp else 1.0
        current["score"] = bic(exp, current["ms"], current["k"], n_fit, phi)
        for e in table:
            if e.get("_ms") is not None:
                e["score"] = bic(exp, e["_ms"], e["_k"], n_fit, phi)
                e["delta_score"] = e["score"] - current["score"]
            e["dispersion"] = phi
        table.sort(key=_rank)
        return phi

    def _entry(self, pl, chain, r, n_fit, current):
        k_total = sum(len(p.effect.params) for p, _ in chain.items)
        e = {"effect": pl.effect.id, "at": pl.at, "params": {}, "stderr": {}, "cost": None,
             "rmse": {}, "score": None, "delta_score": None, "status": r.get("status"),
             "runs": r.get("runs"), "fit_time": round(r.get("time", 0.0), 3)}
        i_last = len(chain.items) - 1
        if "cost" in r:
            e["params"] = {p: r["values"][i_last][p] for p in pl.effect.params}
            e["stderr"] = {p: r["stderr"].get((i_last, p), float("nan"))
                           for p in pl.effect.params}
            e["cost"], e["rmse"] = r["cost"], r["rmse"]
            e["score"] = bic(self.exp, r["ms"], k_total, n_fit)
            e["delta_score"] = e["score"] - current["score"]
            e["_ms"], e["_k"] = r["ms"], k_total
            if r.get("at_bound"):
                e["at_bound"] = r["at_bound"]
        return e

    def _report(self, baseline, final, findings, rounds, added, added_stderr, base_doc,
                chain_key, final_over, nominal_sim, final_sim):
        exp = self.exp

        def clean(entry):
            return {k: v for k, v in entry.items() if not k.startswith("_")}

        cands = [clean(e) for e in rounds[0]] if rounds else []
        added_out = []
        cur = dict(self.models[chain_key].parameters)
        for i, (pl, v) in enumerate(added):
            o = pl.overrides(v, cur)      # the component values the effect set
            cur.update(o)
            added_out.append({"effect": pl.effect.id, "at": pl.at,
                              "params": {p: v[p] for p in pl.effect.params},
                              "stderr": {p: added_stderr.get((i, p), float("nan"))
                                         for p in pl.effect.params},
                              "overrides": o})
        report = {
            "netlist": exp.netlist_file, "data": exp.data.file,
            "signals": exp.signals, "drive": exp.drive, "units": exp.units,
            "sigma": exp.sigma,
            "samples": len(exp.data.time), "fit_samples": int(len(exp.fit_index)),
            "baseline": {"cost": baseline["cost"], "rmse": baseline["rmse"],
                         "ms": baseline["ms"]},
            "findings": findings,
            "candidates": cands,
            "rounds": [[clean(e) for e in rnd] for rnd in rounds],
            "added": added_out,
            "final": {"cost": final["cost"], "rmse": final["rmse"], "ms": final["ms"]},
            "gap_ratio": final["cost"] / baseline["cost"] if baseline["cost"] > 0 else 1.0,
            "timing": {k: round(v, 3) for k, v in self.timing.items()},
            "jobs": self.jobs,
        }
        self.final_doc = fx.write_values(base_doc, final_over,
                                         fx.param_units(self.models[chain_key].netlist)) \
            if added else base_doc
        self.series = {"time": exp.data.time, "nominal": nominal_sim, "final": final_sim}
        self.report = report
        return report

    def repaired_netlist(self, out_path=None) -> str:
        """YAML text of the netlist with the added effects (driven inputs restored)."""
        import copy
        doc = copy.deepcopy(self.final_doc)
        for name, (table, target) in self.exp.drive_map.items():
            doc["components"].pop(table, None)
            doc["connections"] = [[target if r == f"{table}.y" else r for r in conn]
                                  for conn in doc["connections"]]
            doc["outputs"][name] = target
        added = self.report["added"]
        header = [f"repaired by: sepp-net diagnose {self.exp.netlist_file} --data "
                  f"{self.exp.data.file}"]
        from .report import fmt_params
        for a in added:
            header.append(f"added {a['effect']} at {a['at']}: {fmt_params(a)}")
        header.append(f"gap ratio {self.report['gap_ratio']:.3g}")
        out_dir = Path(out_path).parent if out_path else None
        return fx.dump_netlist(fx.absolutize(doc, self.exp.base_dir, out_dir),
                               "\n".join(header))


def diagnose(netlist, data: Measured, **kw) -> tuple[dict, Diagnosis]:
    """Run a diagnosis; returns (report, the Diagnosis object with figures' data)."""
    d = Diagnosis(netlist, data, **kw)
    return d.run(), d
