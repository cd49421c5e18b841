"""The measurement model: which signal a data column is, and through which sensor.

A netlist may say what its measured columns are with a top-level ``measured:`` block::

    measured:
      x: {sensor: transducer.y, gain: 25 V/m, unit: m}   # x [m] = transducer.y / 25 V/m

The column ``x`` of measured data is then *what the sensor reported*: the output
``transducer.y`` of the model divided by the nominal ``gain`` the test stand uses to
convert it (a number, or a quantity whose unit is the sensor output's unit per
``unit``), in ``unit`` (the SI unit the data column is read in, see :mod:`.units`).
Without an entry a column is compared with the netlist output of its name, the
physical quantity itself (an ideal sensor). ``gain`` stays the nominal one: an effect
that changes the sensor (offset, gain error, lag, dead time) changes the reading, and
-- because a controller wired to the same sensor reads the same output -- what the
controller sees too, as on the real stand. The component of ``sensor`` is where the
library's sensor effects are placed (:func:`sensors`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from ..units import ANY, UnitError, to_si


@dataclass(frozen=True)
class Reading:
    """Data column ``column`` = model output ``source`` / ``gain``, in SI ``unit``."""
    column: str
    source: str
    gain: float
    unit: str

    @property
    def sensor(self) -> str:
        """The component that reports the reading."""
        return self.source.rsplit(".", 1)[0]

    def of(self, res) -> np.ndarray:
        """The reading in a simulation result ``res``."""
        return np.asarray(res[self.source], float) / self.gain


def readings(doc: dict, file: str = "<netlist>") -> dict[str, Reading]:
    """The ``measured:`` block of a netlist document, checked (a :class:`UserError`
    that names the entry)."""
    block = doc.get("measured")
    if block is None:
        return {}
    if not isinstance(block, dict):
        raise UserError(f"{file}: measured: must map data columns to "
                        "{sensor: component.output, gain: ..., unit: ...}")
    comps = doc.get("components") or {}
    return {str(col): _reading(file, str(col), entry, comps) for col, entry in block.items()}


def _reading(file: str, col: str, entry, comps) -> Reading:
    where = f"{file}: measured: {col}"
    if isinstance(entry, str):
        entry = {"sensor": entry}
    if not isinstance(entry, dict) or "sensor" not in entry:
        raise UserError(f"{where}: expected {{sensor: component.output, gain: ..., unit: ...}}")
    extra = set(entry) - {"sensor", "gain", "unit"}
    if extra:
        raise UserError(f"{where}: unknown key '{sorted(extra)[0]}' (keys: sensor, gain, unit)")
    source = str(entry["sensor"])
    comp = source.rsplit(".", 1)[0] if "." in source else ""
    if comp not in comps:
        raise UserError(f"{where}: sensor '{source}' is not an output of a top-level "
                        "component (write component.output, e.g. transducer.y)")
    u = str(entry.get("unit", "1"))
    try:
        si = to_si(f"1 {u}", ANY) if u not in ("1", "") else 1.0
        gain = to_si(entry.get("gain", 1.0), ANY)
    except UnitError as exc:
        raise UserError(f"{where}: {exc}") from None
    if abs(si - 1.0) > 1e-12:
        raise UserError(f"{where}: unit '{u}' is not an SI unit (m, Pa, V, m/s: the data "
                        "are converted to SI when read, see --units)")
    if not np.isfinite(gain) or gain == 0:
        raise UserError(f"{where}: gain must be a finite, non-zero number")
    return Reading(col, source, float(gain), u)


def sensors(doc: dict) -> list[str]:
    """The components named as sensors in ``measured:`` (where sensor effects go)."""
    try:
        found = readings(doc)
    except UserError:
        return []
    return list(dict.fromkeys(r.sensor for r in found.values()))


def measured_units(doc: dict) -> dict[str, str]:
    """{column: unit} of the readings ``measured:`` declares."""
    return {c: r.unit for c, r in readings(doc).items()}
