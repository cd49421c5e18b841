"""The seam between the diagnosis engine and the libraries (issue 9): effects are declared
by the component libraries (or a user's file), the core names no library component.

The user-effect tests diagnose data made with the docs example
(docs/examples/tank_charge.yaml + tank_effects.py, docs/diagnosis.md "Adding your own
effects"): a 1 L tank charged through a 1 mm^2 orifice whose open area is hidden at 60 %.
"""
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import sepp_net
from sepp_net.diagnosis import Effect, EffectParam
from sepp_net.diagnosis import effects as fx
from stand_records import synthesize
from sepp_net.cli import main

ROOT = Path(__file__).parent.parent
EXAMPLES = ROOT / "docs" / "examples"
TANK = EXAMPLES / "tank_charge.yaml"
STAND = ROOT / "netlists" / "test_stand.yaml"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_the_shipped_effects_come_from_the_library():
    """Every shipped effect is declared in sepp_net.components.effects, in the order of
    the docs' table."""
    ids = list(fx.EFFECTS)
    assert ids[:12] == ["friction.coulomb", "friction.stribeck", "leakage.piston",
                        "leakage.external", "valve.dead_band", "valve.offset", "valve.lag",
                        "dead_volume", "supply.restriction", "sensor.offset", "load.mass",
                        "nominal.recalibrate"]
    for eid in ids[:12]:
        assert type(fx.get(eid)).__module__.startswith("sepp_net.components.effects")


def make_tank_data(tmp_path, capsys, fraction="0.6", seed=1):
    hidden = tmp_path / "hidden.yaml"
    code, _, err = run(capsys, "effects", "add", TANK, "custom.clogged_orifice", "--set",
                       f"fraction={fraction}", "-o", hidden)
    assert code == 0, err
    csv = tmp_path / "measured.csv"
    synthesize(hidden, csv, signals=("p",), seed=seed)
    hidden.unlink()
    return csv


def test_a_user_effect_from_the_netlist_imports_is_listed_and_diagnosed(tmp_path, capsys):
    """The docs example: the effect declared in tank_effects.py is listed by
    `sepp-net effects --netlist`, inserted by `effects add` (area = 0.6 x 1 mm^2) and
    named by `sepp-net diagnose` with the hidden fraction 0.6 (within 2 %)."""
    code, out, err = run(capsys, "effects", "--netlist", TANK, "--json", tmp_path / "fx.json")
    assert code == 0, err
    listed = {e["id"]: e for e in json.loads((tmp_path / "fx.json").read_text())}
    assert listed["custom.clogged_orifice"]["applies_to"] == ["pneumatic.Orifice"]
    assert "friction.coulomb" in listed
    hidden = tmp_path / "h.yaml"
    code, _, err = run(capsys, "effects", "add", TANK, "custom.clogged_orifice", "--set",
                       "fraction=60 %", "-o", hidden)
    assert code == 0, err
    p = sepp_net.compile(sepp_net.load(hidden)).parameters
    assert p["orifice.area"] == pytest.approx(0.6e-6)
    csv = make_tank_data(tmp_path, capsys)
    rep = tmp_path / "r.json"
    code, out, err = run(capsys, "diagnose", TANK, "--data", csv, "--json", rep, "--quiet",
                         "--jobs", "1")
    assert code == 0, err
    report = json.loads(rep.read_text())
    assert report["candidates"][0]["effect"] == "custom.clogged_orifice"
    assert {c["effect"] for c in report["candidates"]} >= {"supply.restriction",
                                                            "nominal.recalibrate"}
    added = report["added"][0]
    assert added["effect"] == "custom.clogged_orifice" and added["at"] == "orifice"
    assert added["params"]["fraction"] == pytest.approx(0.6, rel=0.02)
    assert report["gap_ratio"] < 0.01
    assert "custom.clogged_orifice" in out
    # --effects may name it (known once the netlist is loaded); a typo is an exit-2 error
    code, _, err = run(capsys, "diagnose", TANK, "--data", csv, "--json", rep, "--quiet",
                       "--jobs", "1", "--effects", "custom.clogged_orifice")
    assert code == 0, err
    assert [c["effect"] for c in json.loads(rep.read_text())["candidates"]] == [
        "custom.clogged_orifice"]
    code, _, err = run(capsys, "diagnose", TANK, "--data", csv, "--effects",
                       "custom.cloged_orifice")
    assert code == 2 and "custom.clogged_orifice" in err and "Traceback" not in err


USER_LIBRARY = '''
"""A user's component library with one effect (found by its entry point)."""
from sepp_net.diagnosis import Effect, EffectParam


class TankVolume(Effect, id="userlib.tank_volume", applies_to="pneumatic.Volume",
                 hints=("pressure_lag",)):
    """The tank is larger or smaller than its nominal volume: Volume V x factor."""
    factor = EffectParam("1", default=1.0, min=0.2, max=5.0, scale=0.1,
                         doc="actual / nominal volume")

    def bind(self, placement, values, base):
        return {f"{placement.at}.V": base[f"{placement.at}.V"] * values["factor"]}
'''


def user_library(tmp_path) -> dict:
    """A package ``userlib`` with a ``sepp_net.libraries`` entry point, on PYTHONPATH."""
    site = tmp_path / "site"
    (site / "userlib").mkdir(parents=True)
    (site / "userlib" / "__init__.py").write_text(USER_LIBRARY)
    info = site / "userlib-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: userlib\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[sepp_net.libraries]\nuserlib = userlib\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(site), env.get("PYTHONPATH", "")])
    return env


