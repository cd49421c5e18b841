"""A physical domain the core has never seen, defined in test code alone: an
incompressible hydraulic domain (across p [Pa], through q [m^3/s], positive into the
component) with a pump, a laminar restriction and a spring-loaded piston accumulator.

The circuit: a pump draws Q from a tank (p_t) into a node that holds the accumulator
and a restriction G back to the tank. The accumulator's piston (area A, spring k, at
rest at p_t) stores the volume A x with p = p_t + k x / A, so it is a capacitance
C = A² / k: C dp/dt = Q − G (p − p_t). From p(0) = p_t the closed form is the
first-order exponential

    p(t) = p_t + (Q / G) (1 − exp(−t / τ)),   τ = C / G,   x(t) = A (p − p_t) / k.

Nothing here touches sepp_net/: the domain is registered with ``register_domain`` and the
components name it, ``Port("hydraulic")``, as a library would.
"""
import math

import numpy as np
import pytest

import sepp_net
from sepp_net import Component, Param, Port, State
from sepp_net.domains import Domain, Variable, domain, register_domain

HYDRAULIC = register_domain(Domain(
    "hydraulic",
    across=(Variable("p", "Pa", 1e5, "pressure"),),
    through=(Variable("q", "m^3/s", 1e-4, "volume flow rate"),),
    storage_hint="insert a restriction between them or merge them into one accumulator"))


class Tank(Component, type_name="hydraulic.Tank"):
    """A reservoir at the pressure p_t: it sets its node's p."""
    port = Port("hydraulic", storage=True)
    p_t = Param("Pa", default=1e5)

    def equations(self):
        self.eq(self.port.p, self.p_t)


class Pump(Component, type_name="hydraulic.Pump"):
    """An ideal flow source: Q from a to b, whatever the pressures."""
    a = Port("hydraulic")
    b = Port("hydraulic")
    Q = Param("m^3/s", default=1e-4)

    def equations(self):
        self.eq(self.a.q + self.b.q, 0.0)
        self.eq(self.b.q, -self.Q)


class Restriction(Component, type_name="hydraulic.Restriction"):
    """Laminar: q = G (p_a − p_b) from a to b."""
    a = Port("hydraulic")
    b = Port("hydraulic")
    G = Param("m^3/(s*Pa)", default=1e-11, min=0)

    def equations(self):
        self.eq(self.a.q + self.b.q, 0.0)
        self.eq(self.a.q, self.G * (self.a.p - self.b.p))


class Accumulator(Component, type_name="hydraulic.Accumulator"):
    """A spring-loaded piston: A dx/dt = q, p = p0 + k x / A (a storage: it sets p)."""
    port = Port("hydraulic", storage=True)
    A = Param("m^2", default=1e-3, min=0, min_open=True)
    k = Param("N/m", default=1e5, min=0, min_open=True)
    p0 = Param("Pa", default=1e5)
    x = State("m", start=0.0, nominal=0.1)

    def equations(self):
        self.der(self.x, self.port.q / self.A)
        self.eq(self.port.p, self.p0 + self.k * self.x / self.A)


def circuit(**values) -> sepp_net.Netlist:
    net = sepp_net.Netlist("hydraulic_charge")
    net.add("tank", "hydraulic.Tank")
    net.add("pump", "hydraulic.Pump", **values.pop("pump", {}))
    net.add("orifice", "hydraulic.Restriction", **values.pop("orifice", {}))
    net.add("acc", "hydraulic.Accumulator", **values.pop("acc", {}))
    net.connect("tank.port", "pump.a")
    net.connect("pump.b", "acc.port")
    net.connect("acc.port", "orifice.a")
    net.connect("orifice.b", "tank.port")
    return net


def test_the_accumulator_charges_as_a_first_order_lag():
    """p(t) = p_t + (Q/G)(1 − exp(−t/τ)) with τ = C/G = (A²/k)/G = 1 s, Q/G = 100 bar;
    the piston's x = A (p − p_t)/k; at t = τ the pressure has risen by 1 − 1/e."""
    A, k, G, Q, p_t = 1e-3, 1e5, 1e-11, 1e-4, 1e5
    model = sepp_net.compile(circuit())
    res = model.simulate(t_end=4.0, output_step=0.01, rtol=1e-9, atol=1e-12)
    tau = A ** 2 / k / G
    t = res.time
    expected = p_t + Q / G * (1 - np.exp(-t / tau))
    assert np.max(np.abs(res["acc.port.p"] - expected)) < 1e-6 * Q / G
    assert res["acc.x"] == pytest.approx(A * (expected - p_t) / k, rel=1e-6, abs=1e-9)
    i = int(np.argmin(np.abs(t - tau)))
    assert res["acc.port.p"][i] - p_t == pytest.approx(Q / G * (1 - math.exp(-1)), rel=1e-6)
    assert res["orifice.a.q"][-1] == pytest.approx(G * (expected[-1] - p_t), rel=1e-6)
    assert model.unit("acc.port.q") == "m^3/s"


def test_a_parameter_sweep_moves_tau_without_recompiling():
    """Doubling G halves τ and the final rise Q/G: p(1 s) − p_t = (Q/2G)(1 − e^{−2})."""
    A, k, G, Q = 1e-3, 1e5, 2e-11, 1e-4
    model = sepp_net.compile(circuit())
    res = model.simulate(t_end=1.0, output_step=0.5, params={"orifice.G": G},
                         rtol=1e-9, atol=1e-12)
    tau = A ** 2 / k / G
    assert res["acc.port.p"][-1] - 1e5 == pytest.approx(Q / G * (1 - math.exp(-1 / tau)),
                                                        rel=1e-6)


def test_two_accumulators_in_one_node_name_the_domains_hint():
    """Two storages in one hydraulic node: the error gives the domain's own hint and the
    registered two-port hydraulic elements that may go between them (one parameter
    each: by name)."""
    net = circuit()
    net.add("acc2", "hydraulic.Accumulator")
    net.connect("acc.port", "acc2.port")
    with pytest.raises(sepp_net.NetlistError) as err:
        sepp_net.compile(net)
    text = str(err.value)
    assert "merge them into one accumulator" in text
    assert "two-port hydraulic elements: hydraulic.Pump, hydraulic.Restriction" in text


def test_the_domain_is_known_by_name_and_a_typo_is_refused():
    """domain("hydraulic") is the registered object; "hydraulc" is a ValueError that
    suggests it; registering another domain under the name is refused."""
    assert domain("hydraulic") is HYDRAULIC
    with pytest.raises(ValueError, match="did you mean 'hydraulic'"):
        Port("hydraulc")
    register_domain(HYDRAULIC)                      # the same one again: harmless
    with pytest.raises(ValueError, match="already registered"):
        register_domain(Domain("hydraulic", across=(), through=()))
