"""signal components: sources (constant, step, ramp, sine, square, triangle, trapezoid,
table), blocks (gain, sum, saturation, dead zone, first-order lag) and the PID."""
from . import blocks, pid, sources  # noqa: F401
