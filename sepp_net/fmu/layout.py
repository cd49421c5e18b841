"""What an FMU of a model holds: its variables (with value references) and its functions.

Value references come in blocks, in this order (the C wrapper ``c/fmu.c`` reads the
same blocks): independent parameters ``q``, inputs ``u``, calculated parameters, named
variables (the states first), state derivatives, outputs.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

import casadi as ca

from ..errors import UserError
from .params import FmuParam, fmu_parameters, fmu_unit


@dataclass
class Variable:
    name: str
    vr: int
    causality: str               # parameter, calculatedParameter, input, output, local
    variability: str             # tunable, continuous
    initial: str | None          # exact, calculated, or None (inputs)
    start: float | None = None
    unit: str = ""
    description: str = ""
    min: float | None = None
    max: float | None = None
    derivative: int | None = None     # 1-based index of the state variable (der(x))


@dataclass
class Layout:
    variables: list[Variable]
    functions: list[ca.Function]      # sp_ode, sp_alg, sp_x0, sp_vars, sp_calc
    sizes: dict[str, int]
    q_start: list[float]
    u_start: list[float]
    z_start: list[float]
    z_nominal: list[float]
    x_nominal: list[float]
    out_var: list[int]                # index in the named variables of each output
    rtol: float = 1e-6                # the embedded Co-Simulation solver's default
    outputs: list[int] = field(default_factory=list)        # value references
    derivatives: list[int] = field(default_factory=list)
    initial_unknowns: list[int] = field(default_factory=list)


def _param_var(f: FmuParam, vr, causality, variability, initial, start=True) -> Variable:
    return Variable(f.name, vr, causality, variability, initial,
                    f.start if start else None, f.unit, f.description, f.min, f.max)


def model_layout(model) -> Layout:
    """Variables and CasADi Functions of the FMU of ``model``."""
    dae, net = model.dae, model.netlist
    pars = fmu_parameters(model)
    q, u = pars.q, pars.u
    sub = lambda e: ca.substitute([e], [dae.p], [pars.p])[0] if dae.p.numel() else e  # noqa: E731
    t, x, z = dae.t, dae.x, dae.z
    jac = ca.densify(ca.jacobian(dae.alg, z)) if z.numel() else ca.SX(0, 0)
    functions = [
        ca.Function("sp_ode", [t, x, z, q, u], [sub(dae.ode)]),
        ca.Function("sp_alg", [t, x, z, q, u], [sub(dae.alg), sub(jac)]),
        ca.Function("sp_x0", [q, u], [sub(dae.x0)]),
        ca.Function("sp_vars", [t, x, z, q, u], [sub(dae.var_exprs)]),
        ca.Function("sp_calc", [q], [ca.vertcat(*[f.value for f in pars.calculated])
                                     if pars.calculated else ca.SX(0, 1)]),
    ]
    variables: list[Variable] = []
    vr = 0
    for f in pars.independent:
        variables.append(_param_var(f, vr, "parameter", "tunable", "exact")); vr += 1
    for f in pars.inputs:
        variables.append(_param_var(f, vr, "input", "continuous", None)); vr += 1
    calc0 = vr
    for f in pars.calculated:
        variables.append(_param_var(f, vr, "calculatedParameter", "tunable", "calculated",
                                    start=False)); vr += 1
    nx = len(dae.states)
    var0 = vr
    for k, name in enumerate(dae.var_names):
        variables.append(Variable(name, vr, "local", "continuous", "calculated",
                                  unit=fmu_unit(dae.var_units.get(name, "1")),
                                  description=_doc(net, name)))
        vr += 1
    der0 = vr
    for k in range(nx):
        s = variables[var0 + k]
        variables.append(Variable(f"der({s.name})", vr, "local", "continuous", "calculated",
                                  unit=_per_second(s.unit), derivative=var0 + k + 1))
        vr += 1
    index = {n: k for k, n in enumerate(dae.var_names)}
    out_var, outputs = [], []
    for alias, target in dae.aliases.items():
        k = index[target]
        variables.append(Variable(alias, vr, "output", "continuous", "calculated",
                                  unit=variables[var0 + k].unit, description=f"= {target}"))
        out_var.append(k); outputs.append(vr); vr += 1
    _check_names(variables)
    lay = Layout(variables, functions,
                 dict(NQ=len(pars.independent), NU=len(pars.inputs), NC=len(pars.calculated),
                      NX=nx, NZ=len(dae.algebraics), NV=len(dae.var_names), NO=len(outputs)),
                 [f.start for f in pars.independent], [f.start for f in pars.inputs],
                 [float(s.start) for s in dae.algebraics],
                 [float(s.nominal) for s in dae.algebraics],
                 [float(s.nominal) for s in dae.states], out_var,
                 rtol=float(net.simulation.get("rtol", 1e-6)), outputs=outputs)
    lay.derivatives = list(range(der0, der0 + nx))
    lay.initial_unknowns = sorted(outputs + list(range(calc0, var0)) + lay.derivatives
                                  + list(range(var0, var0 + nx)))
    return lay


# FMI 2.0 §2.2.9, variableNamingConvention="structured": identifiers joined by dots
# (q-names, quoted, are allowed too, but no netlist name needs one), or der(name)
_BASE = r"[A-Za-z_][A-Za-z0-9_]*"
_STRUCTURED = re.compile(rf"^(der\()?{_BASE}(\.{_BASE})*(?(1)\))$")


def _check_names(variables):
    seen: dict[str, str] = {}
    for v in variables:
        if not _STRUCTURED.match(v.name):
            raise UserError(f"the FMU variable name {v.name!r} ({v.causality}) is not an "
                            "FMI structured name (letters, digits and _, not starting with a "
                            "digit, joined by dots); rename it in the netlist")
        if v.name in seen:
            raise UserError(f"the FMU would have two variables named '{v.name}' (a "
                            f"{seen[v.name]} and a {v.causality}); rename the output, input "
                            "or netlist parameter")
        seen[v.name] = v.causality


def _doc(net, name: str) -> str:
    """The doc of the declaration a named variable comes from ('comp.item')."""
    comp, _, item = name.rpartition(".")
    spec = net.components.get(comp)
    decl = spec.cls.declarations.get(item) if spec else None
    return getattr(decl, "doc", "") or ""


def _per_second(unit: str) -> str:
    if not unit:
        return "1/s"
    return f"{unit}/s" if unit.replace("^", "").replace("_", "").isalnum() else f"({unit})/s"
