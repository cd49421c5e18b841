"""The thesis's numbers (docs/thesis_reproduction.md targets) from the shipped
netlists, computed with the same functions as docs/thesis_reproduction.md
(benchmarks/reproduce_thesis.py); and subsystem error reporting (issue 3).

Targets: Table 5.2 10 V rows T63 = 1.40 s ± 20 % for every Kp (2-8); 1 V rows
T63·Kp ≈ 2.2 s ± 25 %; Table 5.3 T63 ± 25 % with the asymmetric cylinder faster; Bode
−3 dB at 0.2 Hz ± 30 %; §5.6 supply flow within ± 2 % of its set point.
"""
import importlib.util
import math
import shutil
import textwrap
from pathlib import Path

import numpy as np
import pytest

import sepp_net
from sepp_net.cli import main

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("reproduce_thesis",
                                               ROOT / "benchmarks" / "reproduce_thesis.py")
rt = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rt)


def t63(kp, step, t_end):
    res = rt.step_response(kp, step, t_end=t_end)
    return rt.step_row(res, step)


# -- Table 5.2 -------------------------------------------------------------------------
@pytest.mark.parametrize("kp", [2, 4, 5, 6, 8])
def test_table_5_2_full_stroke_T63_is_independent_of_kp(kp):
    m = t63(kp, 10.0, 8.0)
    assert m["T63"] == pytest.approx(1.397, rel=0.20)
    assert m["final"] == pytest.approx(0.4, abs=2e-3)
    assert m["overshoot"] < 1.0


@pytest.mark.parametrize("kp", [2, 4, 5, 6, 8])
def test_table_5_2_1V_step_T63_scales_as_1_over_kp(kp):
    m = t63(kp, 1.0, 6.0)
    assert m["T63"] * kp == pytest.approx(2.2, rel=0.25)


@pytest.mark.parametrize("kp", [2, 5])
def test_table_5_2_small_steps_are_slower_and_match_the_thesis(kp):
    small, mid = t63(kp, 0.1, 10.0), t63(kp, 1.0, 10.0)
    assert small["T63"] > mid["T63"]                              # T(0.1 V) > T(1 V)
    assert small["T63"] == pytest.approx(rt.THESIS_5_2[kp][0.1][0], rel=0.25)
    assert mid["T63"] == pytest.approx(rt.THESIS_5_2[kp][1.0][0], rel=0.25)


@pytest.mark.slow
def test_table_5_2_whole_table_laws():
    """All 21 cases: 10 V rows flat in Kp, small steps ∝ 1/Kp, T within ±25 % where the
    response settles, and every time of the thesis's order."""
    t52 = rt.table_5_2()
    t10 = [t52[(k, 10.0)]["T63"] for k in rt.KPS]
    assert max(t10) / min(t10) < 1.05
    for s in (0.1, 1.0):
        for k in rt.KPS:
            m = t52[(k, s)]
            if k <= 6:
                assert not m["oscillating"]
                assert m["T63"] == pytest.approx(rt.THESIS_5_2[k][s][0], rel=0.25)
                assert m["T90"] == pytest.approx(rt.THESIS_5_2[k][s][2], rel=0.25)
        # T·Kp roughly constant for the settling gains
        tk = [t52[(k, s)]["T63"] * k for k in rt.KPS if k <= 6]
        assert max(tk) / min(tk) < 1.25


# -- Table 5.3 -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def t53():
    return rt.table_5_3()


@pytest.mark.parametrize("kind", ["symmetric", "asymmetric"])
def test_table_5_3_time_constant(t53, kind):
    T, Tr, Ts, _ = rt.THESIS_5_3[kind]
    assert t53[kind]["T63"] == pytest.approx(T, rel=0.25)
    assert abs(t53[kind]["error_mm"]) < 0.5                       # thesis: 0 mm


def test_table_5_3_asymmetric_is_faster(t53):
    assert t53["asymmetric"]["T63"] < t53["symmetric"]["T63"]
    assert t53["asymmetric"]["T90"] < t53["symmetric"]["T90"]
    assert t53["asymmetric"]["Ts"] < t53["symmetric"]["Ts"]
    assert t53["asymmetric"]["overshoot"] < 2 and t53["symmetric"]["overshoot"] < 2


