"""A solver failure exits with 3 and says when, which state, and what to try; a model with
events fails the same way (one run loop).
"""
import textwrap

import numpy as np
import pytest

import sepp_net
from sepp_net.cli import main

PARTS = '''
import casadi as ca
from sepp_net import Component, Param, State

class Blowup(Component, type_name="failtest.Blowup"):
    """der(x) = RATE: no solution past a finite time."""
    x0 = Param("1", default=1.0)
    x = State("1", start="x0", nominal=1.0)

    def equations(self):
        self.der(self.x, RATE)
'''
BLOWUP = "self.x ** 2"          # from x0 = 1: x = 1/(1 - t), explodes at t = 1
NAN = "-0.5 / ca.sqrt(self.x)"  # x^(3/2) = 1 - 0.75 t: x = 0 at t = 4/3 with an infinite
                                # rate, NaN below: IDAS fails at once, not after 200,000 steps

NET = """\
imports: [parts.py]
components:
  b: {type: failtest.Blowup}
simulation: {t_end: 2 s, output_step: 10 ms}
"""


def write_netlist(folder, rate):
    (folder / "parts.py").write_text(textwrap.dedent(PARTS).replace("RATE", rate))
    path = folder / "net.yaml"
    path.write_text(NET)
    return path


@pytest.fixture
def netlist(tmp_path):
    """The blow-up der(x) = x^2."""
    return write_netlist(tmp_path, BLOWUP)


@pytest.mark.parametrize("rate", [NAN, pytest.param(BLOWUP, marks=pytest.mark.slow)],
                         ids=["nan", "blowup"])
def test_solver_failure_exit_3_names_time_and_state(rate, tmp_path, capsys):
    """A model IDAS cannot integrate: exit 3, the message names the state b.x, the time
    and what to try, and the existing output file is left as it was."""
    netlist = write_netlist(tmp_path, rate)
    out = tmp_path / "out.csv"
    out.write_text("previous\n")
    code = main(["simulate", str(netlist), "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 3
    assert "Traceback" not in err
    assert "b.x" in err and "t = " in err and "try" in err
    assert out.read_text() == "previous\n"          # nothing overwritten


def test_solver_error_keeps_the_partial_result(netlist):
    model = sepp_net.compile(sepp_net.load(netlist))
    with pytest.raises(sepp_net.SolverError) as err:
        model.simulate()
    assert 0.5 < err.value.time <= 1.0
    part = err.value.partial
    assert part is not None and part.time[-1] == pytest.approx(err.value.time)
    assert part["b.x"][-1] == pytest.approx(1.0 / (1.0 - part.time[-1]), rel=1e-3)


EVENT_PARTS = PARTS + '''

class CountedBlowup(Component, type_name="failtest.CountedBlowup"):
    """Blowup with a when() that counts x crossing 2 (at t = 0.5 s from x0 = 1)."""
    x0 = Param("1", default=1.0)
    x = State("1", start="x0", nominal=1.0)
    n = Discrete("1", start=0.0)

    def equations(self):
        self.der(self.x, self.x ** 2)
        self.when(self.x - 2.0, {self.n: self.n + 1.0}, "up", name="two")
'''


def test_a_model_with_events_fails_the_same_way(tmp_path):
    """The run loop is one for models with and without events: with a when() clause the
    failure also names the state and keeps the partial result, x = 1/(1 - t) up to the
    failure, and the counter it fired at t = 0.5 s (x = 2)."""
    (tmp_path / "parts.py").write_text(textwrap.dedent(EVENT_PARTS.replace(
        "from sepp_net import Component, Param, State",
        "from sepp_net import Component, Discrete, Param, State")))
    path = tmp_path / "net.yaml"
    path.write_text(NET.replace("failtest.Blowup", "failtest.CountedBlowup"))
    model = sepp_net.compile(sepp_net.load(path))
    with pytest.raises(sepp_net.SolverError) as err:
        model.simulate()
    assert 0.5 < err.value.time <= 1.0 and "b.x" in str(err.value)
    part = err.value.partial
    assert part is not None and part.time[-1] == pytest.approx(err.value.time)
    k = int(np.searchsorted(part.time, 0.9))            # x = 10, before the blow-up
    assert part["b.x"][k] == pytest.approx(1.0 / (1.0 - part.time[k]), rel=1e-3)
    assert part["b.n"][part.time < 0.49].max() == 0.0 and part["b.n"][-1] == 1.0