def test_a_user_library_entry_point_adds_effects(tmp_path, capsys):
    """An installed library (entry point ``sepp_net.libraries``) declares an effect: it is
    in `sepp-net effects` with the shipped ones and a candidate of `sepp-net diagnose`
    (data with a 60 % orifice: the tank-volume effect fits worse than the clogged one)."""
    env = user_library(tmp_path)
    cli = [sys.executable, "-m", "sepp_net.cli"]
    listing = tmp_path / "effects.json"
    out = subprocess.run(cli + ["effects", "--json", str(listing)], env=env,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    ids = [e["id"] for e in json.loads(listing.read_text())]
    shipped = [e for e, eff in fx.EFFECTS.items()
               if type(eff).__module__.startswith("sepp_net.components.effects")]
    assert "userlib.tank_volume" in ids and len(ids) == len(set(ids)) == len(shipped) + 1
    csv = make_tank_data(tmp_path, capsys)
    rep = tmp_path / "r.json"
    out = subprocess.run(cli + ["diagnose", str(TANK), "--data", str(csv), "--json", str(rep),
                                "--quiet", "--jobs", "1", "--max-effects", "1"],
                         env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    cands = {c["effect"]: c for c in json.loads(rep.read_text())["candidates"]}
    assert cands["userlib.tank_volume"]["at"] == "tank"
    assert cands["userlib.tank_volume"]["cost"] is not None
    assert cands["userlib.tank_volume"]["cost"] > cands["custom.clogged_orifice"]["cost"]


def test_bad_effect_declarations_say_what_is_wrong(tmp_path, capsys):
    """A declaration without a docstring or bind(), with a parameter named like an Effect
    attribute or a default outside its bounds, is refused; in a netlist's imports that is an exit-2 error naming the file."""
    with pytest.raises(TypeError, match="docstring"):
        class NoDoc(Effect, id="test.nodoc", applies_to="pneumatic.Orifice"):
            def bind(self, placement, values, base):
                return {}
    with pytest.raises(TypeError, match="'start'"):
        class Clash(Effect, id="test.clash", applies_to="pneumatic.Orifice"):
            """A parameter that would hide Effect.start."""
            start = EffectParam("1", 1.0, 0.0, 2.0)

            def bind(self, placement, values, base):
                return {}
    with pytest.raises(TypeError, match="outside"):
        class Outside(Effect, id="test.outside", applies_to="pneumatic.Orifice"):
            """A default beyond its bounds."""
            g = EffectParam("1", 3.0, 0.0, 2.0)

            def bind(self, placement, values, base):
                return {}
    with pytest.raises(TypeError, match="bind"):
        class NoBind(Effect, id="test.nobind", applies_to="pneumatic.Orifice"):
            """No values."""
    assert "test.nodoc" not in fx.EFFECTS and "test.clash" not in fx.EFFECTS
    (tmp_path / "bad_effects.py").write_text(textwrap.dedent('''
        from sepp_net.diagnosis import Effect
        class Bad(Effect, id="test.bad", applies_to="pneumatic.Orifice"):
            pass
        '''))
    net = tmp_path / "net.yaml"
    net.write_text(TANK.read_text().replace("tank_effects.py", "bad_effects.py"))
    code, _, err = run(capsys, "effects", "--netlist", net)
    assert code == 2 and "Traceback" not in err
    assert f"{net}:3" in err and "bad_effects.py" in err and "docstring" in err


def test_localisation_reads_the_declared_travel():
    """The cylinder declares travel = its stroke parameter: 0.4 m on the test stand; a
    netlist whose components declare none has no travel (no end-stop regime)."""
    from sepp_net.diagnosis.localise import travel
    assert travel(sepp_net.compile(sepp_net.load(STAND))) == pytest.approx(0.4)
    assert travel(sepp_net.compile(sepp_net.load(TANK))) is None


def test_fits_in_worker_processes_equal_fits_in_process(tmp_path, capsys):
    """run_fits with 2 forked workers (set up by the pool initializer) gives the same
    results as in-process fits: the workers see the same experiment and models."""
    from sepp_net.diagnosis.diagnose import Diagnoser
    from sepp_net.diagnosis.fit import Chain, FitOptions, run_fits
    csv = make_tank_data(tmp_path, capsys, fraction="0.5", seed=2)
    d = Diagnoser(TANK, sepp_net.Result.from_csv(csv), jobs=2, jit=False)
    key = d.model_for(d.exp.netlist)
    chains = []
    for eid in ("custom.clogged_orifice", "nominal.recalibrate"):
        eff = fx.get(eid)
        pl = eff.place(d.exp.netlist.copy(), eff.targets(d.exp.netlist)[0])
        chains.append(Chain(key, [(pl, pl.start(d.context.base(key)))],
                            [(0, p) for p in eff.params]))
    opts = [FitOptions(budget=30), FitOptions(budget=30)]
    serial = run_fits(chains, d.context, 1, opts)
    forked = run_fits(chains, d.context, 2, opts)
    for a, b in zip(serial, forked):
        assert a.ok and b.ok and a.values == b.values and a.cost == b.cost
    assert serial[0].values[0]["fraction"] == pytest.approx(0.5, rel=0.02)
    assert np.isfinite(serial[1].cost)


def test_the_docs_show_the_tested_example():
    """docs/diagnosis.md "Adding your own effects" shows the code of
    docs/examples/tank_effects.py (the file the tests above run), line for line."""
    text = (ROOT / "docs" / "diagnosis.md").read_text()
    section = text.split("## Adding your own effects", 1)[1].split("\n## ", 1)[0]
    code = (EXAMPLES / "tank_effects.py").read_text().split('"""\n', 2)[2].strip()
    assert code in section
    assert "sepp_net.libraries" in section and "imports:" in section
