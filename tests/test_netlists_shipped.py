"""Every shipped netlist passes `sepp-net check`, runs unchanged with `sepp-net simulate`,
and names the outputs that issue 3 promises; plus quick physical sanity per scheme."""
from pathlib import Path

import numpy as np
import pytest

import sepp_net
from sepp_net.cli import main

ROOT = Path(__file__).resolve().parents[1]
NETLISTS = sorted((ROOT / "netlists").glob("*.yaml"))
IDS = [p.name for p in NETLISTS]

# outputs promised by issue 3 (other netlists: at least one output or state)
SERVO = ("x", "v", "pA", "pB", "u")
OUTPUTS = {
    "valve_chamber.yaml": ("p", "T", "m_flow", "H_flow", "m"),
    **{f"open_loop_{c}_{s}.yaml": SERVO for c in ("cc", "abt")
       for s in ("sine", "square", "trapezoid")},
    "closed_loop.yaml": SERVO + ("ref",),
    "closed_loop_sine.yaml": SERVO + ("ref",),
    "closed_loop_triangle.yaml": SERVO + ("ref",),
    "cylinder_symmetric.yaml": SERVO + ("ref",),
    "cylinder_asymmetric.yaml": SERVO + ("ref",),
    "butterfly_diffusers.yaml": ("m_flow", "angle", "m_flow_d1", "m_flow_d2", "m_flow_d3",
                                 "p_manifold"),
}
PARAMETERS = {
    "closed_loop_sine.yaml": {"ref_offset": 5.0, "ref_amp": 5.0, "ref_freq": 0.05},
    "cylinder_symmetric.yaml": {"kp": 1.0, "u_ref": 1.0, "t_step": 0.0},
    "cylinder_asymmetric.yaml": {"kp": 1.0, "u_ref": 1.0, "t_step": 0.0},
}

_MODELS = {}


def compiled(path: Path):
    if path.name not in _MODELS:
        _MODELS[path.name] = sepp_net.compile(sepp_net.load(path))
    return _MODELS[path.name]


def test_the_issue_3_netlists_are_shipped():
    names = {p.name for p in NETLISTS}
    missing = set(OUTPUTS) - names
    assert not missing, f"missing netlists: {sorted(missing)}"
    assert "axis.yaml" in names


@pytest.mark.parametrize("path", NETLISTS, ids=IDS)
def test_check(path, capsys):
    code = main(["check", str(path)])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "ok:" in out


@pytest.mark.parametrize("path", NETLISTS, ids=IDS)
def test_outputs_and_parameters(path):
    model = compiled(path)
    for name in OUTPUTS.get(path.name, ()):
        assert name in model.dae.aliases, f"{path.name} has no output '{name}'"
    assert model.dae.aliases or model.dae.states
    for name, value in PARAMETERS.get(path.name, {}).items():
        assert model.parameters[name] == pytest.approx(value), name


@pytest.mark.parametrize("path", NETLISTS, ids=IDS)
def test_runs_briefly(path):
    model = compiled(path)
    res = model.simulate(t_end=0.2)
    assert res.time[-1] == pytest.approx(0.2)
    for name in res.recorded:
        assert np.all(np.isfinite(res[name])), f"{path.name}: {name} is not finite"


@pytest.mark.parametrize("path", NETLISTS, ids=IDS)
def test_runs_unchanged_with_the_cli(path, tmp_path, capsys):
    """The whole run of the netlist's own simulation block, as a user would start it."""
    out = tmp_path / "out.csv"
    code = main(["simulate", str(path), "-o", str(out)])
    _, err = capsys.readouterr()
    assert code == 0, err
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "time"
    for name in OUTPUTS.get(path.name, ()):
        assert name in header


# -- physical sanity, one per scheme ---------------------------------------------------
def net(name):
    return compiled(ROOT / "netlists" / name)


def test_valve_chamber_fills_to_supply_and_empties_to_atmosphere():
    res = net("valve_chamber.yaml").simulate(params={"u_cmd": 3.0})
    p, t = res["p"], res.time
    assert p[np.searchsorted(t, 9.9)] == pytest.approx(8e5, rel=2e-3)      # filled (+3 V)
    assert p[-1] == pytest.approx(101325, rel=5e-3)                       # emptied (-3 V)
    # gas mass is the integral of the port flow
    m = res["m"]
    integral = np.concatenate([[0], np.cumsum(0.5 * (res["m_flow"][1:] + res["m_flow"][:-1])
                                              * np.diff(t))])
    assert np.max(np.abs(m - m[0] - integral)) < 1e-3 * m.max()
    # adiabatic charging heats the gas above the supply temperature
    assert res["T"].max() > 350


