"""Rotational mechanics: inertia, fixed shaft, torque source, torsional spring and damper.

Same sign convention as translational: ``tau`` is positive *into* the component (the
torque the node exerts on it). An inertia obeys ``J dw/dt = flange.tau``; a torque
source that drives its node with T has ``flange.tau = -T``.
"""
from __future__ import annotations

from sepp_net.component import Component, Input, Param, Port, State, Var


class RotationalCompliant(Component):
    """Base of a massless two-shaft rotational element (MSL ``Rotational.PartialCompliant``).

    Shafts a and b; a subclass declares a Var ``T`` (its torque, > 0 when it turns a
    towards b) and defines :meth:`torque`; the base writes ``T = torque()``,
    ``tau_a = T``, ``tau_b = -T``.
    """
    a = Port("rotational", doc="shaft a")
    b = Port("rotational", doc="shaft b")

    def torque(self):
        """The element's torque T as an expression of the shaft variables."""
        raise TypeError(f"{type(self).__name__} must define torque()")

    def equations(self):
        self.eq(self.T, self.torque())
        self.eq(self.a.tau, self.T)
        self.eq(self.b.tau, -self.T)


class Inertia(Component, type_name="mechanical.Inertia"):
    """Rotational inertia: ``J dw/dt = flange.tau``, ``dphi/dt = w``.

    Units: J [kg*m^2], phi [rad], w [rad/s]. Source: Newton–Euler;
    docs/physics.md §Butterfly valve and linkage
    (disc inertia J of the butterfly valve).
    """
    flange = Port("rotational", storage=True, doc="the inertia's shaft (phi, w)")
    J = Param("kg*m^2", default=1.0, min=0, min_open=True, doc="moment of inertia")
    phi0 = Param("rad", default=0.0, doc="initial angle")
    w0 = Param("rad/s", default=0.0, doc="initial angular velocity")
    phi = State("rad", start="phi0", nominal=1.0, doc="angle")
    w = State("rad/s", start="w0", nominal=1.0, doc="angular velocity")

    def equations(self):
        self.eq(self.flange.phi, self.phi)
        self.eq(self.flange.w, self.w)
        self.der(self.phi, self.w)
        self.der(self.w, self.flange.tau / self.J)


class RotationalFixed(Component, type_name="mechanical.RotationalFixed"):
    """Fixed shaft: ``phi = phi0``, ``w = 0``; takes any reaction torque.

    Units: phi0 [rad]. Source: Modelica.Mechanics.Rotational.Components.Fixed.
    """
    flange = Port("rotational", storage=True, doc="the fixed shaft")
    phi0 = Param("rad", default=0.0, doc="angle of the fixed shaft")

    def equations(self):
        self.eq(self.flange.phi, self.phi0)
        self.eq(self.flange.w, 0.0)


class Torque(Component, type_name="mechanical.Torque"):
    """Ideal torque source: drives its node with ``tau + tau_in`` (in +phi).

    ``flange.tau = -(tau + tau_in)``; ``tau_in`` is an optional signal (0 when open).
    Units: [N*m]. Source: Modelica.Mechanics.Rotational.Sources.Torque;
    docs/physics.md §Butterfly valve and linkage
    (load torque on the butterfly disc).
    """
    flange = Port("rotational", doc="the shaft the torque acts on")
    tau = Param("N*m", default=0.0, doc="constant torque on the node, in +phi")
    tau_in = Input("N*m", default=0.0, doc="additional torque from a signal (0 when open)")

    def equations(self):
        self.eq(self.flange.tau, -(self.tau + self.tau_in))


class RotationalSpring(RotationalCompliant, type_name="mechanical.RotationalSpring"):
    """Torsional spring: ``T = k (phi_a - phi_b - phi_rel0)``, ``tau_a = T``, ``tau_b = -T``.

    Units: k [N*m/rad], angles [rad]. Source: Hooke's law (torsion).
    """
    k = Param("N*m/rad", default=1.0, min=0, doc="torsional stiffness")
    phi_rel0 = Param("rad", default=0.0, doc="unstressed relative angle phi_a - phi_b")
    T = Var("N*m", nominal=10.0, doc="spring torque, > 0 when phi_a - phi_b > phi_rel0")

    def torque(self):
        return self.k * (self.a.phi - self.b.phi - self.phi_rel0)


class RotationalDamper(RotationalCompliant, type_name="mechanical.RotationalDamper"):
    """Torsional viscous damper: ``T = d (w_a - w_b)``, ``tau_a = T``, ``tau_b = -T``.

    Units: d [N*m*s/rad]. Source: linear viscous damping (bearing friction).
    """
    d = Param("N*m*s/rad", default=1.0, min=0, doc="damping coefficient")
    T = Var("N*m", nominal=10.0, doc="damper torque, > 0 when w_a > w_b")

    def torque(self):
        return self.d * (self.a.w - self.b.w)
