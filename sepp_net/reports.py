"""Reports on a run that libraries register; the core knows none by name.

A report is a function of a :class:`~sepp_net.result.Result` of a model run returning an
object whose ``str()`` is its printed summary (it may also have a ``plot()``). The
pneumatic library registers the air report when it is imported::

    register_report("air", air_consumption, applies=has_air,
                    doc="air drawn per source (kg, NL), work, mass closure")

``report(res, "air")`` makes it; ``sepp-net simulate --summary`` prints every report
that applies to the model (:func:`reports_for`).
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Any, Callable

from .libraries import load_library


@dataclass(frozen=True)
class Report:
    name: str
    make: Callable[[Any], Any]         # Result -> the report
    applies: Callable[[Any], bool]     # Model -> whether it says something of that model
    doc: str = ""


_REPORTS: dict[str, Report] = {}


def register_report(name: str, make: Callable, *, applies: Callable | None = None,
                    doc: str = "") -> None:
    """Register ``make(res)`` as the report ``name``; ``applies(model)`` (default: always)
    says whether ``simulate --summary`` prints it for a model. Registering a name again
    replaces it (a re-imported module)."""
    _REPORTS[name] = Report(name, make, applies or (lambda model: True), doc)


def registered_reports() -> dict[str, Report]:
    """Every registered report by name, in registration order."""
    load_library()
    return dict(_REPORTS)


def report(res, name: str):
    """The report ``name`` of the run ``res`` (``report(res, "air")``); KeyError with the
    known names when no library registers it."""
    known = registered_reports()
    if name not in known:
        close = difflib.get_close_matches(name, known, n=1)
        raise KeyError(f"no report '{name}'" + (f"; did you mean '{close[0]}'?" if close else "")
                       + f" (known: {', '.join(known) or 'none'})")
    return known[name].make(res)


def reports_for(model) -> list[str]:
    """The names of the registered reports that apply to ``model``."""
    return [r.name for r in registered_reports().values() if r.applies(model)]