@pytest.mark.parametrize("centre", ["cc", "abt"])
@pytest.mark.parametrize("signal", ["sine", "square", "trapezoid"])
def test_open_loop_travels_the_stroke(centre, signal):
    res = net(f"open_loop_{centre}_{signal}.yaml").simulate()
    x, v = res["x"], res["v"]
    assert x.max() == pytest.approx(0.4, abs=2e-3)          # reaches the rod-end stop
    assert x.min() > -2e-3 and x.max() < 0.402              # the stops hold
    assert 0.1 < np.abs(v).max() < 0.6                       # thesis Figs 5.1-5.2: 0.1-0.5 m/s
    assert 1e5 < res["pA"].min() and res["pA"].max() < 7.7e5


def test_abt_centre_vents_the_chambers():
    """Valve at centre (u = 0), chambers charged to 5 bar: the closed centre traps the
    air, the semi-open ABT centre (exhaust edges open at centre) vents both chambers to
    the exhaust (docs/physics.md §Valves)."""
    p = {"u_amp": 0.0, "cylinder.pA0": 5e5, "cylinder.pB0": 5e5}
    cc = net("open_loop_cc_sine.yaml").simulate(t_end=5.0, params=p)
    abt = net("open_loop_abt_sine.yaml").simulate(t_end=5.0, params=p)
    assert cc["pA"][-1] > 4e5 and cc["pB"][-1] > 4e5
    assert abt["pA"][-1] < 1.1e5                 # the small cap-end chamber is empty
    assert abt["pB"][-1] < cc["pB"][-1] - 0.3e5  # the 2.4 L rod side is emptying


def test_closed_loop_sine_tracks_at_low_frequency():
    res = net("closed_loop_sine.yaml").simulate()
    k = res.time > 20.0
    err = res["ref"][k] / 25.0 - res["x"][k]
    assert res["ref"][0] == pytest.approx(0.0, abs=1e-9)    # starts at rest, no jump
    assert np.abs(err).max() < 0.05                          # within 50 mm at 0.05 Hz
    assert res["x"].max() == pytest.approx(0.4, abs=0.01)


def test_closed_loop_triangle_spans_the_amplitude():
    for amp in (0.1, 10.0):
        res = net("closed_loop_triangle.yaml").simulate(params={"ref_amp": amp})
        assert res["ref"][0] == pytest.approx(0.0, abs=1e-6)
        assert res["ref"].max() == pytest.approx(amp, rel=1e-3)
        assert res["x_V"].max() == pytest.approx(amp, rel=0.1)


@pytest.mark.parametrize("kind,start", [("symmetric", 0.2), ("asymmetric", 0.0)])
def test_cylinder_x_is_measured_from_the_start(kind, start):
    res = net(f"cylinder_{kind}.yaml").simulate()
    assert res["x"][0] == pytest.approx(0.0, abs=1e-9)
    assert res["cylinder.x"][0] == pytest.approx(start)
    assert res["x"][-1] == pytest.approx(0.040, abs=1e-3)          # 1 V = 40 mm
    assert res["x_V"][-1] == pytest.approx(1.0, abs=0.025)


def test_axis_alone_positions_and_as_subsystem_follows_ref():
    res = net("axis.yaml").simulate()
    assert res["x"][-1] == pytest.approx(0.05, abs=1e-3)           # 1.25 V at 25 V/m
    bf = net("butterfly_diffusers.yaml")
    assert bf.parameters["axis.u_ref"] == 0.0                        # driven through `ref`
    assert "axis.kp" in bf.parameters


def test_butterfly_flow_is_split_over_the_diffusers():
    res = net("butterfly_diffusers.yaml").simulate(t_end=40.0)
    k = res.time > 20
    total = res["m_flow_d1"][k] + res["m_flow_d2"][k] + res["m_flow_d3"][k]
    # quasi-steady manifold: the diffusers take what the valve passes (within the
    # manifold's storage term)
    assert np.mean(total) == pytest.approx(np.mean(res["m_flow_valve"][k]), rel=0.01)
    # flows in proportion to the diffuser areas 325 : 375 : 200 (same Cd and pressures)
    d1, d2, d3 = (np.mean(res[f"m_flow_d{i}"][k]) for i in (1, 2, 3))
    assert d2 / d1 == pytest.approx(375 / 325, rel=1e-3)
    assert d3 / d1 == pytest.approx(200 / 325, rel=1e-3)
    assert 0 < np.degrees(res["angle"][k]).min() < 90
