"""Sensor quantisation (issue 12): the signal.Quantizer block, the quantisation step of a
reading in the measurement model, the step estimated from the lattice of the data, the
noise of a quantised reading, and the ``sensor.quantisation`` effect in a diagnosis.

Closed forms checked: mid-tread rounding ``y = q round(u/q)`` is exact (every value a
multiple of q, |y - u| <= q/2); the rounding error of a ramp over many steps is uniform,
mean 0 and mean square q^2/12; a step estimated from data made by rounding to q equals q;
the noise of a clean quantised reading is q/sqrt(12).
"""
from pathlib import Path

import numpy as np
import pytest

import sepp_net
from sepp_net.diagnosis import effects as fx
from sepp_net import Result
from sepp_net.netlist import load_document
from sepp_net.diagnosis.data import Measured
from sepp_net.diagnosis.diagnose import diagnose, prepare
from sepp_net.diagnosis.measure import lattice_step, quantised_sigma, readings
from stand_records import synthesize
from sepp_net.errors import UserError

ROOT = Path(__file__).parent.parent
STAND = ROOT / "netlists" / "test_stand.yaml"
ENCODER = 1e-4                   # 0.1 mm
ADC12 = 10e5 / 4096              # 12 bits over 0-10 bar: 244.14 Pa


def _ramp_quantizer(q):
    doc = {"components": {"r": {"type": "signal.Ramp", "height": 10, "duration": 10},
                          "qz": {"type": "signal.Quantizer", "q": q}},
           "connections": [["r.y", "qz.u"]], "outputs": {"u": "r.y", "y": "qz.y"},
           "simulation": {"t_end": 10, "output_step": 0.001}}
    return sepp_net.compile(load_document(doc, ROOT)).simulate()


def test_quantizer_rounds_to_the_step_and_its_error_has_variance_q2_over_12():
    """y = q round(u/q) at every sample (exact: y/q is an integer and |y - u| <= q/2);
    over a ramp through 40 steps the error y - u is uniform: mean 0, mean square q^2/12
    (Widrow & Kollar 2008, ch. 4), within 1 %."""
    q = 0.25
    res = _ramp_quantizer(q)
    u, y = res["u"], res["y"]
    assert np.allclose(y / q, np.round(y / q), atol=1e-12)
    assert np.max(np.abs(y - u)) <= q / 2 + 1e-12
    inner = np.abs((u / q) % 1 - 0.5) > 1e-6          # away from the risers' midpoints
    assert np.array_equal(y[inner], q * np.round(u[inner] / q))
    e = y - u
    assert abs(np.mean(e)) < 0.01 * q
    assert np.mean(e ** 2) == pytest.approx(q * q / 12, rel=0.01)


@pytest.mark.parametrize("noise", [0.0, 0.3, 3.0])
def test_lattice_step_of_an_encoder_is_the_step_clean_or_noisy(noise):
    """Positions rounded to 0.1 mm, with analogue noise of 0, 0.3 and 3 steps before the
    rounding: the estimated step is 0.1 mm to 1e-9 (the values lie on k q)."""
    rng = np.random.default_rng(1)
    t = np.linspace(0, 28.5, 2851)
    x = 0.15 + 0.08 * np.sin(0.7 * t) + rng.normal(0, noise * ENCODER, len(t))
    xq = ENCODER * np.round(x / ENCODER)
    assert lattice_step(xq) == pytest.approx(ENCODER, rel=1e-9)


def test_lattice_step_of_an_adc_in_gauge_bar_written_to_9_digits():
    """A 12-bit pressure channel (10 bar / 4096) read as gauge (offset 1 atm) from a CSV
    of 9 significant digits: the step is 244.140625 Pa to 1e-8."""
    t = np.linspace(0, 28.5, 2851)
    p = 4e5 + 2e5 * np.sin(t) + np.random.default_rng(2).normal(0, 30, len(t))
    pq = np.array([float(f"{v:.9g}") for v in ADC12 * np.round(p / ADC12) - 101325.0])
    assert lattice_step(pq) == pytest.approx(ADC12, rel=1e-8)


def test_unquantised_data_have_no_lattice():
    """Noisy unquantised values (9 digits) and a constant give None: no candidate."""
    rng = np.random.default_rng(3)
    y = np.array([float(f"{v:.9g}") for v in 0.1 + rng.normal(0, 1e-4, 3000)])
    assert lattice_step(y) is None
    assert lattice_step(np.full(100, 0.3)) is None


def test_noise_of_a_quantised_reading():
    """sigma^2 = sigma_n^2 + q^2/12 with sigma_n^2 = max(sigma_est^2 - q^2/12, 0): a clean
    staircase (estimate 0) gets q/sqrt(12); an estimate far above the step is kept."""
    q = 1.0
    assert quantised_sigma(0.0, q) == pytest.approx(q / np.sqrt(12))
    assert quantised_sigma(10.0, q) == pytest.approx(10.0)
    assert quantised_sigma(0.5, q) == pytest.approx(np.sqrt(0.25 - 1 / 12 + 1 / 12))


