"""One style for the Python API (issue 18, item 4).

* Every option is keyword-only: of a public function or method, only its first one or
  two parameters (after ``self``) may be given by position when they have a default
  (``model.simulate(5.0)``, ``res.to_csv("out.csv")``), and ``params`` is keyword-only
  wherever it appears. The walk covers ``sepp_net.__all__``, ``sepp_net.analysis.__all__``,
  ``sepp_net.diagnosis.__all__``, ``sepp_net.fmu.__all__``, the methods of their classes
  (Model, Result, the analyses' results, Diagnosis) and the diagnosis engine, and the
  checker is shown to flag a positional option, so the test fails when one is added.
* Analyses return dataclasses, with ``to_dataframe()`` where they are tables (checked
  against the closed form of a mass-spring-damper).
* ``sepp_net.diagnose(model_or_netlist, data)`` returns one ``Diagnosis``, the same for a
  path, a Netlist or a Model, and for data as a CSV path, a DataFrame or a Result.
* One entry point per concept: the FMU export is ``sepp_net.fmu.export_fmu`` only.
"""
from __future__ import annotations

import dataclasses
import inspect
import json
import math
from pathlib import Path

import numpy as np
import pytest

import sepp_net
import sepp_net.analysis
import sepp_net.diagnosis
import sepp_net.fmu
from sepp_net.diagnosis.diagnose import Diagnoser
from sepp_net.errors import UserError

ROOT = Path(__file__).resolve().parent.parent
STAND = ROOT / "netlists" / "test_stand.yaml"

# option: why its position is its meaning (everything else with a default is keyword-only)
POSITIONAL = {
    "Component.when.direction": "when(condition, updates, 'up'): the crossing's direction "
                                "is part of the condition, as Modelica's when",
    "load_document.name": "(doc, base_dir, name): the document, its folder, its name",
}


def public_callables() -> list[tuple[str, object]]:
    """(qualified name, function) of the documented Python API."""
    out = []
    for mod in (sepp_net, sepp_net.analysis, sepp_net.diagnosis, sepp_net.fmu):
        for n in mod.__all__:
            obj = getattr(mod, n)
            if inspect.isfunction(obj):
                out.append((n, obj))
            elif inspect.isclass(obj) and obj.__module__.startswith("sepp_net"):
                out += methods(n, obj)
    return out + methods("Diagnoser", Diagnoser)


# classes a caller builds (the others come from a function: compile, simulate, sweep ...;
# EffectParam is a record, unit, default, min, max, doc, written as one row per parameter)
BUILT = {"Port", "Input", "Output", "Param", "State", "Var", "Part", "Discrete", "Netlist",
         "StepMetric", "Effect", "Diagnoser"}


def methods(name: str, cls) -> list[tuple[str, object]]:
    """The public methods of ``cls``, and its ``__init__`` if a caller builds it."""
    return [(f"{name}.{m}", f) for m, f in inspect.getmembers(cls)
            if (inspect.isfunction(f) or inspect.ismethod(f))
            and (not m.startswith("_") or (m == "__init__" and name in BUILT))]


def loose_options(qual: str, f) -> list[str]:
    """The options of ``f`` that may be given by position and should not be."""
    params = list(inspect.signature(f).parameters.values())
    if params and params[0].name in ("self", "cls") and not inspect.ismethod(f):
        params = params[1:]
    out = []
    for i, p in enumerate(params):
        if p.kind is not p.POSITIONAL_OR_KEYWORD or p.name.startswith("_"):
            continue
        option = p.default is not p.empty and i >= 2
        if p.name == "params" or (option and f"{qual}.{p.name}" not in POSITIONAL):
            out.append(f"{qual}({p.name}=...)")
    return out


def test_every_option_is_keyword_only():
    """No public function or method takes an option by position beyond its first two
    parameters, nor ``params`` by position at all (POSITIONAL says why its two exceptions
    are positional)."""
    loose = [x for qual, f in public_callables() for x in loose_options(qual, f)]
    assert loose == [], loose


def test_the_walk_covers_the_api_and_its_exceptions_exist():
    """The walk reaches the functions the issue names (so the test above cannot pass by
    walking nothing), and every POSITIONAL entry is a parameter that exists."""
    walked = dict(public_callables())
    for name in ("Model.simulate", "Model.param_vector", "Model.parameter_sensitivity",
                 "Model.output_sensitivity", "Result.to_csv", "sweep", "steady_state",
                 "linearize", "bode_linear", "bode_sweep",
                 "static_characteristic", "step_metrics", "StepMetrics.to_dict",
                 "LinearModel.dc_gain", "BodeResult.to_dataframe", "diagnose",
                 "Diagnosis.to_json", "Diagnosis.plot", "Diagnoser.__init__", "export_fmu"):
        assert name in walked, name
    seen = {f"{q}.{p}" for q, f in walked.items() for p in inspect.signature(f).parameters}
    assert set(POSITIONAL) <= seen, set(POSITIONAL) - seen


