"""The sepp-net component library (installed as ``sepp_net.components``).

Importing it registers every type: ``pneumatic.*``, ``mechanical.*``, ``signal.*``.
"""
from . import mechanical, pneumatic, signal  # noqa: F401
