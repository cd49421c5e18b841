"""The corpus tests/circuits/: small circuits written the way a newcomer writes them
(valves in series without a volume between, a hose into a restriction, two copies of one
circuit, a Volume at a cylinder port, a switch at t = 0, ...). Each YAML states in its
leading ``# expect:`` comment what it must show, checked here:

* ``runs``: the run reaches t_end (no solver failure);
* ``node_volumes`` / ``merges``: how many port volumes the node rule adds / storages it
  merges (sepp_net/nodes.py);
* ``final`` / ``max`` / ``min``: {variable: [lo, hi]} bounds of the last, largest or
  smallest value (closed forms: a tank charges to the supply pressure, a stroke ends at
  its stop);
* ``equal``: [[a, b], ...] two copies of one circuit give the same trajectories (1e-9
  relative: the node rule adds the same volume to each);
* ``same_as``: {set, without, compare}: the same run as the netlist without component
  ``without`` and with ``set`` values (a Volume merged into a chamber equals a chamber
  with the volumes added, to the solver tolerance);
* ``mass_closure``: the air drawn minus exhausted equals the change in stored mass, to
  this fraction (the library's air report, components/pneumatic/air.py).
"""
from pathlib import Path

import numpy as np
import pytest
import yaml

import sepp_net
from sepp_net.reports import report as report_of

HERE = Path(__file__).resolve().parent / "circuits"
CIRCUITS = sorted(HERE.glob("*.yaml"))


def expectation(path: Path) -> dict:
    """The leading ``# expect:`` comment block of a circuit, as YAML."""
    lines = path.read_text().splitlines()
    assert lines[0] == "# expect:", f"{path.name} starts without '# expect:'"
    block = []
    for line in lines[1:]:
        if not line.startswith("#"):
            break
        block.append(line[1:])
    return yaml.safe_load("\n".join(block)) or {}


def run(path: Path):
    model = sepp_net.compile(sepp_net.load(path))
    return model, model.simulate()


def without(path: Path, name: str, values: dict):
    """The circuit without component ``name`` (and its connection ends), ``values`` set."""
    doc = yaml.safe_load(path.read_text())
    doc["components"].pop(name, None)
    doc["connections"] = [[e for e in c if e.split(".")[0] != name]
                          for c in doc["connections"]]
    doc["connections"] = [c for c in doc["connections"] if len(c) > 1]
    doc["outputs"] = {k: v for k, v in (doc.get("outputs") or {}).items()
                      if v.split(".")[0] != name}
    for key, value in values.items():
        comp, param = key.split(".")
        doc["components"][comp][param] = value
    return sepp_net.compile(sepp_net.load_document(doc, HERE, path.stem)).simulate()


def test_the_corpus_has_fifteen_circuits_each_with_an_expectation():
    """At least 15 circuits, each stating more than that it runs."""
    assert len(CIRCUITS) >= 15
    for path in CIRCUITS:
        assert set(expectation(path)) - {"runs"}, path.name


@pytest.mark.parametrize("path", CIRCUITS, ids=[p.stem for p in CIRCUITS])
def test_circuit(path):
    """The circuit runs to its end and shows what its ``# expect:`` block states."""
    expect = expectation(path)
    model, res = run(path)
    assert res.time[-1] == pytest.approx(model.netlist.simulation.get("t_end", 1.0))
    kinds = [n.kind for n in model.dae.node_notes]
    if "node_volumes" in expect:
        assert kinds.count("volume") == expect["node_volumes"], model.dae.node_notes
    if "merges" in expect:
        assert kinds.count("merge") == expect["merges"], model.dae.node_notes
    for key, pick in (("final", lambda v: v[-1]), ("max", np.max), ("min", np.min)):
        for name, (lo, hi) in (expect.get(key) or {}).items():
            assert float(lo) <= pick(res[name]) <= float(hi), f"{key} of {name}: {pick(res[name])}"
    for a, b in expect.get("equal") or []:
        np.testing.assert_allclose(res[a], res[b], rtol=1e-9, atol=1e-12 * np.abs(res[a]).max())
    if "same_as" in expect:
        spec = expect["same_as"]
        ref = without(path, spec.get("without"), spec.get("set") or {})
        for name in spec["compare"]:
            scale = np.abs(ref[name]).max()
            np.testing.assert_allclose(res[name], ref[name], rtol=0, atol=1e-4 * scale)
    if "mass_closure" in expect:
        report = report_of(res, "air")
        assert abs(report.closure_rel) <= float(expect["mass_closure"])