def test_the_check_flags_a_positional_option():
    """The checker itself: a third parameter with a default, or a positional ``params``,
    is flagged; keyword-only ones and the first two data arguments are not."""
    def analysis(model, name, extra=1.0, *, params=None):
        """A positional option in the third place."""

    def runs(model, params=None):
        """``params`` by position."""

    def fine(model, name=None, *, params=None, rtol=None):
        """Two data arguments (the second optional), then keywords."""
    assert loose_options("analysis", analysis) == ["analysis(extra=...)"]
    assert loose_options("runs", runs) == ["runs(params=...)"]
    assert loose_options("fine", fine) == []


def test_positional_options_are_type_errors(tmp_path):
    """What the style means for a caller: a bare option is a TypeError, not a guess
    (step_metrics(t, y, 0.5), sweep(model, grid, None, "x"), steady_state(model, {...}),
    model.param_vector({...}))."""
    from sepp_net.analysis import step_metrics, step_warnings, steady_state, sweep
    t = np.linspace(0.0, 1.0, 11)
    for call in (lambda: step_metrics(t, t, 0.5), lambda: step_warnings(t, t, 0.5),
                 lambda: sweep(None, {"k": [1.0]}, None, "x"),
                 lambda: steady_state(None, {"kp": 1.0})):
        with pytest.raises(TypeError):
            call()
    model = sepp_net.compile(sepp_net.load(ROOT / "netlists" / "closed_loop.yaml"))
    with pytest.raises(TypeError):
        model.param_vector({"kp": 3.0})
    with pytest.raises(TypeError):
        model.simulate(1.0, 0.01, {"kp": 3.0})
    assert model.param_vector(params={"kp": 3.0})[model.param_names.index("ctrl.kp")] \
        == pytest.approx(3.0)


# -- analyses return dataclasses, tables as DataFrames -------------------------------------
def test_step_metrics_is_a_dataclass_of_the_metric_names():
    """step_metrics of y = 1 - exp(-t/τ) returns a frozen StepMetrics whose attributes
    are METRIC_NAMES in order: T63 = τ ln(1/(1-0.632)) and T90 = τ ln 10 (closed forms
    of a first-order lag; the record is 40 τ long, so the reached value is 1 to 1e-17)."""
    from sepp_net.analysis import METRIC_NAMES, StepMetrics, step_metrics
    tau = 0.25
    t = np.linspace(0.0, 40 * tau, 400001)
    m = step_metrics(t, 1 - np.exp(-t / tau), y_ref=1.0)
    assert isinstance(m, StepMetrics)
    assert tuple(m.to_dict()) == METRIC_NAMES == tuple(
        f.name for f in dataclasses.fields(StepMetrics))
    assert m.T63 == pytest.approx(-tau * math.log(1 - 0.632), rel=1e-6)
    assert m.T90 == pytest.approx(tau * math.log(10), rel=1e-6)
    assert m.ss_error == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.T63 = 0.0


def test_tabular_results_are_dataframes(tmp_path):
    """A mass-spring-damper (m 1 kg, d 2 N s/m, k 100 N/m): the BodeResult's DataFrame
    holds 20 log10 |1/(k - m w² + j d w)| by f_Hz, the OperatingPoint's the equilibrium
    x = F/k with its unit, the StaticResult's the input and output by time (the output
    of the quasi-static triangle is F/k to 1 %)."""
    pytest.importorskip("pandas")
    from test_analysis_parts import msd
    from sepp_net.analysis import bode_linear, static_characteristic, steady_state
    model = sepp_net.compile(msd(step=False))
    f = np.array([0.3, 1.59, 5.0])
    df = bode_linear(model, "F0", "x", f).to_dataframe()
    w = 2 * np.pi * f
    np.testing.assert_allclose(df["gain_dB"].to_numpy(),
                               20 * np.log10(np.abs(1 / (100 - w ** 2 + 2j * w))), rtol=1e-9)
    assert df.index.name == "f_Hz" and list(df.columns) == ["gain_dB", "phase_deg"]
    op = steady_state(model, params={"F0": 7.0}).to_dataframe(["x"])
    assert op.loc["x", "value"] == pytest.approx(0.07, rel=1e-9) and op.loc["x", "unit"] == "m"
    sr = static_characteristic(model, "F0", "x", 0.0, 10.0, period=200.0,
                               points_per_period=400).to_dataframe()
    assert list(sr.columns) == ["F0", "x", "direction"] and sr.index.name == "time"
    np.testing.assert_allclose(sr["x"].to_numpy(), sr["F0"].to_numpy() / 100.0, atol=1e-3)
    for cls in (sepp_net.analysis.BodeResult, sepp_net.analysis.StaticResult,
                sepp_net.analysis.OperatingPoint, sepp_net.analysis.LinearModel,
                sepp_net.analysis.StepMetrics):
        assert dataclasses.is_dataclass(cls), cls