# -- Bode ------------------------------------------------------------------------------
def test_bode_cutoff_is_0_2_Hz():
    freqs = (0.02, 0.1, 0.15, 0.2, 0.25, 0.3)
    b = rt.bode(5.0, freqs)
    assert abs(b["gain_dB"][0]) < 0.3                             # tracks at low frequency
    assert np.all(np.diff(b["gain_dB"]) < 0)
    assert b["cutoff"] == pytest.approx(rt.THESIS_CUTOFF_HZ, rel=0.30)


def test_first_harmonic_of_a_known_sine():
    t = np.linspace(0, 20, 4001)
    y = 3.0 + 2.0 * np.sin(2 * np.pi * 0.1 * t - 0.5)
    h = rt.first_harmonic(t, y, 0.1)
    assert abs(h) == pytest.approx(2.0, rel=1e-4)
    assert np.angle(h) == pytest.approx(-0.5 - np.pi / 2, abs=1e-3)


@pytest.mark.slow
def test_bode_cutoff_rises_as_the_amplitude_falls():
    freqs = (0.02, 0.1, 0.2, 0.3, 0.4, 0.5)
    cut = {a: rt.bode(a, freqs)["cutoff"] for a in (5.0, 2.0, 0.5)}
    assert cut[5.0] < cut[2.0] < cut[0.5]                         # docs/thesis_reproduction.md
    assert cut[2.0] == pytest.approx(0.28, rel=0.2)


# -- §5.6 ------------------------------------------------------------------------------
def test_butterfly_flow_stays_within_2_percent():
    bf = rt.butterfly(t_settled=20.0)
    assert bf["dev_pct"] <= 2.0
    assert bf["p_swing_pct"] > 5.0                                # while the compressor swings
    assert 5.0 < bf["angle_deg"][0] < bf["angle_deg"][1] < 45.0   # disc moves to compensate
    assert sum(bf["diffusers"]) == pytest.approx(bf["set"], rel=0.02)


# -- §4.4 / docs/physics.md §Volume -------------------------------------------------------------
def test_valve_chamber_matches_the_closed_forms():
    vc = rt.valve_chamber_checks()
    assert vc["dpdt"] / 1e5 == pytest.approx(13.32, rel=0.005)
    assert vc["t_cr"] == pytest.approx(0.2413 + 0.003, abs=0.002)   # + the spool's delay
    assert vc["T_cr"] == pytest.approx(374.5, rel=0.005)
    for tt, ref in ((0.05, 7.009), (0.1, 6.156), (0.2, 4.782)):
        assert vc["blowdown"][tt][0] / 1e5 == pytest.approx(ref, rel=0.01)
    assert vc["blowdown"][0.1][1] == pytest.approx(272.0, rel=0.005)


# -- the reproduction report -----------------------------------------------------------
@pytest.mark.slow
def test_reproduction_report_regenerates(tmp_path):
    out = tmp_path / "thesis_reproduction.md"
    assert rt.main(["--no-figures", "-o", str(out)]) == 0
    text = out.read_text()
    for heading in ("Table 5.2", "Table 5.3", "Bode", "§5.6", "Where and why we differ"):
        assert heading in text
    assert "FAIL" not in text


# -- subsystems: errors name the subsystem's file and line -----------------------------
AXIS = ROOT / "netlists" / "axis.yaml"


def parent(tmp_path, body, name="parent.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(body))
    return path


def line_of(path, text):
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if text in line)


def problems_of(path):
    with pytest.raises(sepp_net.NetlistError) as exc:
        sepp_net.compile(sepp_net.load(path))
    return exc.value.problems


PARENT = """\
    parameters: {k: 3}
    components:
      axis: {type: subsystem, file: axis.yaml, u_ref: 0 V}
      link: {type: mechanical.Linkage}
      bv:   {type: pneumatic.ButterflyValve}
      up:   {type: pneumatic.PressureSource, p: 1.5 bar}
      down: {type: pneumatic.Atmosphere}
    connections:
      - [axis.rod, link.a]
      - [link.b, bv.flange]
      - [up.port, bv.a]
      - [bv.b, down.port]
    outputs: {x: axis.cylinder.x}
    simulation: {t_end: 0.1 s}
    """


