"""Applying effects to netlists: documents in, documents out.

The effect declaration API is :mod:`.effect`; the catalogue is in the component libraries
(the shipped one: ``sepp_net.components.effects``). This module reads a netlist as a
plain YAML document (``dict`` from :func:`sepp_net.netlist.parse_yaml` +
:func:`~sepp_net.netlist.plain`), places an effect in it (:func:`apply_effect`: the
structure, then the values written into the components), loads the result through the
regular loader without temporary files (:func:`netlist_from_doc`) and writes it back in
the compact one-line-per-component style of the library netlists (:func:`dump_netlist`).
"""
from __future__ import annotations

import copy
import difflib
import os
from pathlib import Path

import yaml

from ..netlist import load, load_document, parse_yaml, plain
from ..units import to_si
from .effect import EFFECTS, NETLIST, Effect, EffectError, EffectParam, Placement, get

# the registry and the declaration, here too: ``effects.get(id)`` is the documented API
__all__ = ["EFFECTS", "NETLIST", "Effect", "EffectError", "EffectParam", "Placement", "get",
           "read_doc", "absolutize", "dump_netlist", "write_values", "netlist_from_doc",
           "param_units", "base_values", "check_values", "parse_values", "apply_effect",
           "write_measured"]


# -- netlist documents ------------------------------------------------------------------
def read_doc(path: str | Path) -> dict:
    """The YAML netlist at ``path`` as a plain dict (validated by :func:`sepp_net.load`)."""
    path = Path(path)
    load(path)                                   # every mistake reported with its line
    return plain(parse_yaml(path.read_text(), str(path)))


def absolutize(doc: dict, base_dir: str | Path, out_dir: str | Path | None = None) -> dict:
    """Paths in ``imports`` and subsystem ``file`` made valid from ``out_dir`` (absolute
    if ``out_dir`` is None): a netlist written elsewhere still finds its files."""
    doc = copy.deepcopy(doc)
    base_dir = Path(base_dir).resolve()

    def fix(p):
        full = (base_dir / str(p)).resolve()
        if out_dir is None:
            return str(full)
        return os.path.relpath(full, Path(out_dir).resolve())

    imps = doc.get("imports")
    if isinstance(imps, list):
        doc["imports"] = [fix(p) for p in imps]
    elif isinstance(imps, str):
        doc["imports"] = fix(imps)
    for c in (doc.get("components") or {}).values():
        if isinstance(c, dict) and c.get("type") == "subsystem" and "file" in c:
            c["file"] = fix(c["file"])
    return doc


def _scalar(v) -> str:
    return yaml.safe_dump(v, default_flow_style=True, width=10**6, sort_keys=False,
                          allow_unicode=True).strip().removesuffix("...").strip()


