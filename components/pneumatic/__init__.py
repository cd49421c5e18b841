"""Pneumatic components: sources, restrictions, volumes, cylinder, valves, sensors.

Importing this package registers every ``pneumatic.*`` type. The flow laws shared by the
components are in :mod:`.flow`.
"""
from . import flow  # noqa: F401
from . import sources, restrictions, volume, cylinder, valves, butterfly, sensors  # noqa: F401
from . import directional, pressure_valves, line, actuators  # noqa: F401