def test_measured_step_rounds_the_reading_and_bad_steps_are_refused():
    """``measured: x: {..., step: 0.1 mm}`` rounds the reading: every value of it is a
    multiple of 1e-4 m, within 0.05 mm of the unrounded one; a sensor-less entry reads
    the output of its name; a negative step is a UserError naming the entry."""
    net = sepp_net.load(STAND)
    net.set_measured("x", step="0.1 mm")
    net.set_measured("pA", step=f"{ADC12} Pa")
    reads = readings(net, "stand")
    assert reads["x"].step == pytest.approx(1e-4) and reads["pA"].sensor == ""
    res = sepp_net.compile(net).simulate()
    x, raw = reads["x"].of(res), reads["x"].raw(res)
    assert np.allclose(x / 1e-4, np.round(x / 1e-4), atol=1e-9)
    assert np.max(np.abs(x - raw)) <= 0.5e-4 + 1e-12
    assert np.max(np.abs(reads["pA"].of(res) - res["pA"])) <= ADC12 / 2 + 1e-9
    net.set_measured("x", step="-1 mm")
    with pytest.raises(UserError, match="measured: x: step"):
        readings(net, "stand")


def test_effects_add_quantisation_puts_a_quantizer_before_the_loop():
    """At the position reading the loop reads too: a signal.Quantizer of 0.1 mm x 25 V/m
    = 2.5 mV between the transducer and the controller, and the step in ``measured:``;
    the netlist compiles, and the loop's view is a multiple of 2.5 mV."""
    new, pl, over = fx.apply_effect(sepp_net.load(STAND), "sensor.quantisation", at="x",
                                    values={"step": 1e-4})
    name = pl.names["quantizer"]
    assert over == {f"{name}.q": pytest.approx(2.5e-3)}
    assert new.connected(f"{name}.y") == ["error.u2"]
    assert new.connected("transducer.y") == [f"{name}.u"]
    assert new.measured["x"]["step"] == pytest.approx(1e-4)
    model = sepp_net.compile(new)
    y = model.simulate(t_end=3.0)[f"{name}.y"]
    assert np.allclose(y / 2.5e-3, np.round(y / 2.5e-3), atol=1e-9)


@pytest.fixture(scope="module")
def quantised_csv(tmp_path_factory, stand_until):
    """The nominal stand read through a 0.1 mm encoder and 12-bit pressure channels, with
    jitter before the converters of 1/20 of a step (5 um, 12 Pa: below it rounding the
    model's reading pays, see docs/diagnosis.md); u with 5 mV of noise; the first 9.5 s."""
    csv = tmp_path_factory.mktemp("q") / "measured.csv"
    synthesize(stand_until(9.5), csv, seed=5, noise={"m": ENCODER / 20, "Pa": ADC12 / 20},
               steps={"x": ENCODER, "pA": ADC12, "pB": ADC12})
    return csv


def test_diagnosis_names_the_quantisation_of_each_reading(quantised_csv):
    """The readings stage names sensor.quantisation at x, pA and pB with the steps estimated exactly
    (0.1 mm, 244.140625 Pa, to 1e-8); the noise of x is at least q/sqrt(12);
    the progress callback sees the readings stage; the verdict is explained."""
    seen = []
    diag = diagnose(STAND, Result.from_csv(quantised_csv), jobs=1, max_effects=0,
                    effects=["sensor.quantisation"], jit=False,
                    progress=lambda stage, done, total: seen.append((stage, done, total)))
    rep = diag.report
    steps = {a["at"]: a["params"]["step"] for a in diag.added}
    assert set(steps) == {"x", "pA", "pB"}
    assert steps["x"] == pytest.approx(ENCODER, rel=1e-8)
    assert steps["pA"] == pytest.approx(ADC12, rel=1e-8)
    assert rep["lattice"]["pB"] == pytest.approx(ADC12, rel=1e-8)
    assert rep["sigma"]["x"] >= ENCODER / np.sqrt(12) * (1 - 1e-12)
    assert ("readings", 3, 3) in seen
    assert diag.verdict == "explained" and rep["final"]["cost"] < 0.5
    text = diag.repaired_netlist()
    assert "step: 0.0001" in text and "quantizer" not in text


@pytest.mark.parametrize("t_end", [9.5, pytest.param(28.5, marks=pytest.mark.slow)])
def test_an_encoder_the_loop_reads_too_is_named_with_its_step(t_end, tmp_path, stand_until):
    """Truth: the stand with a 0.1 mm encoder that the controller reads (effects add:
    a signal.Quantizer in the loop), no analogue noise on x. The diagnosis rounds the
    reading only (the readings stage) and names sensor.quantisation at x, step 0.1 mm
    to 1e-9. On the first 9.5 s of the stand, and (slow) on the whole record: the
    quantised loop's limit cycle makes an event every few ms, ~5 s of CPU to synthesize
    28.5 s."""
    csv = tmp_path / "m.csv"
    synthesize(stand_until(t_end), csv, "sensor.quantisation", {"step": "0.1 mm"}, at="x",
               seed=9, noise={"m": 0.0, "Pa": 2e3})
    rep = diagnose(STAND, Result.from_csv(csv), jobs=1, max_effects=0,
                   effects=["sensor.quantisation"], jit=False).report
    assert set(rep["lattice"]) == {"x"}          # the noisy pressures are not quantised
    [a] = rep["added"]
    assert (a["effect"], a["at"]) == ("sensor.quantisation", "x")
    assert a["params"]["step"] == pytest.approx(ENCODER, rel=1e-9)


