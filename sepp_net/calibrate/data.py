"""Measured data: read and validate a CSV, estimate its noise.

Format: a header line with a ``time`` column [s] and one column per measured signal,
named like the netlist's outputs (``x``, ``pA`` ...); any sampling (need not be
uniform); lines starting with ``#`` are comments. Values are in SI units (m, Pa
absolute, V, m/s) unless a column says its unit in the header, ``x [mm]``,
``pA [bar]``, or ``pA [bar(g)]`` / ``pA [barg]`` for gauge pressure (relative to the
standard atmosphere, 101325 Pa), or ``units=`` gives it (``--units x=mm,pA=barg``);
``rename=`` maps the file's column names to the netlist's (``--map Pos_mm=x``). The
values are converted to SI when read. Every mistake is a :class:`DataError` (exit
status 2) that names the file, the line and the column.
"""
from __future__ import annotations

import csv
import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import UserError
from .. import units
from ..units import ANY, P_ATM, UnitError, display_unit, named_unit_of, unit

STANDARD_ATMOSPHERE = P_ATM      # Pa (ISO 2533): the zero of a gauge pressure
_UNIT_IN_HEADER = re.compile(r"^(.*?)\s*\[([^\]]*)\]$")


class DataError(UserError):
    """A mistake in measured data (exit status 2)."""


@dataclass
class Measured:
    """Measured time series: ``time`` (strictly increasing) and ``columns`` by name."""
    time: np.ndarray
    columns: dict[str, np.ndarray]
    file: str = "<data>"
    lines: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # file line per row
    units: dict[str, str] = field(default_factory=dict)   # unit a column was written in
    t_shift: float = 0.0        # subtracted from the file's time (record start -> t = 0)
    header_line: int = 1        # the file's line that names the columns

    @property
    def names(self) -> list[str]:
        return list(self.columns)

    def __getitem__(self, name):
        return self.time if name == "time" else self.columns[name]

    def __len__(self):
        return len(self.time)


def read_csv(path: str | Path, *, from_zero: bool = True, units: dict | None = None,
             rename: dict | None = None) -> Measured:
    """Read and validate measured data; raises :class:`DataError` saying where.

    ``from_zero``: the data are compared with a model run from t = 0: a record whose
    clock starts before 0, or later than 10 % of its duration (a logger's clock), is
    shifted to start at t = 0 (``Measured.t_shift``); one that starts shortly after 0
    (a cropped start) keeps its times. The ``plot`` command reads any result CSV with
    ``from_zero=False``. ``units`` / ``rename``: see the module docstring."""
    file = str(path)
    rows, lines = _rows(Path(path))
    hline = lines[0]
    header, written = _names_and_units(file, rows[0], hline, dict(rename or {}))
    written.update(_checked_units(file, hline, header, units or {}, dict(rename or {})))
    _check_header(file, header, hline)
    body = rows[1:]
    if len(body) < 2:
        raise DataError(f"{file}: need at least 2 data rows, found {len(body)}")
    values = _numbers(file, header, body, lines[1:])
    return _measured(file, header, written, values, np.array(lines[1:]), hline, from_zero)


def from_columns(columns: dict, *, file: str = "<data>", from_zero: bool = True,
                 units: dict | None = None, rename: dict | None = None) -> Measured:
    """Measured data from arrays: ``columns`` {name: values} with a ``time`` column,
    checked and converted as :func:`read_csv` does a file (names may carry their unit,
    ``"x [mm]"``; row k is called line k + 1 in messages)."""
    header, written = _names_and_units(file, list(columns), 1, dict(rename or {}))
    written.update(_checked_units(file, 1, header, units or {}, dict(rename or {})))
    _check_header(file, header, 1)
    try:
        values = np.column_stack([np.asarray(v, dtype=float).ravel()
                                  for v in columns.values()])
    except ValueError as exc:
        raise DataError(f"{file}: the columns are not numbers of one length ({exc})") from None
    if len(values) < 2:
        raise DataError(f"{file}: need at least 2 data rows, found {len(values)}")
    bad = np.argwhere(~np.isfinite(values))
    if len(bad):
        raise DataError(f"{file}:{bad[0][0] + 1}: column '{header[bad[0][1]]}' is "
                        f"{values[tuple(bad[0])]} (NaN or infinite values are not allowed: "
                        "drop or interpolate the sample)")
    return _measured(file, header, written, values, np.arange(1, len(values) + 1), 1,
                     from_zero)


