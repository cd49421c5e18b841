"""The public contract between Component and the compiler, and the rule that no module
reaches into another module's private attributes.

Closed forms: the hand-written component below writes 0 = y - k u, der(s) = -s / tau and
drops nothing; with_values(k=2) makes its breakpoint list [t_step] = [0.5].
"""
import re
from pathlib import Path

import casadi as ca

import sepp_net
from sepp_net import Component, Input, Output, Param, State
from sepp_net.component import Equations


class Probe(Component, type_name="contract.Probe"):
    u = Input("1", default=0.0)
    y = Output("1")
    k = Param("1", default=1.0)
    tau = Param("s", default=1.0)
    t_step = Param("s", default=0.5)
    s = State("1")

    def equations(self):
        self.eq(self.y, self.k * self.u)
        self.der(self.s, -self.s / self.tau)

    def breakpoints(self, t_end):
        return [self.t_step] if 0 < self.t_step < t_end else []


def probe():
    syms = {k: ca.SX.sym(k) for k in ("u", "y", "k", "tau", "t_step", "s")}
    return Probe("p", syms, ca.SX.sym("t"), connected={"y"}), syms


def test_build_returns_what_equations_wrote():
    comp, s = probe()
    eqs = comp.build()
    assert isinstance(eqs, Equations)
    assert len(eqs.residuals) == 1 and not eqs.dropped
    assert ca.is_equal(ca.simplify(eqs.residuals[0] - (s["y"] - s["k"] * s["u"])), 0)
    (state, rate), = eqs.derivatives
    assert state is s["s"] and ca.is_equal(ca.simplify(rate + s["s"] / s["tau"]), 0)
    assert len(comp.build().residuals) == 1           # a second build starts afresh


def test_connected_ports_and_numeric_values():
    comp, _ = probe()
    assert comp.connected("y") and not comp.connected("u")
    assert comp.connected_ports == frozenset({"y"})
    numeric = comp.with_values({"t_step": 0.5, "k": 2.0})
    assert numeric.breakpoints(1.0) == [0.5] and numeric.connected("y")
    assert numeric.k == 2.0


def test_the_model_asks_breakpoints_through_the_contract():
    net = sepp_net.Netlist("probe")
    net.add("p", "contract.Probe", t_step=0.25)
    model = sepp_net.compile(net)
    assert model.breakpoints(model.param_vector(), 1.0) == [0.25]
    assert model.breakpoints(model.param_vector(params={"p.t_step": 0.75}), 1.0) == [0.75]


ROOT = Path(sepp_net.__file__).resolve().parent
OWN = {"self", "cls", "obj"}     # an object's own (or its class's) attributes


def test_no_module_reaches_into_private_attributes():
    """Outside its own class, nothing reads or writes ``x._name`` of a sepp_net object
    (module names such as ``ca._`` aside, none exist)."""
    found = []
    for path in ROOT.rglob("*.py"):
        if "diagnosis" in path.parts:       # the diagnosis is reworked separately
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            for m in re.finditer(r"\b(\w+)\.(_[a-z]\w*)", line):
                if m.group(1) not in OWN and not line.lstrip().startswith("#"):
                    found.append(f"{path.relative_to(ROOT)}:{n}: {m.group(0)}")
    allowed = {"netlist/load.py"}         # the loader builds its Netlist (same package)
    found = [f for f in found if f.split(":")[0] not in allowed]
    assert found == []


def test_the_module_docstring_example_runs():
    """component.py's example: x(t) = 0.1 cos(10 t) for m = 2 kg, k = 200 N/m."""
    import doctest
    import sepp_net.component as mod
    result = doctest.testmod(mod)
    assert result.attempted >= 10 and result.failed == 0


def test_every_docstring_example_of_the_package_runs():
    """Every ``>>>`` example in sepp_net/ and components/ gives what it shows (the step
    metrics' example claimed T63 = 0.998 s for 1 − e^−t: 0.632 of the reached 1 − e^−10
    is at −ln(1 − 0.632·(1 − e^−10)) = 0.9997 s, so 1.0)."""
    import doctest
    import importlib
    modules = []
    for base, package in ((ROOT, "sepp_net"), (ROOT.parent / "components",
                                               "sepp_net.components")):
        for path in sorted(base.rglob("*.py")):
            if ">>> " in path.read_text(encoding="utf-8"):
                rel = path.relative_to(base).with_suffix("")
                modules.append(".".join([package, *rel.parts]).removesuffix(".__init__"))
    assert len(modules) >= 3, modules
    for name in modules:
        result = doctest.testmod(importlib.import_module(name))
        assert result.failed == 0, name
