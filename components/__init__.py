"""The sepp-net component library (installed as ``sepp_net.components``).

Importing it registers every type: ``pneumatic.*``, ``mechanical.*``, ``signal.*``, and
the effects the diagnosis may add to them (:mod:`.effects`).
"""
from . import mechanical, pneumatic, signal  # noqa: F401
from . import effects  # noqa: F401  (after the components it refers to)