def _measured(file, header, written, values, rowlines, hline, from_zero) -> Measured:
    """The checked table as :class:`Measured`: units converted to SI, time checked and,
    with ``from_zero``, a logger's clock shifted to start at 0 (:func:`read_csv`)."""
    for k, name in enumerate(header):
        if written.get(name):
            try:
                factor, offset = si_conversion(written[name])
            except UnitError:
                raise DataError(f"{file}:{hline}: column '{name}': unknown unit "
                                f"'{written[name]}' (write e.g. 'x [mm]', 'pA [bar]', "
                                "'pA [barg]')") from None
            values[:, k] = values[:, k] * factor + offset
    t = values[:, header.index("time")]
    _check_time(file, t, rowlines)
    shift = 0.0
    if from_zero and (t[0] < 0 or t[0] > 0.1 * (t[-1] - t[0])):
        shift = float(t[0])
    cols = {h: values[:, k].copy() for k, h in enumerate(header) if h != "time"}
    if not cols:
        raise DataError(f"{file}:{hline}: no measured signals besides 'time'")
    return Measured(t - shift, cols, file, rowlines,
                    {h: u for h, u in written.items() if u and h in cols}, shift, hline)


def si_conversion(unit_text: str) -> tuple[float, float]:
    """(factor, offset): SI value = written value * factor + offset for a unit as
    written in a header or ``--units`` (:func:`sepp_net.units.si_conversion`, the one
    reading of units: a gauge pressure is relative to the standard atmosphere, a
    temperature in degC or degF an affine map). UnitError if unknown."""
    return units.si_conversion(unit_text, STANDARD_ATMOSPHERE)


def check_unit(data: Measured, column: str, si: str) -> None:
    """A column written in a unit of another dimension than the model's ``si`` unit
    ('x [bar]' for a position in m) is a :class:`DataError` (a pure number, ``1``,
    takes any unit)."""
    written = data.units.get(column)
    if not written or si in ("", "1", "-", ANY):
        return
    text = units.unmarked(written)
    if unit(text).dimensionality == unit(si).dimensionality:
        return
    example = display_unit(si)[1] or si
    raise DataError(f"{data.file}:{data.header_line}: column '{column}' is in {written}, "
                    f"a unit of {named_unit_of(unit(text).dimensionality)}, but the model's "
                    f"{column} is in {si} (write a unit of {si}: '{column} [{example}]' in "
                    f"the header or --units {column}={example})")


def _names_and_units(file, header, hline, rename) -> tuple[list[str], dict[str, str]]:
    """Header cells split into names and units (``x [mm]``), names renamed."""
    names, units = [], {}
    for cell in header:
        m = _UNIT_IN_HEADER.match(cell)
        name, written = (m.group(1).strip(), m.group(2).strip()) if m else (cell, "")
        name = rename.pop(name, name)
        names.append(name)
        if written:
            units[name] = written
    if rename:
        old = next(iter(rename))
        raise DataError(f"{file}:{hline}: --map {old}={rename[old]}: the data have no column "
                        f"'{old}'" + closest(old, [c for c in header]))
    return names, units


def _checked_units(file, hline, names, units, rename) -> dict[str, str]:
    """``units`` ({column: unit}) checked: known columns (by the netlist's name or the
    file's, renamed by ``rename``); the units are checked when converted."""
    out = {}
    for name, text in units.items():
        new = name if name in names else rename.get(name)
        if new not in names:
            raise DataError(f"{file}:{hline}: --units {name}={text}: the data have no "
                            f"column '{name}'" + closest(name, names))
        out[new] = text
    return out


def _rows(path: Path) -> tuple[list[list[str]], list[int]]:
    """The non-empty, non-comment CSV rows (cells stripped) and their line numbers."""
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")     # a spreadsheet's byte order mark
    except FileNotFoundError:
        raise DataError(f"{file}: data file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{file}: cannot read the data: {exc}") from None
    rows, lines = [], []
    for lineno, row in enumerate(csv.reader(text.splitlines()), start=1):
        if not row or all(not c.strip() for c in row) or row[0].lstrip().startswith("#"):
            continue
        rows.append([c.strip() for c in row])
        lines.append(lineno)
    if not rows:
        raise DataError(f"{file}: the data file is empty")
    sep = next((c for c in (";", "\t") if len(rows[0]) == 1 and c in rows[0][0]), None)
    if sep:
        raise DataError(f"{file}:{lines[0]}: the columns are separated by "
                        f"{'tabs' if sep == chr(9) else repr(sep)}, not commas (write the "
                        "file as comma-separated values, with '.' as the decimal point)")
    return rows, lines