@pytest.mark.parametrize("t_end", [9.5, pytest.param(28.5, marks=pytest.mark.slow)])
def test_quantisation_is_named_after_the_missing_effect(t_end, tmp_path, stand_until):
    """Coulomb friction 150 N hidden, 0.1 mm encoder and 12-bit pressures (jitter 1/20
    of a step): the nominal model is far from the data, so no reading is rounded before
    the rounds; the rounds add friction.coulomb (150 N to 1 %), then the readings stage
    names the quantisation of x, pA and pB with their steps to 1e-8; explained (on the
    first 9.5 s of the stand, and on the whole record in the slow run)."""
    csv = tmp_path / "m.csv"
    synthesize(stand_until(t_end), csv, "friction.coulomb", {"f_c": "150 N"}, seed=4,
               noise={"m": ENCODER / 20, "Pa": ADC12 / 20},
               steps={"x": ENCODER, "pA": ADC12, "pB": ADC12})
    rep = diagnose(STAND, Result.from_csv(csv), jobs=1, max_effects=1, jit=False,
                   effects=["friction.coulomb", "load.force", "sensor.quantisation"]).report
    added = [(a["effect"], a["at"]) for a in rep["added"]]
    assert added[0] == ("friction.coulomb", "cylinder")
    assert rep["added"][0]["params"]["f_c"] == pytest.approx(150.0, rel=0.01)
    assert sorted(added[1:]) == [("sensor.quantisation", s) for s in ("pA", "pB", "x")]
    for a in rep["added"][1:]:
        assert a["params"]["step"] == pytest.approx(rep["lattice"][a["at"]], rel=1e-12)
        assert a["params"]["step"] == pytest.approx(ENCODER if a["at"] == "x" else ADC12,
                                                    rel=1e-8)
    assert rep["verdict"] == "explained"


def test_unquantised_data_give_no_quantisation_candidate(tmp_path):
    """Data with white noise, not rounded: no lattice, no reading candidate."""
    csv = tmp_path / "m.csv"
    synthesize(STAND, csv, seed=6)
    exp, _ = prepare(STAND, Result.from_csv(csv))
    assert exp.lattice == {}
    rep = diagnose(STAND, Result.from_csv(csv), jobs=1, max_effects=0,
                   effects=["sensor.quantisation"], jit=False).report
    assert rep["readings"] == [] and rep["added"] == []


# -- the candidate fits on a Dask cluster ---------------------------------------------------
@pytest.mark.slow          # ~30 s at load 10 on 2 cores: the cluster starts in ~10 s
def test_diagnosis_on_a_dask_local_cluster_equals_the_serial_one(tmp_path):
    """backend='dask' (a LocalCluster of 2 workers, each compiling the structures it fits
    from their netlist documents) gives the serial diagnosis: the same effect added and
    every candidate's cost equal to 1e-9 relative; the report says the backend."""
    pytest.importorskip("dask.distributed")
    csv = tmp_path / "m.csv"
    synthesize(STAND, csv, "friction.coulomb", {"f_c": "150 N"}, seed=8)
    kw = dict(max_effects=1, effects=["friction.coulomb", "load.force"], jit=False,
              fit_points=300)
    ser = diagnose(STAND, Result.from_csv(csv), jobs=1, **kw).report
    par = diagnose(STAND, Result.from_csv(csv), jobs=2, backend="dask", **kw).report
    assert par["backend"] == "dask" and ser["backend"] == "serial"
    assert [a["effect"] for a in par["added"]] == [a["effect"] for a in ser["added"]] \
        == ["friction.coulomb"]
    for a, b in zip(ser["candidates"], par["candidates"]):
        assert (a["effect"], a["cost"]) == (b["effect"], pytest.approx(b["cost"], rel=1e-9))


def test_unknown_backend_is_a_user_error(capsys):
    """backend='threads' is refused with the list of backends; the CLI's --backend
    takes only those (exit 2)."""
    from sepp_net.cli import main
    t = np.arange(0, 1.0, 0.01)
    with pytest.raises(UserError, match="serial, processes, dask"):
        diagnose(STAND, Measured(t, {"x": np.zeros_like(t)}), backend="threads")
    code = main(["diagnose", str(STAND), "--data", "m.csv", "--backend", "threads"])
    assert code == 2 and "--backend: invalid choice" in capsys.readouterr().err
