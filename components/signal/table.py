"""Table blocks: a source read from a CSV file, 1-D and 2-D lookup tables."""
from __future__ import annotations

import csv
import functools
import os

from sepp_net.component import Component, Input, Output, Param, PathParam

from . import interpolation as interp


@functools.lru_cache(maxsize=32)
def _read_csv(path: str, column: int, mtime: float):
    """(times, values) of a CSV file: column 0 and ``column``; rows that are not numbers
    (a header, ``#`` comments, blank lines) are skipped. ``mtime`` keys the cache."""
    times, values = [], []
    with open(path, newline="") as f:
        sample = f.read(4096)
        f.seek(0)
        delimiter = ";" if sample.count(";") > sample.count(",") else ","
        for k, row in enumerate(csv.reader(f, delimiter=delimiter), start=1):
            cells = [c.strip() for c in row]
            if not cells or not cells[0] or cells[0].startswith("#"):
                continue
            try:
                t = float(cells[0])
            except ValueError:
                continue                                  # a header row
            if len(cells) <= column:
                raise ValueError(f"{path}:{k}: the row has no column {column}")
            try:
                times.append(t)
                values.append(float(cells[column]))
            except ValueError:
                raise ValueError(f"{path}:{k}: '{cells[column]}' is not a number") from None
    interp.grid(times, f"the times in {path} (column 0)")
    return tuple(times), tuple(values)


class CsvSource(Component, type_name="signal.CsvSource"):
    """Signal from a CSV file: ``y(t) = scale·interp(t; t_i, y_i) + offset``.

    Column 0 holds the times t_i [s] (strictly increasing), column ``column`` the values;
    non-numeric rows (a header, ``#`` comments) are skipped; ``,`` or ``;`` separates.
    ``file`` is relative to the netlist's folder. ``interpolation``: ``linear``,
    ``previous`` (zero-order hold: y_i on [t_i, t_i+1)) or ``pchip`` (monotone C¹
    cubic, Fritsch & Carlson 1980). ``extrapolation`` before t_0 and after t_n:
    ``hold`` (end values), ``linear`` (end slopes) or ``periodic`` (period t_n - t_0).
    Breakpoints: every jump of ``previous``, the ends of the table (and, periodic, every
    wrap); the corners of a linear table are left to IDAS's step control (a restart per
    sample would cost more than it saves). Source: Modelica.Blocks.Sources.CombiTimeTable
    (smoothness LinearSegments / ConstantSegments, extrapolation HoldLastPoint /
    LastTwoPoints / Periodic). Reference test: values at and between the samples
    against numpy / scipy (tests/test_signal_tables.py).
    """
    file = PathParam(doc="CSV file: time in column 0, values in column `column`")
    column = Param("1", default=1, structural=True, min=1, doc="column of the values (1 = second)")
    interpolation = Param("1", default="linear", structural=True, choices=interp.METHODS,
                          doc="between the samples")
    extrapolation = Param("1", default="hold", structural=True, choices=interp.EXTRAPOLATIONS,
                          doc="outside the time range of the file")
    scale = Param("*", default=1.0, rule="y",
                  doc="factor on the file's values (pure numbers: scale has y's unit)")
    offset = Param("*", default=0.0, rule="y", doc="added after scaling")
    y = Output("*", doc="scale·table(t) + offset")

    def _table(self):
        if not isinstance(self.column, int) or isinstance(self.column, bool):
            raise ValueError(f"column must be a whole number >= 1, got {self.column!r}")
        return _read_csv(self.file, self.column, os.path.getmtime(self.file))

    def equations(self):
        ts, ys = self._table()
        table = interp.interp1(ts, ys, self.time, self.interpolation, self.extrapolation)
        self.eq(self.y, self.scale * table + self.offset)

    def breakpoints(self, t_end):
        ts, _ = self._table()
        points = ts if self.interpolation == "previous" else (ts[0], ts[-1])
        return interp.repeat(points, t_end, self.extrapolation == "periodic")


class Lookup1D(Component, type_name="signal.Lookup1D"):
    """1-D lookup table ``y = f(u)`` through the points (u_i, y_i).

    ``method``: ``linear`` or ``pchip`` (monotone C¹ cubic, no overshoot, Fritsch &
    Carlson 1980); outside [u_0, u_n] ``extrapolation: hold`` keeps the end values,
    ``linear`` continues with the end slopes. ``u`` strictly increasing, ``values`` as
    long. Source: Modelica.Blocks.Tables.CombiTable1Ds; Simscape 1-D Lookup Table.
    Reference test: values at the nodes, linear between, PCHIP against scipy.
    """
    u = Input("*", doc="input")
    x = Param("*", structural=True, rule="u", doc="breakpoints u_i (strictly increasing list)")
    values = Param("*", structural=True, rule="y", doc="table values y_i (list, as long as x)")
    method = Param("1", default="linear", structural=True, choices=("linear", "pchip"),
                   doc="interpolation between the points")
    extrapolation = Param("1", default="hold", structural=True, choices=("hold", "linear"),
                          doc="outside the table")
    y = Output("*", rule="values", doc="f(u)")

    def equations(self):
        self.eq(self.y, interp.interp1(self.x, self.values, self.u, self.method,
                                       self.extrapolation))


class Lookup2D(Component, type_name="signal.Lookup2D"):
    """2-D lookup table ``y = f(u1, u2)``, bilinear on a rectangular grid.

    ``values[i][j]`` is the value at (x1[i], x2[j]) (one row per x1 point); outside the
    grid the inputs are clamped to it (end values held). Bilinear interpolation is exact
    on the nodes and for tables of the form a + b·u1 + c·u2 + d·u1·u2. Source:
    Modelica.Blocks.Tables.CombiTable2Ds (LinearSegments). Reference test: nodes, cell
    centres (mean of the 4 corners) and a bilinear function reproduced exactly.
    """
    u1 = Input("*", doc="row input (along x1)")
    u2 = Input("*", doc="column input (along x2)")
    x1 = Param("*", structural=True, rule="u1", doc="row breakpoints (strictly increasing list)")
    x2 = Param("*", structural=True, rule="u2",
               doc="column breakpoints (strictly increasing list)")
    values = Param("*", structural=True, rule="y",
                   doc="table: a list of len(x1) rows of len(x2) values")
    y = Output("*", rule="values", doc="f(u1, u2)")

    def equations(self):
        self.eq(self.y, interp.bilinear(self.x1, self.x2, self.values, self.u1, self.u2))