def _flow(v) -> str:
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_scalar(k)}: {_flow(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(_flow(x) for x in v) + "]"
    return _scalar(v)


def dump_netlist(doc: dict, header: str = "") -> str:
    """YAML text of a netlist document: block style at the top level, one line per
    component, connection and output, like the library netlists."""
    lines = [f"# {h}" if h else "#" for h in header.splitlines()] if header else []
    for key, value in doc.items():
        if key == "description" and isinstance(value, str):
            text = value.strip()
            lines.append("description: >")
            lines.extend("  " + ln for ln in _wrap(text))
        elif key in ("components", "parameters", "outputs", "ports", "measured") and isinstance(value, dict):
            lines.append(f"{key}:")
            width = max((len(str(k)) for k in value), default=0) + 1
            for k, v in value.items():
                lines.append(f"  {(_scalar(k) + ':').ljust(width)} {_flow(v)}")
        elif key in ("connections", "record", "imports") and isinstance(value, list):
            lines.append(f"{key}:")
            lines.extend(f"  - {_flow(v)}" for v in value)
        else:
            lines.append(f"{key}: {_flow(value)}")
    return "\n".join(lines) + "\n"


def _wrap(text, width=88):
    import textwrap
    return textwrap.wrap(" ".join(text.split()), width=width) or [""]


def _format_value(value: float, unit: str):
    if unit in ("1", "*", ""):
        return float(f"{value:.8g}")
    return f"{value:.8g} {unit}"


def write_values(doc: dict, overrides: dict[str, float], units: dict[str, str]) -> dict:
    """Write ``{'comp.param': SI}`` into the document's components (a copy)."""
    doc = copy.deepcopy(doc)
    comps = doc["components"]
    for full, value in overrides.items():
        cname, pname = full.rsplit(".", 1)
        if cname not in comps:
            raise EffectError(f"cannot set '{full}': '{cname}' is not a top-level component")
        comps[cname][pname] = _format_value(value, units.get(full, "1"))
    return doc


def write_measured(doc: dict, changes: dict[str, dict]) -> dict:
    """Write reading changes ({column: {"step": SI}}, :meth:`Placement.measurement`)
    into the document's ``measured:`` block (a copy), in SI numbers."""
    if not changes:
        return doc
    doc = copy.deepcopy(doc)
    block = doc.setdefault("measured", {})
    for col, ch in changes.items():
        entry = block.get(col)
        entry = {"sensor": entry} if isinstance(entry, str) else dict(entry or {})
        entry.update({k: float(f"{v:.10g}") for k, v in ch.items()})
        block[col] = entry
    return doc


def netlist_from_doc(doc: dict, base_dir: str | Path, name: str = "candidate"):
    """Load a (generated) netlist document through the regular loader."""
    return load_document(absolutize(doc, base_dir), base_dir, name)


def param_units(net) -> dict[str, str]:
    """{'comp.param': unit} of every numeric component parameter of a Netlist (of a
    ``*`` one, the unit its value is written in: a gain of 25 V/m stays V/m)."""
    out = {}
    for cname, spec in net.components.items():
        for pname, decl in spec.cls.of_kind("param").items():
            if not decl.structural:
                out[f"{cname}.{pname}"] = spec.written_unit(pname)
    return out


def base_values(net) -> dict[str, float]:
    """SI values of every numeric component parameter, without compiling."""
    from ..values import component_values, resolve_netlist_params
    return component_values(net, list(param_units(net)), resolve_netlist_params(net, {}), {})


def check_values(effect: Effect, values: dict[str, float]) -> None:
    problems = []
    for k, v in values.items():
        if k not in effect.params:
            close = difflib.get_close_matches(k, list(effect.params), n=1)
            raise EffectError(f"effect '{effect.id}' has no parameter '{k}'",
                               hint=f"did you mean '{close[0]}'?" if close else
                               f"its parameters are {', '.join(effect.params)}")
        p = effect.params[k]
        if not (p.min <= v <= p.max):
            problems.append(f"{k} = {v:g} {p.unit} is outside [{p.min:g}, {p.max:g}]")
    if problems:
        raise EffectError(f"effect '{effect.id}': " + "; ".join(problems))


def parse_values(effect: Effect, items: dict[str, object]) -> dict[str, float]:
    """``--set`` values (numbers or quantity strings) -> SI floats, checked."""
    out = {}
    for k, raw in items.items():
        if k not in effect.params:
            check_values(effect, {k: 0.0})
        unit = effect.params[k].unit
        try:
            out[k] = to_si(raw, unit) if isinstance(raw, str) else float(raw)
        except ValueError as exc:
            raise EffectError(f"effect '{effect.id}': --set {k}: {exc}") from None
    check_values(effect, out)
    return out


def apply_effect(doc: dict, effect: Effect | str, *, base_dir: str | Path,
                 at: str | None = None, values: dict[str, float] | None = None
                 ) -> tuple[dict, Placement, dict[str, float]]:
    """Insert ``effect`` (an :class:`Effect` or its id) into a netlist document with
    ``values`` (SI; defaults for the rest), at component ``at`` (None: where the effect
    finds its place); ``base_dir`` is the folder the document's files are relative to.

    Returns the new document (values written into its components), the placement and
    the component overrides.
    """
    effect = get(effect) if isinstance(effect, str) else effect
    values = values or {}
    at = effect.resolve_at(doc, at)
    net = netlist_from_doc(doc, base_dir, "base")
    base = base_values(net)
    new_doc, pl = effect.place(doc, at)
    new_net = netlist_from_doc(new_doc, base_dir, "effect") if effect.structural else net
    over = pl.overrides(values, {**base, **base_values(new_net)} if effect.structural else base)
    new_doc = write_values(new_doc, over, param_units(new_net))
    return write_measured(new_doc, pl.measurement(values)), pl, over
