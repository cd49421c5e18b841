"""A composite component: a mass on a spring to a fixed point, built from library parts
(docs/custom_components.md, "Composite components"; tests/test_compile_composition.py runs it)."""
from sepp_net import Component, Param, Part, Port


class Oscillator(Component, type_name="custom.Oscillator"):
    """A mass on a spring to a fixed point: x(t) = x0 cos(sqrt(k/m) t) when left alone.
    Its flange is the mass's."""
    flange = Port("translational", doc="the moving mass")
    k = Param("N/m", default=200.0, min=0, doc="spring stiffness")
    x0 = Param("m", default=0.1, doc="initial position of the mass")
    mass = Part("mechanical.Mass", m="2 kg", x0="x0")
    spring = Part("mechanical.Spring", k="k")
    ground = Part("mechanical.Fixed")
    connections = (("flange", "mass.flange", "spring.a"), ("spring.b", "ground.flange"))
