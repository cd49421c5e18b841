"""Outputs as one transaction (sepp_net/outputs.py), through every command that writes.

Contract checked: an output that is an input (the netlist, a subsystem file, an import,
the measured CSV, the plotted CSV; by name, symlink or hard link) is refused with exit 2
and one line naming the target, before any simulation, and the input stays
byte-identical; outputs are renamed only when every one of them was written (a failing
figure leaves the old CSV and the old figure as they were), no temporary is left, an
existing output keeps its permission bits and its symlink, a new one gets the umask's
mode.
"""
import os
import stat

import pytest

import sepp_net.simulate
from sepp_net import outputs
from sepp_net.cli import main
from sepp_net.errors import UserError

SUB = """\
name: vessel
parameters: {V: 1 L}
components:
  orifice: {type: pneumatic.Orifice, area: 7.3 mm^2, cd: 0.82}
  tank:    {type: pneumatic.Volume, V: $V}
connections:
  - [orifice.b, tank.a]
ports: {inlet: orifice.a}
outputs: {p: tank.p}
"""

MAIN = """\
name: plant
imports: [parts.py]
parameters: {p_s: 8 bar}
components:
  supply: {type: pneumatic.PressureSource, p: $p_s}
  vessel: {type: subsystem, file: sub.yaml}
connections:
  - [supply.port, vessel.inlet]
outputs: {p: vessel.tank.p}
simulation: {t_end: 0.05 s, output_step: 1 ms}
"""

DATA = "time,p\n" + "".join(f"{k * 1e-3:g},{1e5 + 1e3 * k:g}\n" for k in range(51))


@pytest.fixture
def case(tmp_path):
    """A netlist with a subsystem and an import, measured data, a symlink and a hard
    link to the netlist."""
    (tmp_path / "sub.yaml").write_text(SUB)
    (tmp_path / "main.yaml").write_text(MAIN)
    (tmp_path / "parts.py").write_text('"""No components: an import to protect."""\n')
    (tmp_path / "data.csv").write_text(DATA)
    os.symlink(tmp_path / "main.yaml", tmp_path / "link.csv")
    os.link(tmp_path / "main.yaml", tmp_path / "hard.csv")
    os.link(tmp_path / "data.csv", tmp_path / "data_alias.png")
    return tmp_path


def run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def temporaries(folder):
    return [p.name for p in folder.rglob(".*.tmp")]


def snapshot(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}


# every command that writes, with the flag that names its output (TARGET is replaced)
WRITERS = [
    ("simulate", ["simulate", "main.yaml", "-o", "TARGET"]),
    ("sweep", ["sweep", "main.yaml", "--vary", "p_s=7 bar,8 bar", "-o", "TARGET"]),
    ("bode", ["bode", "main.yaml", "--input", "p_s", "--y", "p", "-o", "TARGET"]),
    ("steady", ["steady", "main.yaml", "-o", "TARGET"]),
    ("static", ["static", "main.yaml", "--input", "p_s", "--y", "p", "--range",
                "6e5:8e5", "-o", "TARGET"]),
    ("effects add", ["effects", "add", "main.yaml", "supply.restriction", "-o", "TARGET"]),
    ("diagnose --write-netlist", ["diagnose", "main.yaml", "--data", "data.csv",
                                  "--write-netlist", "TARGET"]),
    ("diagnose --json", ["diagnose", "main.yaml", "--data", "data.csv", "--json", "TARGET"]),
    ("diagnose --report", ["diagnose", "main.yaml", "--data", "data.csv", "--report",
                           "TARGET"]),
]
INPUTS = ["main.yaml", "sub.yaml", "parts.py", "link.csv", "hard.csv", "data.csv"]


@pytest.mark.parametrize("target", INPUTS)
@pytest.mark.parametrize("name, argv", WRITERS, ids=[w[0] for w in WRITERS])
def test_an_output_that_is_an_input_is_refused_before_the_run(case, capsys, monkeypatch,
                                                              name, argv, target):
    """exit 2, one line naming the target as given, every input byte-identical, no
    temporary, and no simulation run (Model.simulate would fail the test)."""
    if target == "data.csv" and not name.startswith("diagnose"):
        target = "main.yaml"          # only diagnose reads measured data
    monkeypatch.chdir(case)
    monkeypatch.setattr(sepp_net.simulate.Model, "simulate",
                        lambda *a, **k: pytest.fail("simulated before refusing"))
    before = snapshot(case)
    code, out, err = run(capsys, *[target if a == "TARGET" else a for a in argv])
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and target in lines[0] and "refused" in lines[0], err
    assert ".tmp" not in err and "Traceback" not in err
    assert snapshot(case) == before
    assert os.path.islink(case / "link.csv") and temporaries(case) == []


