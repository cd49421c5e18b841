"""mechanical components: translational (mass, spring, damper, force, friction, end stop,
sensor), rotational (inertia, fixed, torque, spring, damper) and the stroke-to-angle linkage."""
from . import linkage, rotational, translational  # noqa: F401
