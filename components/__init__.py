"""The sepp-net component library (installed as ``sepp_net.components``).

Importing it registers its domains (pneumatic, translational, rotational, thermal),
every type: ``pneumatic.*``, ``mechanical.*``, ``signal.*``, and
the effects the diagnosis may add to them (:mod:`.effects`).
"""
from . import thermal, mechanical, pneumatic, signal  # noqa: F401  (domains first: pneumatic
#                                                      components have mechanical ports)
from . import effects  # noqa: F401  (after the components it refers to)