@pytest.mark.parametrize("argv", [
    ["simulate", "main.yaml", "--plot", "hard.csv.png"],
    ["plot", "data.csv", "-o", "data_alias.png"],
    ["plot", "data.csv", "--netlist", "main.yaml", "-o", "main.yaml.png"],
])
def test_a_figure_that_is_an_input_is_refused(case, capsys, monkeypatch, argv):
    """A figure path that is a hard link (or symlink) to an input is the same file."""
    monkeypatch.chdir(case)
    os.link(case / "main.yaml", case / "hard.csv.png")
    os.symlink(case / "main.yaml", case / "main.yaml.png")
    before = snapshot(case)
    code, _, err = run(capsys, *argv)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "refused" in err, err
    assert argv[-1] in err
    assert snapshot(case) == before and temporaries(case) == []


@pytest.mark.parametrize("command", [
    ["simulate", "main.yaml"],
    ["diagnose", "main.yaml", "--data", "data.csv"],
    ["steady", "main.yaml"],
    ["sweep", "main.yaml", "--vary", "p_s=7 bar,8 bar"],
    ["bode", "main.yaml", "--input", "p_s", "--y", "p"],
    ["static", "main.yaml", "--input", "p_s", "--y", "p", "--range", "6e5:8e5"],
    ["plot", "data.csv", "-o", "fig.xyz"],
])
def test_a_figure_format_matplotlib_cannot_write_stops_before_the_run(case, capsys,
                                                                      monkeypatch, command):
    """``--plot fig.xyz``: exit 2 naming the file, before anything runs or is written."""
    monkeypatch.chdir(case)
    monkeypatch.setattr(sepp_net.simulate.Model, "simulate",
                        lambda *a, **k: pytest.fail("simulated before refusing"))
    argv = command if command[0] == "plot" else command + ["--plot", "fig.xyz"]
    code, _, err = run(capsys, *argv)
    assert code == 2 and err.count("\n") == 1 and "fig.xyz" in err and "'.xyz'" in err, err
    assert not (case / "fig.xyz").exists()


def test_two_outputs_on_one_file_are_refused(case, capsys, monkeypatch):
    monkeypatch.chdir(case)
    code, _, err = run(capsys, "simulate", "main.yaml", "-o", "a.png", "--plot", "a.png")
    assert code == 2 and "same file as -o a.png" in err and not (case / "a.png").exists()


def test_an_output_that_is_a_folder_or_under_a_file_is_refused(case, capsys, monkeypatch):
    monkeypatch.chdir(case)
    (case / "dir").mkdir()
    code, _, err = run(capsys, "simulate", "main.yaml", "-o", "dir")
    assert code == 2 and "-o dir: is a folder" in err
    code, _, err = run(capsys, "simulate", "main.yaml", "-o", "data.csv/out.csv")
    assert code == 2 and "is not a folder" in err and err.count("\n") == 1


def _failing_savefig(*args, **kw):
    raise OSError(28, "No space left on device")


def test_a_failing_figure_leaves_the_old_csv_and_figure_untouched(case, capsys,
                                                                  monkeypatch):
    """The CSV used to be renamed into place before the figure was drawn; now both are
    renamed only after both were written: on failure both old files stay, exit 2."""
    monkeypatch.chdir(case)
    (case / "out.csv").write_text("old csv\n")
    (case / "out.png").write_bytes(b"old png")
    from matplotlib.figure import Figure
    monkeypatch.setattr(Figure, "savefig", _failing_savefig)
    code, out, err = run(capsys, "simulate", "main.yaml", "-o", "out.csv", "--plot",
                         "out.png")
    assert code == 2 and "out.png" in err and err.count("\n") == 1, err
    assert "wrote" not in out
    assert (case / "out.csv").read_text() == "old csv\n"
    assert (case / "out.png").read_bytes() == b"old png"
    assert temporaries(case) == []


def test_a_failure_removes_the_folders_it_made(case, capsys, monkeypatch):
    monkeypatch.chdir(case)
    from matplotlib.figure import Figure
    monkeypatch.setattr(Figure, "savefig", _failing_savefig)
    code, _, _ = run(capsys, "simulate", "main.yaml", "-o", "new/deep/out.csv", "--plot",
                     "new/fig.png")
    assert code == 2 and not (case / "new").exists()


def test_a_write_error_names_the_target_not_the_temporary(case, capsys, monkeypatch):
    monkeypatch.chdir(case)

    def full(tmp, real, data):
        raise OSError(28, "No space left on device", tmp)
    monkeypatch.setattr(outputs, "_fill", full)
    code, _, err = run(capsys, "simulate", "main.yaml", "-o", "out.csv")
    assert code == 2 and err.strip() == "sepp-net: out.csv: No space left on device", err
    assert temporaries(case) == [] and not (case / "out.csv").exists()


