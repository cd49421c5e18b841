"""Frozen parameters: constants folded into a compiled DAE, and the states they make dead.

A model compiled with ``sepp_net.compile(net, frozen=...)`` keeps the parameter vector
``p`` of every run (same names, same order, same ``param_vector()``), but the frozen
entries' compile-time values are substituted into the equations, so CasADi folds them
(``0 * x`` is gone, ``if_else(ki == 0, ...)`` is decided) and the residual and Jacobian
Functions IDAS calls at every step are smaller. A run that gives a frozen parameter
another value is refused (compile again without freezing it).

Then a state becomes **structurally dead** when its derivative depends on nothing but
itself and vanishes at its (constant) initial value, ``f(x0) = 0``: by uniqueness of the
solution it stays at x0 for ever (the PID's integral with ki = 0, ``dI/dt = 0``, and its
derivative filter with kd = 0, ``dxd/dt = -xd`` from 0). Such a state is replaced by its
initial value everywhere and leaves the integrated vector; its name still evaluates
(to that constant) in a Result.

Which parameters: ``frozen=True`` freezes every component parameter whose value does not
depend on a netlist-level parameter (numbers written in the netlist and library defaults;
the ``parameters:`` block stays tunable, as a sweep of ``kp`` expects); a collection of
names freezes exactly those ('comp.param' or a netlist-level parameter name, which freezes
the component parameters computed from it).
"""
from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from .compiler import DAE
from .errors import NetlistError


def frozen_indices(dae: DAE, frozen) -> list[int]:
    """Indices into ``p`` of the parameters ``frozen`` selects (see the module doc)."""
    names = [s.name for s in dae.params]
    if frozen is True:
        q = dae.q if dae.q is not None else ca.SX(0, 1)
        return [k for k in range(len(names))
                if not q.numel() or not ca.depends_on(dae.p_of_q[k], q)]
    if isinstance(frozen, str):
        frozen = [frozen]
    index = {n: k for k, n in enumerate(names)}
    nets = {s.name: s for s in dae.netlist_params}
    chosen: set[int] = set()
    for name in frozen:
        if name in index:
            chosen.add(index[name])
        elif name in nets:
            sym = nets[name].sym
            chosen.update(k for k in range(len(names)) if ca.depends_on(dae.p_of_q[k], sym))
        else:
            raise NetlistError(f"frozen: unknown parameter '{name}'", file=None,
                               hint="a netlist parameter or 'component.param' "
                                    "(see Model.parameters)")
    return sorted(chosen)


def freeze(dae: DAE, pvec: np.ndarray, indices: list[int]) -> tuple[DAE, list[str]]:
    """(the DAE with ``p[indices]`` folded to ``pvec[indices]`` and its dead states
    removed, the names of the removed states)."""
    if not indices:
        return dae, []
    syms = ca.vertcat(*[dae.p[k] for k in indices])
    vals = ca.SX(ca.DM(pvec[indices]))
    ode, alg, x0, var = ca.substitute([dae.ode, dae.alg, dae.x0, dae.var_exprs], [syms], [vals])
    states, dead = list(dae.states), []
    while True:
        k = _dead_state(ode, x0, ca.vertcat(*[s.sym for s in states]), dae)
        if k is None:
            break
        keep = [i for i in range(len(states)) if i != k]
        value = x0[k]
        ode, alg, x0, var = ca.substitute([ode[keep], alg, x0[keep], var],
                                          [states[k].sym], [value])
        dead.append(states.pop(k).name)
    x = ca.vertcat(*[s.sym for s in states]) if states else ca.SX(0, 1)
    counts = {**dae.counts, "states": len(states)}
    return dataclasses.replace(dae, x=x, ode=ode if states else ca.SX(0, 1), alg=alg,
                               x0=x0 if states else ca.SX(0, 1), var_exprs=var,
                               states=states, counts=counts), dead


def _dead_state(ode, x0, x, dae: DAE) -> int | None:
    """The first state whose derivative uses only itself and is 0 at its constant start."""
    others = ca.vertcat(dae.t, dae.z, dae.p)
    for k in range(x.numel()):
        f = ode[k]
        if not x0[k].is_constant() or (others.numel() and ca.depends_on(f, others)):
            continue
        rest = ca.vertcat(*[x[i] for i in range(x.numel()) if i != k])
        if rest.numel() and ca.depends_on(f, rest):
            continue
        at_start = ca.substitute(f, x[k], x0[k])
        if at_start.is_zero() or (at_start.is_constant() and float(ca.evalf(at_start)) == 0.0):
            return k
    return None


def check_unchanged(pvec: np.ndarray, indices: list[int], values: np.ndarray,
                    names: list[str], file) -> None:
    """NetlistError when a run gives a frozen parameter another value than it was frozen at."""
    if not indices:
        return
    moved = [k for k, v in zip(indices, values) if pvec[k] != v]
    if moved:
        raise NetlistError(f"parameter '{names[moved[0]]}' was frozen at compile time "
                           f"({values[indices.index(moved[0])]:g}); this run sets "
                           f"{pvec[moved[0]]:g}", file=file,
                           hint="compile without frozen= (or without this name) to vary it")