def test_subsystem_error_names_the_subsystem_file_and_line(tmp_path, capsys):
    sub = tmp_path / "axis.yaml"
    sub.write_text(AXIS.read_text().replace("b_visc: $b_visc}", "b_visk: $b_visc}"))
    top = parent(tmp_path, PARENT)
    probs = problems_of(top)
    inner = [p for p in probs if "b_visk" in p.message]
    assert inner and inner[0].file == str(sub)
    assert inner[0].line == line_of(sub, "b_visk")
    assert "b_visc" in (inner[0].hint or "")
    outer = [p for p in probs if p.file == str(top)]
    assert outer and outer[0].line == line_of(top, "file: axis.yaml")
    # the CLI prints FILE:LINE for both and exits 2
    assert main(["check", str(top)]) == 2
    err = capsys.readouterr().err
    assert f"{sub}:{line_of(sub, 'b_visk')}:" in err
    assert f"parent.yaml:{line_of(top, 'file: axis.yaml')}:" in err


def test_subsystem_structural_error_names_the_subsystem_file(tmp_path):
    """An error found when compiling (an open required port inside the subsystem)."""
    sub = tmp_path / "axis.yaml"
    sub.write_text(AXIS.read_text().replace("  - [exhaust.port, valve.T]\n", ""))
    probs = problems_of(parent(tmp_path, PARENT))
    msg = [p for p in probs if "axis.valve.T" in p.message]
    assert msg and msg[0].file == str(sub)
    assert msg[0].line == line_of(sub, "valve:     {type: pneumatic.ProportionalValve43")


@pytest.mark.parametrize("change,words,where", [
    ("u_ref: 0 V}", ["no parameter 'kpp'", "kp"], "kpp"),
    ("file: axis.yaml", ["'nothere.yaml' not found"], "nothere"),
    ("u_ref: 0 V}", ["undefined netlist parameter '$kk'", "$k"], "kk"),
])
def test_subsystem_use_errors_name_the_parent_line(tmp_path, change, words, where):
    shutil.copy(AXIS, tmp_path / "axis.yaml")
    new = {"kpp": "u_ref: 0 V, kpp: 3}", "nothere": "file: nothere.yaml",
           "kk": "u_ref: 0 V, kp: $kk}"}[where]
    top = parent(tmp_path, PARENT.replace(change, new))
    probs = problems_of(top)
    text = " ".join(f"{p.message} {p.hint or ''}" for p in probs)
    for w in words:
        assert w in text
    assert any(p.file == str(top) and p.line == line_of(top, where) for p in probs)


def test_subsystem_that_includes_itself(tmp_path):
    top = parent(tmp_path, """\
        components:
          me: {type: subsystem, file: parent.yaml}
        """)
    probs = problems_of(top)
    assert any("includes itself" in p.message and p.line == 2 for p in probs)


def test_subsystem_parameters_from_parent_and_per_run(tmp_path):
    shutil.copy(AXIS, tmp_path / "axis.yaml")
    top = parent(tmp_path, PARENT.replace("u_ref: 0 V}", "u_ref: 0 V, kp: $k}"))
    model = sepp_net.compile(sepp_net.load(top))
    assert model.parameters["axis.kp"] == 3.0                     # from the parent's $k
    assert model.parameters["axis.ctrl.kp"] == 3.0
    res = model.simulate(params={"k": 4.0, "axis.u_ref": 1.25})
    k = model.param_names.index("axis.ctrl.kp")
    assert model.param_vector(params={"k": 4.0})[k] == 4.0
    assert model.param_vector(params={"axis.kp": 6.0})[k] == 6.0
    assert res["x"][-1] > 1e-3                                    # the internal step moved it


def test_subsystem_parameter_names_do_not_collide_with_the_prefix(tmp_path):
    """'$kp * $ax' inside a subsystem named 'axis' ('$ax' is a prefix of '$axis__...')."""
    (tmp_path / "s.yaml").write_text(textwrap.dedent("""\
        parameters: {ax: 2, kp: 3, g: $kp * $ax}
        components:
          c: {type: signal.Constant, k: $g}
        ports: {y: c.y}
        """))
    top = parent(tmp_path, """\
        components:
          axis: {type: subsystem, file: s.yaml, ax: 5}
          gain: {type: signal.Gain, k: 1}
        connections:
          - [axis.y, gain.u]
        outputs: {y: gain.y}
        simulation: {t_end: 0.01}
        """)
    model = sepp_net.compile(sepp_net.load(top))
    assert model.parameters["axis.g"] == 15.0
    assert model.simulate()["y"][-1] == pytest.approx(15.0)
    assert math.isclose(model.simulate(params={"axis.kp": 2})["y"][-1], 10.0)