def test_every_output_of_diagnose_joins_the_transaction(case, capsys, monkeypatch):
    """diagnose writes JSON, report, netlist and figures: a failing last figure leaves
    none of them (they are renamed together)."""
    monkeypatch.chdir(case)
    from sepp_net.diagnosis import report
    monkeypatch.setattr(report, "plot_parts", lambda *a: report._save(
        report._fig(), "parts_signals.png") or _failing_savefig())
    code, out, err = run(capsys, "diagnose", "main.yaml", "--data", "data.csv",
                         "--json", "r.json", "--report", "r.md", "--figures", "parts",
                         "--max-effects", "0", "--jobs", "1", "--quiet")
    assert code == 2, err
    assert not {"r.json", "r.md", "parts_signals.png"} & set(os.listdir(case))
    assert temporaries(case) == []


def test_permissions_and_symlinks_of_an_existing_output_are_kept(case, capsys,
                                                                 monkeypatch):
    monkeypatch.chdir(case)
    (case / "private.csv").write_text("old\n")
    os.chmod(case / "private.csv", 0o600)
    (case / "results").mkdir()
    (case / "results" / "real.csv").write_text("old\n")
    os.chmod(case / "results" / "real.csv", 0o640)
    os.symlink("results/real.csv", case / "linked.csv")
    for name in ("private.csv", "linked.csv"):
        code, _, err = run(capsys, "simulate", "main.yaml", "-o", name)
        assert code == 0, err
    assert stat.S_IMODE(os.stat(case / "private.csv").st_mode) == 0o600
    assert (case / "private.csv").read_text().startswith("time,")
    assert os.path.islink(case / "linked.csv")
    assert os.readlink(case / "linked.csv") == "results/real.csv"
    assert stat.S_IMODE(os.stat(case / "results" / "real.csv").st_mode) == 0o640
    assert (case / "results" / "real.csv").read_text().startswith("time,")
    assert temporaries(case) == []


def test_a_new_output_gets_the_umask_default(case, capsys, monkeypatch):
    monkeypatch.chdir(case)
    old = os.umask(0o027)
    try:
        code, _, err = run(capsys, "simulate", "main.yaml", "-o", "new.csv", "--plot",
                           "new.png")
    finally:
        os.umask(old)
    assert code == 0, err
    for name in ("new.csv", "new.png"):
        assert stat.S_IMODE(os.stat(case / name).st_mode) == 0o640


def test_the_readme_command_still_works(case, capsys, monkeypatch):
    """sepp-net simulate NETLIST -o out.csv --plot out.png writes both, prints both."""
    monkeypatch.chdir(case)
    code, out, err = run(capsys, "simulate", "main.yaml", "-o", "out.csv", "--plot",
                         "out.png")
    assert code == 0, err
    assert "wrote out.csv" in out and "wrote out.png" in out
    assert (case / "out.csv").read_text().startswith("time,")
    assert (case / "out.png").read_bytes()[:4] == b"\x89PNG"


# -- the module on its own --------------------------------------------------------------
def test_a_transaction_renames_all_or_nothing(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("old a")
    with pytest.raises(RuntimeError):
        with outputs.Outputs():
            outputs.write_atomic(a, "new a")
            assert a.read_text() == "old a"        # nothing renamed yet
            outputs.write_atomic(b, "new b")
            raise RuntimeError("the last step failed")
    assert a.read_text() == "old a" and not b.exists() and temporaries(tmp_path) == []
    with outputs.Outputs():
        outputs.write_atomic(a, "new a")
        outputs.write_atomic(b, b"new b")
    assert a.read_text() == "new a" and b.read_bytes() == b"new b"
    outputs.write_atomic(a, "alone")                # outside a transaction: at once
    assert a.read_text() == "alone"


def test_protect_checks_claims_made_before_and_after(tmp_path):
    inp = tmp_path / "in.yaml"
    inp.write_text("x")
    out = outputs.Outputs()
    out.claim(tmp_path / "in.yaml", "-o")
    with pytest.raises(UserError, match="would overwrite the netlist"):
        out.protect(inp, "netlist")
    out = outputs.Outputs()
    out.protect(inp, "netlist")
    with pytest.raises(UserError, match="refused"):
        out.claim(str(tmp_path / "." / "in.yaml"), "-o")
    with pytest.raises(UserError, match="refused"):    # a write not claimed: still guarded
        with out:
            out.write(inp, "y")
    assert inp.read_text() == "x"


def test_figure_formats_are_matplotlibs():
    from matplotlib.figure import Figure
    assert set(outputs.figure_formats()) == set(Figure().canvas.get_supported_filetypes())
    outputs.check_figure("a.PNG")
    outputs.check_figure("no_suffix")                # PNG, as before
    with pytest.raises(UserError, match="'.xyz'"):
        outputs.check_figure("fig.xyz")
