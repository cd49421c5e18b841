"""signal components: sources (constant, step, ramp, sine, square, triangle, trapezoid,
table, CSV file, band-limited noise), blocks (gain, sum, saturation, dead zone, first-order
lag), lookup tables, linear dynamics (transfer function, Padé delay, limited integrator,
derivative, rate limiter), smooth comparison and logic, and the PIDs."""
from . import blocks, dynamics, limpid, logic, noise, pid, sources, table  # noqa: F401
