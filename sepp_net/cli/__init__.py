"""The ``sepp-net`` command: one module per command family (``main``: simulate, check,
components; ``analysis``: sweep, bode, steady, static, plot; ``diagnose``: effects,
diagnose; ``fmu``: export). Nothing outside this package imports it."""
from .main import main

__all__ = ["main"]