# -- one Diagnosis ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """Noisy data of the nominal test stand on a 50 ms grid (a short record)."""
    from sepp_net.diagnosis.synth import synthesize
    csv = tmp_path_factory.mktemp("api") / "m.csv"
    synthesize(STAND, csv, seed=3, output_step=0.05)
    return csv


OPTIONS = dict(jobs=1, max_effects=0, effects=["sensor.quantisation"], jit=False)


def test_diagnose_is_one_object_whatever_the_inputs_are(measured, tmp_path):
    """sepp_net.diagnose(path, CSV path), (Netlist, DataFrame) and (Model, Result of the
    same CSV) return a Diagnosis with the same costs and verdict (the same data, SI);
    .to_json() is the report, .plot() a titled Figure, .repaired_netlist(path) writes the
    YAML it returns."""
    pd = pytest.importorskip("pandas")
    d = sepp_net.diagnose(STAND, measured, **OPTIONS)
    assert isinstance(d, sepp_net.Diagnosis) and d.verdict == d.report["verdict"]
    assert d.added == d.report["added"] and d.message in d.summary()
    assert json.loads(d.to_json(tmp_path / "r.json"))["verdict"] == d.verdict
    assert json.loads((tmp_path / "r.json").read_text())["final"]["cost"] == pytest.approx(
        d.report["final"]["cost"])
    assert "test_stand" in d.plot().get_suptitle()
    text = d.repaired_netlist(tmp_path / "fixed.yaml")
    assert (tmp_path / "fixed.yaml").read_text() == text
    others = [sepp_net.diagnose(sepp_net.load(STAND), pd.read_csv(measured), **OPTIONS),
              sepp_net.diagnose(sepp_net.compile(sepp_net.load(STAND)),
                                sepp_net.Result.from_csv(measured), **OPTIONS)]
    for o in others:
        assert o.verdict == d.verdict
        assert o.report["baseline"]["cost"] == pytest.approx(d.report["baseline"]["cost"],
                                                             rel=1e-12)


def test_diagnose_refuses_what_it_would_misread(measured):
    """A Netlist changed in Python after loading, or built in Python, is not diagnosed
    as its file (UserError saying so); data that are neither a path, a Result nor a
    DataFrame are a UserError; a DataFrame without a time column a DataError."""
    pd = pytest.importorskip("pandas")
    net = sepp_net.load(STAND)
    net.components["valve"].values["cd"] = 0.5
    with pytest.raises(UserError, match="changed after it was loaded"):
        sepp_net.diagnose(net, measured, **OPTIONS)
    with pytest.raises(UserError, match="not loaded from a file"):
        sepp_net.diagnose(sepp_net.Netlist("by_hand"), measured, **OPTIONS)
    with pytest.raises(UserError, match="CSV path, a Result or a pandas DataFrame"):
        sepp_net.diagnose(STAND, [[0.0, 1.0]], **OPTIONS)
    frame = pd.read_csv(measured).rename(columns={"time": "t"})
    with pytest.raises(UserError, match="time"):
        sepp_net.diagnose(STAND, frame, **OPTIONS)


def test_diagnose_is_imported_on_first_use():
    """`import sepp_net` does not import the diagnosis engine (start-up time); the
    attribute brings it (PEP 562), and an unknown attribute is an AttributeError."""
    import subprocess
    import sys
    code = ("import sys, sepp_net; a = 'sepp_net.diagnosis.diagnose' in sys.modules; "
            "sepp_net.diagnose; print(a, 'sepp_net.diagnosis.diagnose' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "True"]
    with pytest.raises(AttributeError):
        sepp_net.no_such_thing  # noqa: B018


def test_one_entry_point_for_the_fmu_export():
    """The FMU is written by sepp_net.fmu.export_fmu(model, path) only: Model has no
    second way (it would make the core import the exporter)."""
    assert not hasattr(sepp_net.Model, "export_fmu")
    assert list(inspect.signature(sepp_net.fmu.export_fmu).parameters) == ["model", "path"]
