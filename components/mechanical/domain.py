"""The mechanical domains: translational (position and velocity across, force through)
and rotational (angle and angular velocity across, torque through); through variables
are positive into the component. Positions are shown in mm, angles in degrees.
"""
from sepp_net.domains import Domain, Variable, register_domain

TRANSLATIONAL = register_domain(Domain(
    "translational",
    across=(Variable("x", "m", 0.1, "position", display="mm"),
            Variable("v", "m/s", 0.1, "velocity speed")),
    through=(Variable("f", "N", 100.0, "force"),),
    storage_hint="insert a compliance between them or merge them into one mass"))
ROTATIONAL = register_domain(Domain(
    "rotational",
    across=(Variable("phi", "rad", 1.0, "angle", display="deg"),
            Variable("w", "rad/s", 1.0, "angular velocity speed")),
    through=(Variable("tau", "N*m", 10.0, "torque"),),
    storage_hint="insert a torsional compliance between them or merge them into one inertia"))