def _check_header(file: str, header: list[str], hline: int) -> None:
    """Every column named once, one of them 'time' (a hint when it is called 't' ...)."""
    seen = {}
    for k, name in enumerate(header):
        if not name:
            raise DataError(f"{file}:{hline}: column {k + 1} has no name")
        if name in seen:
            raise DataError(f"{file}:{hline}: column '{name}' appears twice "
                            f"(columns {seen[name] + 1} and {k + 1})")
        seen[name] = k
    if "time" in header:
        return
    lower = [h.lower() for h in header]
    close = difflib.get_close_matches("time", lower, n=1, cutoff=0.5)
    likely = [h for h, lo in zip(header, lower)
              if lo in ("t", "t [s]", "t_s", "time [s]", "time_s", "seconds", "sec", "s")]
    hint = ""
    if close or likely:
        name = header[lower.index(close[0])] if close else likely[0]
        hint = f"; rename '{name}' to 'time' (in seconds) or --map {name}=time"
    raise DataError(f"{file}:{hline}: no 'time' column (columns: {', '.join(header)})"
                    + (hint or "; the first line must name the columns, one of them "
                               "'time' in seconds (or --map COLUMN=time)"))


def _numbers(file: str, header: list[str], body: list[list[str]], lines: list[int]):
    """The data rows as a float array (rows x columns), every cell a finite number."""
    m = len(header)
    values = np.empty((len(body), m))
    for i, (row, lineno) in enumerate(zip(body, lines)):
        if len(row) != m:
            raise DataError(f"{file}:{lineno}: {len(row)} values, the header has {m} columns")
        for k, cell in enumerate(row):
            try:
                v = float(cell)
            except ValueError:
                what = "is empty" if cell == "" else f"is not a number ('{cell}')"
                raise DataError(f"{file}:{lineno}: column '{header[k]}' {what}") from None
            if not math.isfinite(v):
                raise DataError(f"{file}:{lineno}: column '{header[k]}' is {cell} "
                                "(NaN or infinite values are not allowed: drop or "
                                "interpolate the sample)")
            values[i, k] = v
    return values


def _check_time(file: str, t: np.ndarray, rowlines: np.ndarray) -> None:
    """Time increases strictly."""
    bad = np.where(np.diff(t) <= 0)[0]
    if len(bad):
        i = bad[0] + 1
        how = "repeats" if t[i] == t[i - 1] else "goes backwards"
        raise DataError(f"{file}:{rowlines[i]}: time {how}: t = {t[i]:g} s after "
                        f"t = {t[i - 1]:g} s on line {rowlines[i - 1]} (time must increase "
                        "strictly)")


def noise_sigma(y: np.ndarray, t: np.ndarray | None = None) -> float:
    """Robust estimate of white measurement noise in ``y``: each sample against the
    straight line through its two neighbours, e_i = y_i - (w1 y_(i-1) + w2 y_(i+1)),
    var(e_i) = sigma^2 (1 + w1^2 + w2^2) for white noise; sigma from the median
    absolute deviation (1.4826 MAD). Uniform sampling: the usual second difference.
    Smooth parts of the signal contribute almost nothing at usual sampling rates."""
    y = np.asarray(y, float)
    if len(y) < 5:
        return 0.0
    if t is None:
        w1 = w2 = np.full(len(y) - 2, 0.5)
    else:
        t = np.asarray(t, float)
        h1, h2 = t[1:-1] - t[:-2], t[2:] - t[1:-1]
        w1, w2 = h2 / (h1 + h2), h1 / (h1 + h2)
    e = (y[1:-1] - (w1 * y[:-2] + w2 * y[2:])) / np.sqrt(1 + w1 ** 2 + w2 ** 2)
    return float(1.4826 * np.median(np.abs(e - np.median(e))))


def signal_scale(y: np.ndarray) -> float:
    """A robust span of a signal (5th to 95th percentile)."""
    lo, hi = np.percentile(y, [5, 95])
    return float(hi - lo)


def closest(name: str, choices) -> str:
    close = difflib.get_close_matches(name, list(choices), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""
